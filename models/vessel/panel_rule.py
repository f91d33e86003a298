"""The panel size of the parametric hulls, from the hull and the database's highest frequency.

    panel_size = min(λ_min / 5, a / 6),      λ_min = 2πg / ω_max²  (deep water)

λ_min (m) is the shortest wave the BEM solves (ω_max, rad/s: the database's last
frequency) and ``a`` (m) the hull's smallest horizontal feature: the cylinder's radius,
the box's beam or length (the smaller) and a quarter of the Wigley's length (12 panels
along its half-length; its sections have ``draft_divisions`` rows of their own).
``panel_size`` is the hull makers' largest panel edge. The semi-submersible has no rule:
at a sixth of its corner-column radius (0.83 m) its default has 18 600 wetted panels, far
beyond a dense BEM here (~5 GB per influence matrix); it keeps its maker's 2.5 m (2 466).

Why these numbers (capytaine, deep water, ω up to 2.5 rad/s, λ_min = 9.9 m;
differences are max |coarse − fine| / max |fine| of A_ii, B_ii, |X_i| at 0.6, 1.2 and
2.5 rad/s against the mesh with 4× the panels, :mod:`models.vessel.mesh_convergence`):
the default ship at 2 m (≈ λ_min/5, 10 rows over its draft) is within 1 % in surge, heave
and pitch, not in sway, roll and yaw (up to 3.9 %: :data:`~models.vessel.hull_build.DEFAULT_SHIP`);
the cylinder R = 5 m, T = 10 m converges at first order in the panel size, slowest in
roll and pitch: at 2 m (the old default, 16 sides) A33 differs by 2.9 %, at R/5 = 1 m
by 1.5 % and A44 = A55 by 2.4 %, at R/6 = 0.833 m (40 sides, 12 rows) by 1.2 % and
1.7 % (the largest), |X| 0.9 %. The box converges slowly at its sharp bilges: 12 × 5 ×
1.25 m at B/6 = 0.833 m (2 rows over the draft) is off by 15 % in B44 and 7 % in B55,
with 6 rows still 8.5 % and 5.6 % (A and |X| within 3 %); its report says so, and the
rule does not go finer for it (roll damping is mostly viscous; a finer --panel-size
costs as the panels² to ³). Each build checks its own mesh the same way.
"""
from __future__ import annotations

import math

from . import checks
from .waves import deep_water_wavelength

WAVE_DIVISIONS = 5
"""Panels per shortest wavelength."""
SHAPE_DIVISIONS = {"cylinder": 10, "box": 10, "wigley": 6}
"""Panels per smallest horizontal feature ``a``, by hull kind (module doc)."""


def shortest_wavelength(omega_max: float, g: float = 9.81) -> float:
    """Deep-water wavelength 2πg/ω² (m) at ``omega_max`` (rad/s)
    (:func:`models.vessel.waves.deep_water_wavelength`); ValueError naming ``omega_max``
    if it is not > 0."""
    checks.positive(omega_max=omega_max)
    return deep_water_wavelength(omega_max, g)


KINDS = ("cylinder", "box", "wigley")
"""The hulls the rule applies to."""


def feature_size(kind: str, shape: dict) -> float:
    """The smallest horizontal feature ``a`` (m) of a parametric hull (module doc); ``shape``
    holds all the maker's dimensions (defaults filled in)."""
    if kind == "cylinder":
        return shape["radius"]
    if kind == "box":
        return min(shape["length"], shape["beam"])
    if kind == "wigley":
        return 0.25 * shape["length"]
    raise ValueError(f"no panel rule for hull kind {kind!r}")


def panel_size(kind: str, shape: dict, omega_max: float, g: float = 9.81) -> float:
    """The rule's panel size (m) for hull ``kind`` of dimensions ``shape`` solved up to
    ``omega_max`` (rad/s), rounded down to mm."""
    size = min(shortest_wavelength(omega_max, g) / WAVE_DIVISIONS, feature_size(kind, shape) / SHAPE_DIVISIONS[kind])
    return math.floor(size * 1000.0) / 1000.0
