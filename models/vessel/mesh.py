"""Closed panel mesh of a hull, with the checks a hull mesh must pass.

Frame: body frame, metres; x forward, y to port, z up, origin on the calm
waterline amidships. Panels are planar-ish quadrilaterals or triangles; a
triangle is stored as a quad whose last vertex repeats the third (the NEMOH /
WAMIT convention), so ``faces`` is always an ``(m, 4)`` integer array.

Orientation: vertices of a panel are listed counter-clockwise seen from the
fluid, so panel normals point INTO the fluid (outward from the hull), as in
MOTSIM, capytaine and WAMIT.

A hull mesh for the non-linear Froude-Krylov force must be the whole hull up
to the uppermost watertight deck: a closed, consistently oriented surface
without internal ("facing") panels. :meth:`Mesh.check_closed` enforces the
first two, :func:`facing_panels` finds the third.
"""

from __future__ import annotations

import numpy as np


class MeshError(ValueError):
    """A mesh is unusable as a hull: open, badly oriented, degenerate or invalid."""


class Mesh:
    """Panel mesh: ``vertices`` (n, 3) in m and ``faces`` (m, 4) vertex indices.

    The constructor validates shapes, finiteness and index ranges, and rejects
    degenerate panels (zero area); it does not require the surface to be
    closed (call :meth:`check_closed` for that).
    """

    def __init__(self, vertices, faces):
        vertices = np.array(vertices, dtype=float)
        faces = np.array(faces, dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise MeshError(f"mesh vertices must have shape (n, 3), got {vertices.shape}")
        if not np.all(np.isfinite(vertices)):
            raise MeshError("mesh vertices contain NaN or infinite coordinates")
        if faces.ndim != 2 or faces.shape[1] not in (3, 4) or len(faces) == 0:
            raise MeshError(f"mesh faces must have shape (m, 3) or (m, 4) with m > 0, got {faces.shape}")
        if faces.shape[1] == 3:
            faces = np.column_stack([faces, faces[:, 2]])
        if faces.min() < 0 or faces.max() >= len(vertices):
            raise MeshError("mesh faces refer to vertex indices out of range")
        self.vertices = vertices
        self.faces = faces
        self.vertices.flags.writeable = False
        self.faces.flags.writeable = False
        bad = np.flatnonzero(self.areas <= 1e-12 * max(1.0, self.extent) ** 2)
        if bad.size:
            raise MeshError(f"{bad.size} degenerate (zero-area) panels, first index {bad[0]}")

    # ------------------------------------------------------------------ geometry
    @property
    def extent(self) -> float:
        """Largest side of the bounding box, m."""
        return float(np.ptp(self.vertices, axis=0).max())

    @property
    def is_triangle(self) -> np.ndarray:
        """(m,) bool: panel is a triangle (last index repeats the third)."""
        return self.faces[:, 3] == self.faces[:, 2]

    def triangles(self) -> np.ndarray:
        """(k, 3) vertex indices: quads split along their 0-2 diagonal."""
        quads = self.faces[~self.is_triangle]
        return np.concatenate([self.faces[:, :3], quads[:, [0, 2, 3]]])

    def _triangle_terms(self):
        tri = self.triangles()
        p = self.vertices[tri]
        cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        owner = np.concatenate([np.arange(len(self.faces)), np.flatnonzero(~self.is_triangle)])
        return owner, 0.5 * cross, p.mean(axis=1)

    @property
    def areas(self) -> np.ndarray:
        """(m,) panel areas, m² (a quad is the sum of its two triangles)."""
        owner, vec_area, _ = self._triangle_terms()
        return np.bincount(owner, np.linalg.norm(vec_area, axis=1), minlength=len(self.faces))

    @property
    def normals(self) -> np.ndarray:
        """(m, 3) unit normals, pointing into the fluid."""
        owner, vec_area, _ = self._triangle_terms()
        n = np.zeros((len(self.faces), 3))
        np.add.at(n, owner, vec_area)
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    @property
    def centroids(self) -> np.ndarray:
        """(m, 3) panel centroids (area-weighted over the two triangles of a quad), m."""
        owner, vec_area, centre = self._triangle_terms()
        a = np.linalg.norm(vec_area, axis=1)
        c = np.zeros((len(self.faces), 3))
        np.add.at(c, owner, centre * a[:, None])
        return c / np.bincount(owner, a, minlength=len(self.faces))[:, None]

    @property
    def wetted(self) -> np.ndarray:
        """Indices of the panels reaching below the waterplane z = 0 (the hull at rest):
        those the BEM solves and the waterplane lid closes."""
        return np.flatnonzero(self.vertices[self.faces][..., 2].min(axis=1) < 0.0)

    @property
    def enclosed_volume(self) -> float:
        """Signed volume enclosed by the surface, m³ (divergence theorem, exact
        for the triangulated surface); positive when normals point outward."""
        p = self.vertices[self.triangles()]
        return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)

    # ------------------------------------------------------------------ checks
    def _directed_edges(self) -> np.ndarray:
        f = self.faces
        nxt = np.roll(f, -1, axis=1)
        e = np.stack([f, nxt], axis=-1).reshape(-1, 2)
        return e[e[:, 0] != e[:, 1]]

    def check_closed(self) -> None:
        """Raise :class:`MeshError` unless the surface is closed, manifold and
        consistently oriented with normals pointing out of the enclosed volume.

        Closed and consistent: every directed edge a→b occurs exactly once and
        its reverse b→a exactly once.
        """
        e = self._directed_edges()
        n = len(self.vertices)
        key = e[:, 0] * n + e[:, 1]
        uniq, count = np.unique(key, return_counts=True)
        if np.any(count > 1):
            raise MeshError(
                f"mesh is not consistently oriented or not manifold: {int(np.sum(count > 1))} "
                "directed edges are used by more than one panel (neighbouring normals disagree)")
        reverse = e[:, 1] * n + e[:, 0]
        open_edges = int(np.sum(~np.isin(reverse, uniq)))
        if open_edges:
            raise MeshError(
                f"mesh is not watertight: {open_edges} edges belong to a single panel. "
                "The non-linear Froude-Krylov force needs the whole hull up to a closed deck, "
                "not only the wetted surface")
        if self.enclosed_volume <= 0.0:
            raise MeshError(
                "mesh normals point into the hull (enclosed volume is negative); "
                "normals must point into the fluid — use Mesh.flipped()")

    # ------------------------------------------------------------------ transforms
    def flipped(self) -> "Mesh":
        """Same surface with every panel's orientation (normal) reversed."""
        reversed_faces = np.where(self.is_triangle[:, None],
                                  self.faces[:, [0, 2, 1, 1]], self.faces[:, [0, 3, 2, 1]])
        return Mesh(self.vertices, reversed_faces)

    def subdivided(self) -> "Mesh":
        """The same faceted surface with every panel split in 4 at its edge midpoints
        (a quad also at its vertex mean; a triangle into 4 triangles), welded: 4× the
        panels, orientation kept."""
        p = self.vertices[self.faces]                                  # (m, 4, 3)
        mid = 0.5 * (p + np.roll(p, -1, axis=1))                      # edge k: vertex k → k+1
        centre = p.mean(axis=1)
        quads = [np.stack([p[:, k], mid[:, k], centre, mid[:, k - 1]], axis=1) for k in range(4)]
        tri = p[self.is_triangle]
        m = mid[self.is_triangle][:, [0, 1, 3]]                       # a triangle's edge 2 is its 3 → 0
        triangles = [np.stack(t, axis=1) for t in ((tri[:, 0], m[:, 0], m[:, 2]), (m[:, 0], tri[:, 1], m[:, 1]),
                                                  (m[:, 2], m[:, 1], tri[:, 2]), (m[:, 0], m[:, 1], m[:, 2]))]
        cells = np.concatenate([q[~self.is_triangle] for q in quads]
                               + [np.concatenate([t, t[:, 2:]], axis=1) for t in triangles])
        return weld(cells.reshape(-1, 3), np.arange(4 * len(cells)).reshape(-1, 4), 1e-9 * max(1.0, self.extent))

    def translated(self, offset) -> "Mesh":
        """Mesh moved by ``offset`` (3,), m."""
        return Mesh(self.vertices + np.asarray(offset, dtype=float), self.faces)


def mirror_half(mesh: Mesh, panels, axis: int) -> np.ndarray | None:
    """Of the panels ``panels`` (indices into ``mesh.faces``), those on the positive side
    of the plane {coordinate ``axis`` = 0} (axis 0: x = 0, 1: y = 0), if the others are
    their mirror images about that plane (each panel's vertices, to 1e-9 of the mesh's
    extent) and none has its centroid on it; else None."""
    panels = np.asarray(panels, dtype=np.int64)
    points = mesh.vertices[mesh.faces[panels]]                                   # (k, 4, 3)
    side = points.mean(axis=1)[:, axis]
    tol = 1e-9 * max(1.0, mesh.extent)
    positive, negative = side > tol, side < -tol
    if not np.all(positive | negative) or positive.sum() != negative.sum():
        return None
    mirrored = points[positive].copy()
    mirrored[..., axis] *= -1.0
    if not np.array_equal(_panel_keys(mirrored, tol), _panel_keys(points[negative], tol)):
        return None
    return panels[positive]


def _panel_keys(points, tol: float) -> np.ndarray:
    """(k, 12) panels ``points`` (k, 4, 3) as rows of integer grid coordinates (grid
    ``tol``; a triangle's repeated vertex as the smallest integer), each row's vertices
    and then the rows in lexicographic order: equal for two sets of the same panels,
    whatever their order and vertex order."""
    grid = np.round(points / tol).astype(np.int64)
    grid[np.all(grid[:, 3] == grid[:, 2], axis=1), 3] = np.iinfo(np.int64).min
    order = np.lexsort((grid[..., 2], grid[..., 1], grid[..., 0]), axis=-1)
    rows = np.take_along_axis(grid, order[..., None], axis=1).reshape(len(grid), -1)
    return rows[np.lexsort(rows.T[::-1])]


def weld(vertices, faces, tol: float = 1e-7) -> Mesh:
    """Merge vertices closer than ``tol`` (m, on a grid of that size) and clean
    the panels this collapses: a quad with two equal consecutive vertices
    becomes a triangle, a panel with fewer than three distinct vertices is
    dropped. Used to stitch hull patches that share edges."""
    vertices = np.asarray(vertices, dtype=float)
    keys = np.round(vertices / tol).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    f = inverse.reshape(-1)[np.asarray(faces, dtype=np.int64)]
    cleaned = []
    for face in f:
        keep = [v for i, v in enumerate(face) if v != face[(i + 1) % len(face)]]
        if len(set(keep)) >= 3:
            cleaned.append(keep + [keep[-1]] * (4 - len(keep)))
    return Mesh(vertices[first], np.array(cleaned))


def winding_numbers(mesh: Mesh, points, chunk: int = 256) -> np.ndarray:
    """(p,) winding number of the closed ``mesh`` around each of ``points`` (p, 3):
    1 inside, 0 outside for a closed mesh with outward normals (sum of the
    solid angles of its triangles, van Oosterom & Strackee 1983, over 4π)."""
    tri = mesh.vertices[mesh.triangles()]
    points = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        r = tri[None, :, :, :] - points[s:s + chunk, None, None, :]
        a, b, c = r[..., 0, :], r[..., 1, :], r[..., 2, :]
        la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
        num = np.einsum("...i,...i->...", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("...i,...i->...", a, b) * lc
               + np.einsum("...i,...i->...", a, c) * lb + np.einsum("...i,...i->...", b, c) * la)
        out[s:s + chunk] = 2.0 * np.arctan2(num, den).sum(axis=1) / (4.0 * np.pi)
    return out


def facing_panels(mesh: Mesh) -> np.ndarray:
    """Indices of internal ("facing") panels: panels whose fluid side lies
    inside the hull volume, left where components were meshed as separate
    closed volumes that touch (the thesis, §4.3.2, found these corrupt the
    radiation solution). Test point of each panel: the centroid of its first
    triangle (a point on the surface even for a warped quad) moved 1e-4 ×
    panel size along that triangle's normal; it must lie outside the hull. Cost O(panels²)
    (a build-time check: ~1 s for 1400 panels)."""
    owner, vec_area, centre = mesh._triangle_terms()
    first = np.unique(owner, return_index=True)[1]
    a = np.linalg.norm(vec_area[first], axis=1)[:, None]
    probe = centre[first] + 1e-4 * np.sqrt(a) * vec_area[first] / a
    return np.flatnonzero(winding_numbers(mesh, probe) > 0.5)
