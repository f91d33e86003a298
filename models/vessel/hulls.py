"""Parametric closed hulls: box, vertical cylinder and Wigley ship hull.

Every hull is returned as one closed :class:`~models.vessel.mesh.Mesh` in the
body frame (x forward, y port, z up, origin on the calm waterline amidships),
from the keel at z = -draft up to a flat deck at z = +freeboard, with a row
of vertices exactly on z = 0. ``panel_size`` (m) is the largest panel edge
wanted; dimensions are in m. See :mod:`models.vessel.semisub` for the
multi-column semi-submersible.
"""

from __future__ import annotations

import numpy as np

from models.errors import ParameterError
from . import checks
from .mesh import Mesh
from .patches import (area_preserving_radius, assemble, grid_patch, quadrants, quarter_disk, quarter_prism,
                      rectangle, waterline_levels)


def _divisions(length: float, panel_size: float, minimum: int = 1) -> int:
    return max(minimum, int(np.ceil(length / panel_size - 1e-9)))


def box(length: float, beam: float, draft: float, freeboard: float = 2.0,
        panel_size: float = 1.0) -> Mesh:
    """Rectangular barge: |x| ≤ length/2, |y| ≤ beam/2, -draft ≤ z ≤ freeboard, meshed
    as one quarter mirrored about x = 0 and y = 0 (a symmetric triangulation)."""
    checks.positive(length=length, beam=beam, draft=draft, freeboard=freeboard, panel_size=panel_size)
    nx, ny = _divisions(length / 2, panel_size), _divisions(beam / 2, panel_size)
    x, y = np.linspace(0.0, length / 2, nx + 1), np.linspace(0.0, beam / 2, ny + 1)
    rim = np.concatenate([np.column_stack([np.full(ny + 1, length / 2), y]),
                          np.column_stack([x[::-1][1:], np.full(nx, beam / 2)])])
    plan = rectangle(0.0, length / 2, 0.0, beam / 2, nx, ny)
    return assemble(quarter_prism(plan, rim, waterline_levels(draft, freeboard, panel_size)))


def cylinder(radius: float, draft: float, freeboard: float = 2.0, panel_size: float = 1.0,
             area_preserving: bool = True) -> Mesh:
    """Vertical circular cylinder on the z axis, -draft ≤ z ≤ freeboard.

    The circle is a regular polygon (a multiple of 4 sides, at least 16); with
    ``area_preserving`` its radius is enlarged so its area is exactly πR²
    (thesis eq. 12), otherwise it is inscribed in the circle. Meshed as one quarter
    mirrored about x = 0 and y = 0 (a symmetric triangulation)."""
    checks.positive(radius=radius, draft=draft, freeboard=freeboard, panel_size=panel_size)
    n_theta = 4 * _divisions(2 * np.pi * radius / 4, panel_size, minimum=4)
    angles = 2 * np.pi * np.arange(n_theta) / n_theta
    r = area_preserving_radius(radius, angles) if area_preserving else radius
    plan, rim = quarter_disk(r, np.append(angles[:n_theta // 4], np.pi / 2), _divisions(r, panel_size))
    return assemble(quarter_prism(plan, rim, waterline_levels(draft, freeboard, panel_size)))


def graded(t, grading: float, both_ends: bool):
    """Points ``t`` in [0, 1] (uniformly spaced) moved to (1 - g)·t + g·w(t): w = sin(πt/2),
    packed towards t = 1 (stations towards the stem), or with ``both_ends``
    w = (1 - cos πt)/2, packed towards 0 and 1 (rows towards the keel and the waterline);
    g = ``grading``, 0 leaves ``t`` unchanged. The ends 0 and 1 stay."""
    t = np.asarray(t, dtype=float)
    w = 0.5 * (1.0 - np.cos(np.pi * t)) if both_ends else np.sin(0.5 * np.pi * t)
    return (1.0 - grading) * t + grading * w


def graded_stretch(grading: float) -> float:
    """Largest spacing of :func:`graded` points over the uniform spacing: 1 - g + g·π/2
    (the slope of w at the stem, t = 0, and of the cosine law at t = 1/2)."""
    return 1.0 - grading + 0.5 * np.pi * grading


def wigley_half_breadth(x, z, length: float, beam: float, draft: float):
    """Wigley half-breadth y(x, z) = B/2·(1-(2x/L)²)(1-(z/T)²) below the
    waterline; wall-sided above it (y(x, z>0) = y(x, 0)), m."""
    zz = np.minimum(z, 0.0)
    return 0.5 * beam * (1 - (2 * x / length) ** 2) * (1 - (zz / draft) ** 2)


def wigley(length: float = 69.0, beam: float = 14.5, draft: float = 4.9, freeboard: float = 3.0,
           panel_size: float = 1.5, draft_divisions: int = 14, x_grading: float = 0.0,
           z_grading: float = 0.0) -> Mesh:
    """Wigley hull, |x| ≤ L/2, wall-sided above the waterline up to a flat deck.

    Port and starboard sides meet on the keel (z = -T) and on the stem and
    stern lines (x = ±L/2), where the half-breadth vanishes. The deck is split
    across the beam into strips of at most ``panel_size``. The draft is cut
    into at least ``draft_divisions`` rows: the sections are parabolic in z and
    a faceted section loses area ≈ 1/(4 n²) of it (1.6 % for n = 4, 0.25 %
    for n = 10), while along x the loss is 1/n_x². Defaults: the
    ROPOS support ship (L = 69 m, B = 14.5 m, T = 4.9 m).

    ``x_grading`` and ``z_grading`` (0: uniform, 1: fully graded) move the stations
    towards bow and stern (sine law in x) and the rows over the draft towards the keel
    and the waterline (cosine law), where the sections and the flow change fastest
    (:func:`graded`). Every panel stays within ``panel_size``: the counts are the fewest
    whose largest graded spacing (:func:`graded_stretch` × the uniform one: amidships, and
    at mid-draft) is within it, and at least ``draft_divisions`` rows."""
    checks.positive(length=length, beam=beam, draft=draft, freeboard=freeboard, panel_size=panel_size)
    for name, value in (("x_grading", x_grading), ("z_grading", z_grading)):
        if not 0.0 <= value <= 1.0:
            raise ParameterError(name, f"must be within [0, 1], got {value!r}")
    # the fore-port quarter, mirrored fore-aft and port-starboard with the same quad
    # splits: the triangulated hull is exactly symmetric about both planes
    stations = _divisions(0.5 * length * graded_stretch(x_grading), panel_size, minimum=2)
    x = 0.5 * length * graded(np.linspace(0.0, 1.0, stations + 1), x_grading, both_ends=False)
    rows = max(draft_divisions, _divisions(draft * graded_stretch(z_grading), panel_size))
    z = waterline_levels(draft, freeboard, panel_size, rows)
    below = z < 0.0
    z[below] = draft * (graded(1.0 + z[below] / draft, z_grading, both_ends=True) - 1.0)
    xx, zz = np.meshgrid(x, z, indexing="ij")
    yy = wigley_half_breadth(xx, zz, length, beam, draft)
    side = grid_patch(np.stack([xx, yy, zz], axis=-1), reverse=True)
    s = np.linspace(0.0, 1.0, _divisions(beam / 2, panel_size) + 1)
    y_deck = wigley_half_breadth(x, 0.0, length, beam, draft)[:, None] * s[None, :]
    x_deck = np.broadcast_to(x[:, None], y_deck.shape)
    deck = grid_patch(np.stack([x_deck, y_deck, np.full_like(y_deck, freeboard)], axis=-1))
    return assemble([*quadrants(side), *quadrants(deck)])
