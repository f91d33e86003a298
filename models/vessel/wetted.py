"""Instantaneous wetted surface: the triangles of a placed hull clipped at a
free surface, and the force and moment of a field integrated over the wet part.

A triangle with one or two vertices above the free surface is cut where its
edges cross it, found by linear interpolation of the vertices' clearances
d = z − ζ(x, y) along the edges (exact for a flat surface; for waves, an error
of the order of the curvature of ζ times the squared edge length); the cut
points are on the surface by construction (d = 0 there). The wet part of a cut
triangle is a triangle or a quadrilateral; the quadrilateral is taken as the
mean of its two splits into triangles, so that mirror-image triangles give
mirror-image parts (one split would seed roll in head seas).

Quadrature, on every (sub)triangle: weights 1/12 at the three corners and 3/4
at the centroid, ∫_T f dS ≈ A (Σ f_i / 12 + ¾ f_c). It is exact for
polynomials of degree 2 — hence exact for volumes, first and second moments of
a flat-sided body in calm water — the degree of the second-order Gauss rule
MOTSIM used per (sub)panel. Its corner nodes are shared: a field is evaluated
at the wet vertices, the cut points and one centroid per wet (sub)triangle,
about 2 600 points on the default ship against 4 752 for the 3-point Gauss
rule. The fully wetted triangles — most of them — are summed in the body frame
with weights fixed at construction; only the cut ones are integrated afresh.
Points are stored component-first, (3, n): placing them is one small matrix
product.
"""

from __future__ import annotations

import numpy as np

from .kinematics import check_pose, rotation_matrix

CORNER_WEIGHT, CENTROID_WEIGHT = 1.0 / 12.0, 0.75                # quadrature weights over the area
_SCALE = np.array([CORNER_WEIGHT, CORNER_WEIGHT, CORNER_WEIGHT, CENTROID_WEIGHT])
# The wet part of a cut triangle by its local nodes a, b, c, ab, ac (a the odd vertex, ab
# and ac the crossings of its edges from a): one wet vertex a, the triangle (a, ab, ac);
# one dry vertex a, the quadrilateral (b, c, ac, ab) as the mean of its two splits,
# (b, c, ac), (b, ac, ab) and (b, c, ab), (c, ac, ab), each at weight ½
PARTS_ONE_WET = np.array([[0, 3, 4]])
PARTS_ONE_DRY = np.array([[1, 2, 4], [1, 4, 3], [1, 2, 3], [2, 4, 3]])


def cross3(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product of vectors stored component-first, u, v of shape (3, ...) (broadcast)."""
    return np.stack([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


def node_weights(corners: np.ndarray) -> np.ndarray:
    """(6, j, 4) quadrature weights of the three corners and the centroid of triangles
    ``corners`` (3, 3, j: corner, component, triangle; positions about the moment
    centre, n by the right-hand rule on the corners' order): Σ value × weight over a
    triangle's four nodes is (∫ f n dS, ∫ f r × n dS) by the rule of the module doc."""
    r0, r1, r2 = corners
    area = 0.5 * cross3(r1 - r0, r2 - r0)                                       # (3, j)
    arms = [cross3(r, area) for r in (r0, r1, r2)]                              # r_k × A n
    arms.append((arms[0] + arms[1] + arms[2]) / 3.0)                           # the centroid's
    return np.concatenate([area[:, :, None] * _SCALE, np.stack(arms, axis=2) * _SCALE])


class WettedSurface:
    """The triangles of a closed hull, ready to be clipped every time step.

    mesh: hull in the body frame (normals into the fluid); ``reference``: body
    point G (m) the vertices are stored relative to and moments are taken about;
    ``points`` (3, n): the vertices relative to G."""

    def __init__(self, mesh, reference):
        self.reference = np.asarray(reference, float)
        self.triangles = mesh.triangles()
        self.points = np.ascontiguousarray((mesh.vertices - self.reference).T)    # (3, n), body frame about G
        self._columns = tuple(np.ascontiguousarray(self.triangles[:, k]) for k in range(3))
        # each triangle's vertices starting from its first, second and third corner
        self._rotations = np.stack([self.triangles, self.triangles[:, [1, 2, 0]], self.triangles[:, [2, 0, 1]]])
        corners = self.points[:, self.triangles].transpose(2, 0, 1)               # (3 corners, 3, k)
        self._centroids = corners.mean(axis=0)                                     # (3, k)
        weights = node_weights(corners)                                            # (6, k, 4)
        self._corner_weights = np.ascontiguousarray(weights[:, :, :3].transpose(1, 2, 0))  # (k, 3, 6)
        self._centroid_weights = np.ascontiguousarray(weights[:, :, 3].T)          # (k, 6)
        # the vertices' weights summed over every triangle, as if all were fully wetted
        self._vertex_weights = np.zeros((self.points.shape[1], 6))
        np.add.at(self._vertex_weights, self.triangles.ravel(), self._corner_weights.reshape(-1, 6))

    def resultant(self, pose, clearance, field) -> np.ndarray:
        """Force and moment about G of a field f on the wetted part of the hull placed
        at ``pose`` (:mod:`models.vessel.kinematics`): (−∫ f n dS, −∫ f (r − r_G) × n dS),
        earth axes, shape (6,) or (6, m) for a field of shape (points,) or (points, m)
        (N and N·m for a pressure in Pa).

        clearance(x, y, z) -> (p,): height (m) of earth-frame points (coordinate arrays)
        above the free surface (< 0 submerged); field(x, y, z, heights) -> (p,) or
        (p, m): the field at submerged earth-frame points given their clearance (0 at
        the cut points, module doc)."""
        pose = check_pose(pose)
        rot = rotation_matrix(*pose[3:])
        origin = (self.reference + pose[:3])[:, None]
        earth = rot @ self.points + origin
        height = clearance(*earth)
        wet = height < 0.0
        w0, w1, w2 = (wet.take(i) for i in self._columns)
        every = w0 & w1 & w2
        full, partial = np.flatnonzero(every), np.flatnonzero((w0 | w1 | w2) & ~every)
        corners, nodes, whole, cuts = self._cut(partial, w0, w1, w2, height)
        n, c, j = len(height), cuts.shape[1], nodes.shape[1]
        wet_vertices = np.flatnonzero(wet)
        centres = rot @ np.concatenate([self._centroids.take(full, axis=1), corners.mean(axis=0)], axis=1) + origin
        values = field(*np.concatenate([earth.take(wet_vertices, axis=1), centres, rot @ cuts + origin], axis=1),
                       np.concatenate([height.take(wet_vertices), clearance(*centres), np.zeros(c)]))
        rows = values.reshape(len(values), int(np.prod(values.shape[1:]))).T      # (m, points)
        v, f = len(wet_vertices), len(full)
        node_values = np.zeros((len(rows), n + c), values.dtype)                  # vertices, then cut points
        node_values[:, wet_vertices] = rows[:, :v]
        node_values[:, n:] = rows[:, v + f + j:]
        # the vertices' weights of all triangles, less the cut ones' corners, plus the full
        # triangles' centroids
        own = node_values[:, :n].take(self.triangles.take(partial, axis=0), axis=1)      # (m, p, 3)
        body = (node_values[:, :n] @ self._vertex_weights + rows[:, v:v + f] @ self._centroid_weights.take(full, axis=0)
                - own.reshape(len(rows), -1) @ self._corner_weights.take(partial, axis=0).reshape(-1, 6))
        # plus the cut ones' wet parts, split quadrilaterals at weight ½
        weights = node_weights(corners)
        weights[:, whole:] *= 0.5
        split_values = np.concatenate([node_values.take(nodes.T, axis=1), rows[:, v + f:v + f + j, None]], axis=2)
        body += split_values.reshape(len(rows), -1) @ weights.reshape(6, -1).T
        force, moment = body[:, :3].T, body[:, 3:].T
        out = -np.concatenate([rot @ force, rot @ moment])
        return out.reshape((6,) + values.shape[1:])

    def _cut(self, partial, w0, w1, w2, height):
        """The wet parts of the cut triangles ``partial`` (indices) as sub-triangles
        (:data:`PARTS_ONE_WET`, :data:`PARTS_ONE_DRY`): their corners (3 corners, 3, j) (body frame
        about G), each corner's node (3, j) — a vertex index, or n + i for the i-th cut
        point — how many of them, first, are whole (the rest are splits, at weight ½), and
        the cut points (3, 2p) (body frame) where the edges cross the surface by linear
        interpolation of the vertices' ``height``."""
        wa, wb, wc = (w.take(partial) for w in (w0, w1, w2))
        single = (wa.astype(np.int8) + wb + wc) == 1
        # the odd vertex: the lone wet one (single) or the lone dry one
        later = wa != single
        odd = later.astype(np.intp) + (later & (wb != single))
        tri = self._rotations[odd, partial]                                        # (p, 3): a, b, c
        corners = self.points.take(tri, axis=1)                                   # (3, p, 3)
        depth = height.take(tri)
        along = depth[:, :1] / (depth[:, :1] - depth[:, 1:])                       # (p, 2): on ab, ac
        cuts = corners[:, :, :1] + along * (corners[:, :, 1:] - corners[:, :, :1])  # (3, p, 2)
        n, p = len(height), len(partial)
        local = np.concatenate([corners, cuts], axis=2).reshape(3, -1)            # a, b, c, ab, ac per row
        ids = np.concatenate([tri, np.arange(n, n + 2 * p).reshape(p, 2)], axis=1).ravel()
        ones, twos = np.flatnonzero(single), np.flatnonzero(~single)
        pick = np.concatenate([(5 * ones[:, None] + PARTS_ONE_WET).ravel(),
                               (5 * twos[:, None, None] + PARTS_ONE_DRY).ravel()]).reshape(-1, 3).T  # (3, j) into local
        return local.take(pick, axis=1).transpose(1, 0, 2), ids.take(pick), len(ones), cuts.reshape(3, -1)
