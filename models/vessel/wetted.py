"""Instantaneous wetted surface: triangles of a placed hull clipped at a
free surface, with a second-order Gauss rule on every (sub)triangle.

Vectorised NumPy; this runs every time step. A triangle with one or two
vertices above the surface is cut where its edges cross it, the crossing
point found by linear interpolation of the vertical clearance d = z − ζ(x, y)
along the edge (exact for a flat surface; for waves, an error of the order
of the curvature of ζ times the squared edge length). The kept part is one
or two triangles of the same orientation.

Quadrature: the symmetric 3-point rule with points at barycentric
coordinates (2/3, 1/6, 1/6) and permutations, weights 1/3 — exact for
polynomials of degree 2, hence exact for volumes, first and second moments
of a flat-sided body in calm water (MOTSIM used second-order Gauss
quadrature per (sub)panel).
"""

from __future__ import annotations

import numpy as np

def cross_rows(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross is slow on small rows)."""
    return np.stack([u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1],
                     u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
                     u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]], axis=1)


def _pick(rotation, i0, i1, i2):
    """Vertex indices after cyclically rotating each triangle by ``rotation`` (0, 1, 2)."""
    first = np.where(rotation == 0, i0, np.where(rotation == 1, i1, i2))
    second = np.where(rotation == 0, i1, np.where(rotation == 1, i2, i0))
    third = np.where(rotation == 0, i2, np.where(rotation == 1, i0, i1))
    return first, second, third


def clip_triangles(vertices: np.ndarray, clearance: np.ndarray, tri: np.ndarray):
    """Submerged parts of the triangles ``tri`` (k, 3) of a placed surface.

    vertices (n, 3): positions; clearance (n,): height of each vertex above the
    free surface (< 0 submerged). Returns the corners (a, b, c), each (j, 3),
    of triangles covering the part with clearance ≤ 0, oriented as their
    parent (axis reductions are avoided: they are slow on (k, 3) arrays, and
    rows are gathered by ``take``/``compress``: 3–4× faster than fancy indexing)."""
    i0, i1, i2 = tri[:, 0], tri[:, 1], tri[:, 2]
    d0, d1, d2 = clearance[i0], clearance[i1], clearance[i2]
    w0, w1, w2 = d0 < 0.0, d1 < 0.0, d2 < 0.0
    n_wet = w0.astype(np.int8) + w1 + w2
    full = n_wet == 3
    corners = [[vertices.take(i.compress(full), axis=0)] for i in (i0, i1, i2)]
    for count in (1, 2):
        sel = n_wet == count
        if not sel.any():
            continue
        odd = (w0, w1) if count == 1 else (~w0, ~w1)      # the lone wet / lone dry vertex
        rotation = np.where(odd[0].compress(sel), 0, np.where(odd[1].compress(sel), 1, 2))
        ia, ib, ic = _pick(rotation, i0.compress(sel), i1.compress(sel), i2.compress(sel))
        a, b, c = (vertices.take(i, axis=0) for i in (ia, ib, ic))
        da, db, dc = clearance.take(ia), clearance.take(ib), clearance.take(ic)
        ab = a + (da / (da - db))[:, None] * (b - a)
        ac = a + (da / (da - dc))[:, None] * (c - a)
        if count == 1:                                    # only a is wet
            new = [(a, ab, ac)]
        else:                                             # a is dry: quad b, c, ac, ab
            new = [(b, c, ac), (b, ac, ab)]
        for t in new:
            for k in range(3):
                corners[k].append(t[k])
    return tuple(np.concatenate(c) for c in corners)


def quadrature(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gauss points of triangles (a, b, c) (each (j, 3)): a (3j, 3) array, the
    j first points, then the j second, then the j third; and each triangle's
    vector area over 3, n·S/3 (j, 3), m², the weight of each of its points
    (n by the right-hand rule on a → b → c)."""
    s = (a + b + c) / 6.0
    points = np.concatenate([s + 0.5 * a, s + 0.5 * b, s + 0.5 * c])
    return points, cross_rows(b - a, c - a) / 6.0


class WettedSurface:
    """The triangles of a closed hull, ready to be clipped every time step.

    mesh: hull in the body frame; ``reference``: body point (m) the vertices
    are stored relative to (G), so placing them is one matrix product."""

    def __init__(self, mesh, reference):
        self.reference = np.asarray(reference, float)
        self.vertices = mesh.vertices - self.reference
        self.triangles = mesh.triangles()

    def gauss(self, earth_vertices: np.ndarray, clearance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gauss points and weights (see :func:`quadrature`) of the wetted part,
        given the placed vertices (n, 3) and their clearance (n,) above the free
        surface (< 0 submerged)."""
        return quadrature(*clip_triangles(earth_vertices, clearance, self.triangles))


def per_triangle(values: np.ndarray) -> np.ndarray:
    """Sum over the 3 Gauss points of each triangle of point ``values``
    ((3j,) or (3j, m), ordered as :func:`quadrature` returns points)."""
    j = len(values) // 3
    return values[:j] + values[j:2 * j] + values[2 * j:]


def pressure_resultant(pressure: np.ndarray, points: np.ndarray, weight: np.ndarray,
                       centre: np.ndarray) -> np.ndarray:
    """Force and moment about ``centre`` of a pressure on the wetted surface:
    (6, m) = (−∫ p n dS, −∫ p (r − centre) × n dS) for ``pressure`` (3j, m)
    at the Gauss ``points`` (3j, 3) with ``weight`` (j, 3) from :func:`quadrature`
    (any pressure unit; N and N·m for Pa)."""
    arm = points - centre
    ax, ay, az = (per_triangle(pressure * arm[:, i:i + 1]) for i in range(3))
    wx, wy, wz = weight.T
    force = per_triangle(pressure).T @ weight
    moment = np.stack([ay.T @ wz - az.T @ wy, az.T @ wx - ax.T @ wz, ax.T @ wy - ay.T @ wx], axis=1)
    return -np.concatenate([force, moment], axis=1).T
