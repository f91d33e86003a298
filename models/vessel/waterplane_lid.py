"""Lid on the interior free surface of a closed hull mesh (z = 0, body frame, m), the
panels with which the BEM removes the irregular frequencies
(:mod:`models.vessel.hydrodb_build`).

The lid is made like capytaine's ``generate_lid``: the squares of a regular grid at z = 0
whose four corners all lie inside the hull (a staircase just inside the waterline), of
about the hull's panel size. Here the grid can start on the planes x = 0 and y = 0, so
that the lid of a hull symmetric about them is made of one quadrant (or half) and its
mirror images, as the BEM's symmetric solution needs; inside is decided by the winding
number of the closed hull (:func:`~models.vessel.mesh.winding_numbers`), so it holds for
hulls of several bodies (the semi-submersible's columns) as well.
"""
from __future__ import annotations

import numpy as np

from .mesh import Mesh, winding_numbers


def grid_lines(low: float, high: float, spacing: float, from_zero: bool) -> np.ndarray:
    """Grid coordinates from ``low`` (or 0 if ``from_zero``) to ``high`` (m), evenly
    spaced at most ``spacing`` (m) apart."""
    start = 0.0 if from_zero else low
    return np.linspace(start, high, max(1, int(np.ceil((high - start) / spacing - 1e-9))) + 1)


def waterplane_lid(mesh: Mesh, spacing: float, from_zero=(False, False)) -> Mesh | None:
    """The lid (module doc) of the closed hull ``mesh``: grid squares of side at most
    ``spacing`` (m) over the wetted part's extent in x and y, from x = 0 (y = 0) where
    ``from_zero[0]`` (``[1]``) is set, kept when their corners lie inside the hull
    (tested 1e-6 of the hull's extent below z = 0, so that a panel on the waterplane does
    not make it ambiguous). Normals point down (into the water below the lid). None if
    no square fits."""
    if not spacing > 0:
        raise ValueError(f"lid spacing must be positive, got {spacing!r} m")
    wet = mesh.vertices[mesh.faces[mesh.wetted].ravel()]
    if len(wet) == 0:
        return None
    x, y = (grid_lines(wet[:, k].min(), wet[:, k].max(), spacing, from_zero[k]) for k in (0, 1))
    xx, yy = np.meshgrid(x, y, indexing="ij")
    corners = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, -1e-6 * mesh.extent)])
    inside = (winding_numbers(mesh, corners, chunk=32) > 0.5).reshape(xx.shape)
    index = np.arange(xx.size).reshape(xx.shape)
    # counter-clockwise seen from below: (i, j) → (i, j+1) → (i+1, j+1) → (i+1, j)
    cells = np.stack([index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]], axis=-1)
    keep = inside[:-1, :-1] & inside[:-1, 1:] & inside[1:, 1:] & inside[1:, :-1]
    if not keep.any():
        return None
    used, faces = np.unique(cells[keep], return_inverse=True)
    corners[:, 2] = 0.0
    return Mesh(corners[used], faces.reshape(-1, 4))
