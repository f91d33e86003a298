"""Per-element properties of a (possibly multi-segment) tether, and its static state.

Element ``i`` (0-based) joins node ``i`` (upper) and node ``i+1`` (lower); node 0 is at the
sheave, node N at the cage. Units: m, kg/m, N/m, N. Point masses/weights on nodes model
clump weights or floats (a negative point weight is a float's net buoyancy).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.errors import ParameterError
from models.tether.tether_params import TetherCageParameters


@dataclass(frozen=True)
class Segment:
    """A run of identical elements: ``length`` (m, unstretched) split into ``elements``."""

    length: float
    elements: int
    mass_per_length: float
    weight_per_length: float
    axial_stiffness: float
    diameter: float
    drag_coefficient: float


@dataclass
class TetherLayout:
    """Element arrays (length N) and extra nodal point masses/weights (length N + 1)."""

    length: np.ndarray
    mass_per_length: np.ndarray
    weight_per_length: np.ndarray
    axial_stiffness: np.ndarray
    diameter: np.ndarray
    drag_coefficient: np.ndarray
    point_mass: np.ndarray
    point_weight: np.ndarray

    @classmethod
    def from_segments(cls, segments: list[Segment], point_mass=None, point_weight=None) -> "TetherLayout":
        """Tether made of ``segments`` from the sheave down; optional nodal point loads."""
        if not segments:
            raise ParameterError("tether.segments", "at least one segment is needed")
        cols = {k: [] for k in ("length", "mass_per_length", "weight_per_length", "axial_stiffness",
                                "diameter", "drag_coefficient")}
        for k, seg in enumerate(segments):
            for name in ("length", "mass_per_length", "axial_stiffness", "diameter"):
                if not getattr(seg, name) > 0.0:
                    raise ParameterError(f"tether.segments[{k}].{name}", f"must be > 0, got {getattr(seg, name)!r}")
            if seg.elements < 1:
                raise ParameterError(f"tether.segments[{k}].elements", f"must be >= 1, got {seg.elements!r}")
            for name in cols:
                value = seg.length / seg.elements if name == "length" else getattr(seg, name)
                cols[name].extend([value] * seg.elements)
        n_nodes = sum(s.elements for s in segments) + 1
        return cls(**{k: np.asarray(v, dtype=float) for k, v in cols.items()},
                   point_mass=_node_array(point_mass, n_nodes, "tether.point_mass"),
                   point_weight=_node_array(point_weight, n_nodes, "tether.point_weight"))

    @classmethod
    def uniform(cls, p: TetherCageParameters) -> "TetherLayout":
        """The single-segment tether described by the parameters."""
        return cls.from_segments([Segment(p.length, int(p.elements), p.mass_per_length, p.weight_per_length,
                                          p.axial_stiffness, p.diameter, p.drag_coefficient)])

    @property
    def elements(self) -> int:
        return self.length.size

    @property
    def total_length(self) -> float:
        """Unstretched length (m)."""
        return float(self.length.sum())

    def static_tensions(self, bottom_weight: float) -> np.ndarray:
        """Element tensions (N) of the discrete model hanging still with ``bottom_weight`` (N) on node N."""
        half = 0.5 * self.weight_per_length * self.length
        node_load = self.point_weight.copy()
        node_load[:-1] += half
        node_load[1:] += half
        node_load[-1] += bottom_weight
        # Element i carries every load on nodes i+1..N.
        return np.cumsum(node_load[::-1])[::-1][1:]

    def static_displacements(self, bottom_weight: float) -> np.ndarray:
        """Elastic displacements u_j (m, + down) of the static state; u_0 = 0."""
        stretch = self.static_tensions(bottom_weight) * self.length / self.axial_stiffness
        return np.concatenate([[0.0], np.cumsum(stretch)])


def _node_array(values, n_nodes: int, name: str) -> np.ndarray:
    if values is None:
        return np.zeros(n_nodes)
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n_nodes,):
        raise ParameterError(name, f"needs {n_nodes} values (one per node), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, "must be finite")
    return arr
