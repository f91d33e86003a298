"""Building blocks for parametric hull meshes: structured patches, planar
("plan") meshes seen from above, and their vertical extrusion into prisms.

A *patch* is a pair ``(vertices (n, 3), faces (m, 4))``; patches that share
edges are stitched by :func:`assemble`. A *plan* is a planar mesh at z = 0
whose panels are counter-clockwise seen from above (normals +z). Lengths in
m, angles in rad, body frame (x forward, y port, z up).
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh, weld


def grid_patch(points, reverse: bool = False):
    """Patch of quads on a structured grid ``points`` (ni, nj, 3).

    Quad (i, j) → (i+1, j) → (i+1, j+1) → (i, j+1): its normal is
    ∂P/∂i × ∂P/∂j; ``reverse`` flips it."""
    points = np.asarray(points, dtype=float)
    ni, nj = points.shape[:2]
    idx = np.arange(ni * nj).reshape(ni, nj)
    quads = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], axis=-1).reshape(-1, 4)
    if reverse:
        quads = quads[:, ::-1]
    return points.reshape(-1, 3), quads


def mirrored(patch, axis: int = 1):
    """``patch`` mirrored in the plane through the origin normal to ``axis`` (1: the
    centre plane y = 0, 0: the midship plane x = 0), normals still outward. Its quads
    keep their split diagonal (0-2, :meth:`Mesh.triangles`), so the triangles are the
    exact mirror images of the patch's and a hull made of both is symmetric to
    round-off (no spurious roll moment, no shift of the centre of buoyancy)."""
    vertices, quads = patch
    flip = np.ones(3)
    flip[axis] = -1.0
    return vertices * flip, np.asarray(quads)[:, [0, 3, 2, 1]]


def quadrants(patch) -> list:
    """``patch`` (on x ≥ 0, y ≥ 0) and its mirror images in x = 0, y = 0 and both."""
    aft = mirrored(patch, axis=0)
    return [patch, aft, mirrored(patch), mirrored(aft)]


def stitch(patches) -> Mesh:
    """Concatenate patches and weld their shared vertices into one mesh."""
    vertices, faces, offset = [], [], 0
    for v, f in patches:
        vertices.append(v)
        faces.append(np.asarray(f) + offset)
        offset += len(v)
    return weld(np.concatenate(vertices), np.concatenate(faces))


def assemble(patches) -> Mesh:
    """Stitch patches into one hull mesh and check that it is closed and
    outward-oriented (raises :class:`MeshError`)."""
    mesh = stitch(patches)
    mesh.check_closed()
    return mesh


def as_patch(plan: Mesh, z: float, reverse: bool = False):
    """A plan placed at height ``z``; ``reverse`` makes its normal point down."""
    v = plan.vertices.copy()
    v[:, 2] = z
    f = plan.faces
    if reverse:
        f = plan.flipped().faces
    return v, f


def rectangle(x0: float, x1: float, y0: float, y1: float, nx: int, ny: int):
    """Planar patch of nx × ny quads on [x0, x1] × [y0, y1] (z = 0), normal +z."""
    x, y = np.meshgrid(np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1), indexing="ij")
    return grid_patch(np.stack([x, y, np.zeros_like(x)], axis=-1))


def ring_between(inner, outer, n_layers: int):
    """Planar patch of quads between two closed polylines with the same number
    of nodes, ``inner`` and ``outer`` (k, 2), both counter-clockwise; node i of
    one is joined to node i of the other by straight lines (an O-grid)."""
    inner, outer = np.asarray(inner, float), np.asarray(outer, float)
    s = np.linspace(0.0, 1.0, n_layers + 1)[None, :, None]
    inner, outer = np.vstack([inner, inner[:1]]), np.vstack([outer, outer[:1]])   # close the loops
    pts = inner[:, None, :] * (1 - s) + outer[:, None, :] * s
    pts = np.concatenate([pts, np.zeros(pts.shape[:2] + (1,))], axis=-1)
    return grid_patch(pts, reverse=True)


def disk(centre, radius: float, angles, n_rings: int):
    """Planar patch filling the polygon of nodes ``centre + radius·(cos, sin)(angles)``
    (angles increasing, counter-clockwise): ``n_rings`` rings of quads around a
    central fan of triangles."""
    centre = np.asarray(centre, float)
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    radii = radius * np.arange(1, n_rings + 1) / n_rings
    patches = [ring_between(centre + r0 * unit, centre + r1 * unit, 1) for r0, r1 in zip(radii[:-1], radii[1:])]
    k = len(angles)
    fan_v = np.vstack([np.append(centre, 0.0), np.column_stack([centre + radii[0] * unit, np.zeros(k)])])
    nxt = 1 + (np.arange(k) + 1) % k
    fan_f = np.column_stack([np.zeros(k, int), 1 + np.arange(k), nxt, nxt])   # triangles (centre, i, i+1)
    return [(fan_v, fan_f)] + patches


def boundary_edges(plan_mesh: Mesh) -> np.ndarray:
    """(e, 2) directed boundary edges of a plan (interior on their left)."""
    f = plan_mesh.faces
    e = np.stack([f, np.roll(f, -1, axis=1)], axis=-1).reshape(-1, 2)
    e = e[e[:, 0] != e[:, 1]]
    n = len(plan_mesh.vertices)
    keys = e[:, 0] * n + e[:, 1]
    return e[~np.isin(e[:, 1] * n + e[:, 0], keys)]


def walls(plan_mesh: Mesh, z_levels):
    """Vertical wall patch on the boundary of a plan, between successive
    ``z_levels`` (increasing), normals outward (to the right of each edge)."""
    e = boundary_edges(plan_mesh)
    xy = plan_mesh.vertices[:, :2]
    z = np.asarray(z_levels, float)
    nz = len(z)
    a = np.repeat(xy[e[:, 0]], nz, axis=0)
    b = np.repeat(xy[e[:, 1]], nz, axis=0)
    zz = np.tile(z, len(e))[:, None]
    vertices = np.vstack([np.hstack([a, zz]), np.hstack([b, zz])])
    base = (np.arange(len(e))[:, None] * nz + np.arange(nz - 1)[None, :]).reshape(-1)
    m = len(e) * nz
    faces = np.column_stack([base, base + m, base + m + 1, base + 1])
    return vertices, faces


def quarter_prism(plan, rim, z_levels) -> list:
    """Patches of a closed prism symmetric about x = 0 and y = 0 from its quarter on
    x ≥ 0, y ≥ 0: ``plan``, a planar patch (z ignored, normals +z) covering the quarter,
    and ``rim`` (k, 2), its outer boundary from the +x axis to the +y axis (counter-
    clockwise seen from above), extruded between ``z_levels[0]`` and ``z_levels[-1]``
    (walls split at every level). The quarter is mirrored with its quad splits
    (:func:`quadrants`), so the hull's triangles are mirror images of each other."""
    vertices, faces = plan
    z = np.asarray(z_levels, float)
    bottom, deck = vertices.copy(), vertices.copy()
    bottom[:, 2], deck[:, 2] = z[0], z[-1]
    rim = np.asarray(rim, float)
    wall = np.concatenate([np.repeat(rim[:, None, :], len(z), axis=1),
                           np.broadcast_to(z[None, :, None], (len(rim), len(z), 1))], axis=-1)
    return [*quadrants((bottom, np.asarray(faces)[:, ::-1])), *quadrants((deck, faces)),
            *quadrants(grid_patch(wall))]


def quarter_disk(radius: float, angles, n_rings: int):
    """The quarter x ≥ 0, y ≥ 0 of the polygon of nodes ``radius·(cos, sin)(angles)``,
    ``angles`` increasing from 0 to π/2 inclusive, as a planar patch (normals +z) of
    ``n_rings`` rings of quads (the innermost collapse into triangles at the centre when
    welded), and its outer rim (k, 2) from the +x axis to the +y axis."""
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    unit[-1, 0] = unit[0, 1] = 0.0                         # exactly on the axes: the mirrors weld
    radii = radius * np.arange(n_rings + 1) / n_rings
    pts = radii[None, :, None] * unit[:, None, :]           # (angles, rings, 2)
    return grid_patch(np.concatenate([pts, np.zeros(pts.shape[:2] + (1,))], axis=-1), reverse=True), radius * unit


def waterline_levels(draft: float, freeboard: float, dz: float, min_below: int = 1) -> np.ndarray:
    """Heights from -draft to +freeboard with spacing at most ``dz``, at least
    ``min_below`` intervals below the waterline and a node exactly on z = 0."""
    below = np.linspace(-draft, 0.0, max(min_below, int(np.ceil(draft / dz))) + 1)
    above = np.linspace(0.0, freeboard, max(1, int(np.ceil(freeboard / dz))) + 1)
    return np.concatenate([below, above[1:]])


def area_preserving_radius(radius: float, angles) -> float:
    """Radius of the polygon with nodes at ``angles`` whose area equals πR²
    (the thesis's correction, eq. 12: an inscribed polygon loses waterplane
    area and displacement, which matters for small-waterplane hulls)."""
    dtheta = np.diff(np.append(angles, angles[0] + 2 * np.pi))
    return radius * np.sqrt(2 * np.pi / np.sin(dtheta).sum())
