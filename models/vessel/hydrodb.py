"""Hydrodynamic database of a hull: storage as ``.npz`` and run-time access.

NumPy only (written at build time by :mod:`models.vessel.hydrodb_build`).
SI units, body frame at rest = earth frame (x forward, y port, z up), dof
order (surge, sway, heave, roll, pitch, yaw), rotations about G, capytaine's
conventions: forces Re[X·a·e^{−iωt}] for a wave ζ = Re[a e^{i(k(x cosβ + y sinβ) − ωt)}].

Keys (n = len(omega), m = len(direction)):

========================  ===========  ==========================================================
key                       shape        meaning, unit
========================  ===========  ==========================================================
format_version            ()           int, :data:`FORMAT_VERSION`
omega                     (n,)         circular frequencies, rad/s, increasing
direction                 (m,)         wave propagation directions β, rad (π = head seas)
added_mass                (n, 6, 6)    A(ω): kg, kg·m, kg·m² ([i, j]: force i, motion j)
radiation_damping         (n, 6, 6)    B(ω): N·s/m, N·s, N·m·s
added_mass_inf            (6, 6)       A∞ (capytaine's ω = ∞ solution)
froude_krylov_force       (n, m, 6)    complex X_FK per unit amplitude, N/m, N·m/m (our quadrature)
froude_krylov_capytaine   (n, m, 6)    the same from capytaine (cross-check)
diffraction_force         (n, m, 6)    complex X_D (scattering only), N/m, N·m/m
restoring                 (6, 6)       linear restoring matrix about G (pressure only)
restoring_capytaine       (6, 6)       capytaine's hydrostatic stiffness (cross-check)
cog                       (3,)         G in the body frame, m
volume                    ()           displaced volume at rest, m³
centre_of_buoyancy        (3,)         B at rest, m
waterplane_area           ()           m²
rho, g                    ()           kg/m³, m/s²
hull_vertices             (v, 3)       the closed hull mesh (for the non-linear FK), m
hull_faces                (f, 4)       its panels (triangles repeat their 3rd vertex)
tail_omega                ()           rad/s, ≥ omega[-1]: the diffraction force is extended to it
bem_panels                ()           panels of the wetted BEM mesh
bem_seconds               ()           wall time of the capytaine solution, s
========================  ===========  ==========================================================

High-frequency tail (:meth:`HydroDatabase.diffraction` above ``omega[-1]``, up to
``tail_omega``): the BEM is solved only where its panels resolve the waves (panel rule of
:mod:`models.vessel.panel_rule`), but short seas have components beyond (a JONSWAP reaches
3 ω_p: 4.7 rad/s at Tp = 4 s). There X_D keeps its phase at ``omega[-1]`` and its modulus
falls as 1/k ∝ ω⁻²: the force of a short wave reflected from a wall-sided hull acts within
a depth ~1/k of the waterline (ρga/k per metre of waterline). The Froude-Krylov part needs
no tail (the model integrates it at each wave's own frequency), nor does radiation (its
memory is fitted to the solved B(ω)). Effect on the default ship (solved to 2.5 rad/s, the
tail to 5), against the same mesh solved to 4.8 rad/s, head-sea JONSWAP, one realisation,
400 s, linear FK: rms heave, pitch and sheave heave within 0.44 % (Tp 4 s) and 0.16 %
(Tp 6.67 s) (the uniform 720-panel mesh: 0.17 % and 0.09 %, linear or non-linear FK); the
tail's form does not show (X_D = 0 above 2.5 rad/s moves them by ≤ 4e-6: the 69 m ship
hardly answers waves shorter than 10 m),
so a hull of a size comparable with those waves should be solved higher instead
(``omega`` of :class:`~models.vessel.hull_build.HullSpec`, ``--omega`` of vessel-fmu).
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh

FORMAT_VERSION = 2

_SHAPES = {
    "omega": ("n",), "direction": ("m",), "added_mass": ("n", 6, 6), "radiation_damping": ("n", 6, 6),
    "added_mass_inf": (6, 6), "froude_krylov_force": ("n", "m", 6), "froude_krylov_capytaine": ("n", "m", 6),
    "diffraction_force": ("n", "m", 6),
    "restoring": (6, 6), "restoring_capytaine": (6, 6), "cog": (3,), "volume": (), "centre_of_buoyancy": (3,),
    "waterplane_area": (), "rho": (), "g": (), "hull_vertices": ("v", 3), "hull_faces": ("f", 4),
    "bem_panels": (), "bem_seconds": (), "format_version": (), "tail_omega": (),
}


class HydroDatabase:
    """Validated database arrays (attribute access: ``db.added_mass`` ...)."""

    def __init__(self, arrays: dict):
        missing = sorted(set(_SHAPES) - set(arrays))
        if missing:
            raise ValueError(f"hydrodynamic database lacks keys: {', '.join(missing)}")
        data = {k: np.asarray(arrays[k]) for k in _SHAPES}
        if int(data["format_version"]) != FORMAT_VERSION:
            raise ValueError(f"hydrodynamic database format {int(data['format_version'])}, "
                             f"this code reads {FORMAT_VERSION}")
        sizes = {"n": len(data["omega"]), "m": len(data["direction"]),
                 "v": len(data["hull_vertices"]), "f": len(data["hull_faces"])}
        for key, shape in _SHAPES.items():
            want = tuple(sizes.get(s, s) for s in shape)
            if data[key].shape != want:
                raise ValueError(f"hydrodynamic database key {key!r} has shape {data[key].shape}, expected {want}")
            if not np.all(np.isfinite(data[key])):
                raise ValueError(f"hydrodynamic database key {key!r} contains NaN or infinite values")
        if np.any(np.diff(data["omega"]) <= 0):
            raise ValueError("hydrodynamic database omega must be increasing")
        if data["tail_omega"] < data["omega"][-1]:
            raise ValueError(f"hydrodynamic database tail_omega {float(data['tail_omega']):g} rad/s lies below "
                             f"its last frequency {data['omega'][-1]:g} rad/s")
        self._data = data

    def __getattr__(self, key):
        """Database arrays by key; 0-d entries as Python scalars."""
        try:
            value = self.__dict__["_data"][key]
        except KeyError:
            raise AttributeError(key) from None
        return value.item() if value.ndim == 0 else value

    def as_dict(self) -> dict:
        """A copy of all the arrays, by key."""
        return {k: np.array(v) for k, v in self._data.items()}

    def save(self, path) -> None:
        """Write the database as an uncompressed ``.npz``."""
        np.savez(path, **self._data)

    @classmethod
    def load(cls, path) -> "HydroDatabase":
        with np.load(path, allow_pickle=False) as f:
            return cls(dict(f))

    def hull(self) -> Mesh:
        """The closed hull mesh the database was computed for (body frame)."""
        return Mesh(self.hull_vertices, self.hull_faces)

    @property
    def excitation_band(self) -> tuple[float, float]:
        """(lowest, highest) wave frequency the excitation covers, rad/s: the solved range
        and the diffraction tail (module doc)."""
        return float(self.omega[0]), float(self.tail_omega)

    def _excitation(self, table: np.ndarray, omega, direction, top: float | None = None) -> np.ndarray:
        """``table`` (n, m, 6) interpolated at ``omega`` (rad/s) and ``direction`` (rad), for
        ω up to ``top`` (default the last solved frequency); above ``omega[-1]`` the last
        row scaled by (ω_n/ω)² (the tail, module doc)."""
        omega = np.atleast_1d(np.asarray(omega, float))
        direction = np.broadcast_to(np.asarray(direction, float), omega.shape)
        w = self.omega
        top = w[-1] if top is None else top
        if np.any(omega < w[0]) or np.any(omega > top):
            raise ValueError(f"wave frequencies must lie within the database range "
                             f"[{w[0]:g}, {top:g}] rad/s, got [{omega.min():g}, {omega.max():g}]")
        tail = np.minimum(1.0, (w[-1] / omega) ** 2)[:, None]
        omega = np.minimum(omega, w[-1])
        i = np.clip(np.searchsorted(w, omega) - 1, 0, len(w) - 2)
        s = ((omega - w[i]) / (w[i + 1] - w[i]))[:, None]
        j0, j1, u = self._direction_weights(direction)
        u = u[:, None]
        lo = table[i, j0] * (1 - u) + table[i, j1] * u
        hi = table[i + 1, j0] * (1 - u) + table[i + 1, j1] * u
        return (lo * (1 - s) + hi * s) * tail

    def _direction_weights(self, direction):
        """Indices and weight for periodic linear interpolation in β."""
        b = np.mod(self.direction, 2 * np.pi)
        q = np.mod(direction, 2 * np.pi)
        if len(b) == 1:
            if not np.allclose(np.angle(np.exp(1j * (q - b[0]))), 0.0, atol=1e-9):
                raise ValueError(f"the database holds the single wave direction {b[0]:g} rad only")
            zero = np.zeros(len(q), int)
            return zero, zero, np.zeros(len(q))
        order = np.argsort(b)
        bs = b[order]
        ext = np.append(bs, bs[0] + 2 * np.pi)
        q = np.where(q < bs[0], q + 2 * np.pi, q)
        k = np.clip(np.searchsorted(ext, q) - 1, 0, len(bs) - 1)
        u = (q - ext[k]) / (ext[k + 1] - ext[k])
        return order[k], order[(k + 1) % len(bs)], u

    def froude_krylov(self, omega, direction) -> np.ndarray:
        """(c, 6) complex X_FK interpolated (linear in ω and periodic-linear in β)."""
        return self._excitation(self.froude_krylov_force, omega, direction)

    def diffraction(self, omega, direction) -> np.ndarray:
        """(c, 6) complex diffraction coefficients X_D, interpolated as :meth:`froude_krylov`
        and extended to ``tail_omega`` (module doc)."""
        return self._excitation(self.diffraction_force, omega, direction, self.tail_omega)
