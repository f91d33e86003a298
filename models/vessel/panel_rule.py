"""The panel size of the parametric hulls, from the hull and the database's highest frequency.

    panel_size = min(λ_min / 5, a / n),      λ_min = 2πg / ω_max²  (deep water)

λ_min (m) is the shortest wave the BEM solves (ω_max, rad/s: the database's last
frequency) and ``a`` (m) the hull's smallest horizontal feature: the cylinder's radius,
the box's beam or length (the smaller) and a quarter of the Wigley's length; n =
:data:`SHAPE_DIVISIONS` of the kind (10 for the cylinder and the box, 6 for the Wigley: 12
panels along its half-length; its sections have ``draft_divisions`` rows of their own).
``panel_size`` is the hull makers' largest panel edge. The semi-submersible has no rule:
at a tenth of its corner-column radius (0.5 m) its default would have ~50 000 wetted
panels, far beyond a dense BEM here (~5 GB per influence matrix at 18 600); it keeps its
maker's 2.5 m (2 466).

Why these numbers (capytaine, deep water, ω up to 2.5 rad/s, λ_min = 9.9 m; errors of the
database's mesh as :mod:`models.vessel.mesh_convergence` estimates them, and the RAO
against an extrapolation to zero panel size, docs/vessel.md "RAO accuracy near
resonance"): the cylinder R = 5 m, T = 10 m converges at first order in the panel size;
at R/6 = 0.833 m (800 panels) its heave RAO was −2.5 % at 5 and 6 s (the flank of its
7.2 s resonance, 1.4 % damped), at R/10 = 0.5 m (1984 panels, 64 sides, 20 rows) −1.5 %,
and within 0.4 % at 9, 12 and 16 s; its report's largest coefficient error is A44 = A55
at 2.5 rad/s, 2.6 %, and its heave RAO next to the resonance (0.9 rad/s) 5 %. The box
converges slowly at its sharp bilges (12 × 5 × 1.25 m at B/6 = 0.833 m was 15 % off in
B44 against 4× the panels); B/10 doubles its panels (224 → 444), cheap at that size. The
default ship (Wigley, 69 m) is set by the waves: λ_min/5 = 1.972 m (its 2 m,
:data:`~models.vessel.hull_build.DEFAULT_SHIP`) against L/24 = 2.875 m; its RAO on its
resonances' flanks is within 1.9 % (roll), so the Wigley keeps n = 6 (n = 10 would give
1.725 m, 1296 panels, for a ship of this length). Each build checks its own mesh: see its
mesh_convergence.txt, and give a smaller --panel-size where it says "NOT within".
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


KINDS = tuple(SHAPE_DIVISIONS)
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
