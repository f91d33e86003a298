"""Compiled (numba) twin of the wetted-surface pressure resultant, for the non-linear
Froude-Krylov force every time step.

The same clipping, quadrature and Wheeler-stretched pressure as
:meth:`models.vessel.wetted.WettedSurface.resultant` with the head of
:meth:`models.vessel.waves.WaveField.stretched_head`, written as loops over vertices,
triangles and nodes: NumPy's per-call cost (about 150 array operations a step, most of
them on a few hundred elements) is what bounds the vectorised version, not arithmetic.
One compiled call (:func:`stretched_head_resultant`) does the whole step: it places the
vertices, builds the single-depth Taylor table of the elevation over their span
(:mod:`models.vessel.wave_kernels`), clips the triangles and lists the quadrature nodes
(wet vertices, centroids of the wet (sub)triangles, cut points) with their clearance
(:func:`wet_nodes`), builds the lattice Taylor table of the stretched pressure over the
nodes' span, and sums the rule of :mod:`models.vessel.wetted` over the wet
(sub)triangles (:func:`head_resultant`). Optional: without numba the vectorised version
runs (the FMU lists numba in its requirements but runs without it); the two agree to round-off
(``tests/test_vessel_wetted.py``). Earth frame, m; moments about G.
"""

from __future__ import annotations

import math

import numpy as np

from models.jit import njit

from .kinematics import rotation_matrix
from .wave_kernels import lattice_table, lattice_values, row_table, row_values
from .wetted import CENTROID_WEIGHT, CORNER_WEIGHT, PARTS_ONE_DRY, PARTS_ONE_WET


@njit
def _add_node(xyz, s, depth, count, x, y, z, along, clearance):
    """Store node ``count`` (earth position, along-wave coordinate, clearance); returns count + 1."""
    xyz[0, count], xyz[1, count], xyz[2, count] = x, y, z
    s[count], depth[count] = along, clearance
    return count + 1


@njit
def place(points, rot, origin, cos_b, sin_b, earth, along):
    """Place the body-frame ``points`` (3, n) about G by ``rot``, ``origin`` (G, earth):
    fills ``earth`` (3, n) and their along-wave coordinate ``along`` (n,); returns its
    least and greatest value (m)."""
    lo, hi = np.inf, -np.inf
    for v in range(points.shape[1]):
        for r in range(3):
            earth[r, v] = rot[r, 0] * points[0, v] + rot[r, 1] * points[1, v] + rot[r, 2] * points[2, v] + origin[r]
        along[v] = earth[0, v] * cos_b + earth[1, v] * sin_b
        lo, hi = min(lo, along[v]), max(hi, along[v])
    return lo, hi


@njit
def wet_nodes(triangles, cos_b, sin_b, earth, along_v, height, node_of, xyz, s, depth, tris, weight):
    """Clip the triangles (k, 3) of the vertices placed by :func:`place` (``earth``,
    ``along_v``) at the free surface, given the vertices' clearance ``height`` (n,) (m, < 0
    wet). Fills the scratch arrays ``node_of`` (n,), the nodes' earth positions ``xyz``
    (3, n + 7k), along-wave coordinate ``s`` and clearance ``depth`` — for the centroids,
    their height z instead: :func:`stretched_head_resultant` subtracts ζ — and the wet
    (sub)triangles' corner and centroid nodes ``tris`` (4k, 4) and weights ``weight``
    (4k,); returns the numbers of nodes and of (sub)triangles."""
    n, k = earth.shape[1], triangles.shape[0]
    count, j = 0, 0
    for v in range(n):
        node_of[v] = -1
        if height[v] < 0.0:
            node_of[v] = count
            count = _add_node(xyz, s, depth, count, earth[0, v], earth[1, v], earth[2, v], along_v[v], height[v])
    corner = np.empty((5, 3))
    ids = np.empty(5, np.int64)
    for t in range(k):
        i0, i1, i2 = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        wet = int(height[i0] < 0.0) + int(height[i1] < 0.0) + int(height[i2] < 0.0)
        if wet == 0:
            continue
        single = wet == 1
        if wet == 3:
            for r in range(3):
                corner[0, r], corner[1, r], corner[2, r] = earth[r, i0], earth[r, i1], earth[r, i2]
            ids[0], ids[1], ids[2] = node_of[i0], node_of[i1], node_of[i2]
            share = 1.0
            pieces = 1
        else:
            odd = 0 if (height[i0] < 0.0) == single else (1 if (height[i1] < 0.0) == single else 2)
            tri = (i0, i1, i2)
            ia, ib, ic = tri[odd], tri[(odd + 1) % 3], tri[(odd + 2) % 3]
            tb = height[ia] / (height[ia] - height[ib])
            tc = height[ia] / (height[ia] - height[ic])
            for r in range(3):
                corner[0, r], corner[1, r], corner[2, r] = earth[r, ia], earth[r, ib], earth[r, ic]
                corner[3, r] = earth[r, ia] + tb * (earth[r, ib] - earth[r, ia])
                corner[4, r] = earth[r, ia] + tc * (earth[r, ic] - earth[r, ia])
            ids[0], ids[1], ids[2] = node_of[ia], node_of[ib], node_of[ic]
            for q in (3, 4):
                ids[q] = count
                count = _add_node(xyz, s, depth, count, corner[q, 0], corner[q, 1], corner[q, 2],
                                  corner[q, 0] * cos_b + corner[q, 1] * sin_b, 0.0)
            pieces = len(PARTS_ONE_WET) if single else len(PARTS_ONE_DRY)
            share = 1.0 if single else 0.5
        for p in range(pieces):
            if wet == 3:
                a, b, c = 0, 1, 2
            elif single:
                a, b, c = PARTS_ONE_WET[0, 0], PARTS_ONE_WET[0, 1], PARTS_ONE_WET[0, 2]
            else:
                a, b, c = PARTS_ONE_DRY[p, 0], PARTS_ONE_DRY[p, 1], PARTS_ONE_DRY[p, 2]
            cx = (corner[a, 0] + corner[b, 0] + corner[c, 0]) / 3.0
            cy = (corner[a, 1] + corner[b, 1] + corner[c, 1]) / 3.0
            cz = (corner[a, 2] + corner[b, 2] + corner[c, 2]) / 3.0
            along = cx * cos_b + cy * sin_b
            tris[j, 0], tris[j, 1], tris[j, 2], tris[j, 3] = ids[a], ids[b], ids[c], count
            weight[j] = share
            count = _add_node(xyz, s, depth, count, cx, cy, cz, along, cz)
            j += 1
    return count, j


@njit
def head_resultant(xyz, head, tris, weight, j, origin):
    """(6,) −(∫ h n dS, ∫ h (r − G) × n dS) of the head ``head`` (m) at the nodes ``xyz`` over
    the wet (sub)triangles of :func:`wet_nodes`."""
    out = np.zeros(6)
    ox, oy, oz = origin[0], origin[1], origin[2]
    for t in range(j):
        c0, c1, c2, cc = tris[t, 0], tris[t, 1], tris[t, 2], tris[t, 3]
        x0, y0, z0 = xyz[0, c0] - ox, xyz[1, c0] - oy, xyz[2, c0] - oz
        x1, y1, z1 = xyz[0, c1] - ox, xyz[1, c1] - oy, xyz[2, c1] - oz
        x2, y2, z2 = xyz[0, c2] - ox, xyz[1, c2] - oy, xyz[2, c2] - oz
        half = 0.5 * weight[t]
        ax, ay, az = x1 - x0, y1 - y0, z1 - z0
        bx, by, bz = x2 - x0, y2 - y0, z2 - z0
        nx, ny, nz = half * (ay * bz - az * by), half * (az * bx - ax * bz), half * (ax * by - ay * bx)
        f0, f1, f2, fc = head[c0], head[c1], head[c2], head[cc]
        q = CORNER_WEIGHT * (f0 + f1 + f2) + CENTROID_WEIGHT * fc
        # ∫ h (r − G) dS / A: corners at 1/12, the centroid (its mean) at 3/4
        gc = CENTROID_WEIGHT * fc / 3.0
        mx = CORNER_WEIGHT * (f0 * x0 + f1 * x1 + f2 * x2) + gc * (x0 + x1 + x2)
        my = CORNER_WEIGHT * (f0 * y0 + f1 * y1 + f2 * y2) + gc * (y0 + y1 + y2)
        mz = CORNER_WEIGHT * (f0 * z0 + f1 * z1 + f2 * z2) + gc * (z0 + z1 + z2)
        out[0] -= q * nx
        out[1] -= q * ny
        out[2] -= q * nz
        out[3] -= my * nz - mz * ny
        out[4] -= mz * nx - mx * nz
        out[5] -= mx * ny - my * nx
    return out


@njit
def stretched_head_resultant(points, triangles, rot, origin, cos_b, sin_b, c, k, row_even, row_odd, row_reach,
                             row_phases, taylor, reach, phases, earth, along, height, node_of, xyz, s, depth, tris,
                             weight):
    """(6,) (−∫ h n dS, −∫ h (r − G) × n dS) of the Wheeler-stretched head h (m) of the
    waves of phasors ``c`` (r(t) a_j e^{i(ε_j − ω_j t)}, m) and wavenumbers ``k`` (1/m)
    over the wetted part of the hull (body-frame ``points`` (3, n) about G, ``triangles``
    (k, 3)) placed by ``rot``, ``origin`` (G, earth): m³ and m⁴, earth axes. ``row_even``,
    ``row_odd``, ``row_reach``, ``taylor``, ``reach``: WaveField.series_rule, ``row_phases``,
    ``phases``: WaveField.node_phases for their spacings (twice the reaches) over the
    hull's extent; the rest scratch arrays (:func:`place`, :func:`wet_nodes`)."""
    lo, hi = place(points, rot, origin, cos_b, sin_b, earth, along)
    row_spacing = 2.0 * row_reach
    even, odd = row_table(c, k, row_even, row_odd, lo, hi, row_spacing, row_reach, row_phases)
    row_values(even, odd, lo, row_spacing, row_reach, along, height)
    for v in range(height.shape[0]):
        height[v] = earth[2, v] - height[v]
    count, j = wet_nodes(triangles, cos_b, sin_b, earth, along, height, node_of, xyz, s, depth, tris, weight)
    if count == 0:
        return np.zeros(6)
    centre = tris[:j, 3]
    zeta = np.empty(j)
    row_values(even, odd, lo, row_spacing, row_reach, s[centre], zeta)
    for t in range(j):
        depth[centre[t]] -= zeta[t]
    s_lo, s_hi, d_lo, d_hi = np.inf, -np.inf, np.inf, -np.inf
    for i in range(count):
        s_lo, s_hi = min(s_lo, s[i]), max(s_hi, s[i])
        d_lo, d_hi = min(d_lo, depth[i]), max(d_hi, depth[i])
    spacing = 2.0 * reach
    real, imag, columns = lattice_table(c, k, taylor, s_lo, s_hi, d_lo, d_hi, spacing, reach, phases)
    head = np.empty(count)
    lattice_values(real, imag, columns, s, depth, count, s_lo, d_lo, spacing, reach, head)
    for i in range(count):
        head[i] -= xyz[2, i]
    return head_resultant(xyz, head, tris, weight, j, origin)


class CompiledResultant:
    """The compiled resultant of the Wheeler-stretched head over one WettedSurface, with
    its scratch arrays allocated once (a fresh allocation of their ~0.7 MB every step
    costs more than the arithmetic)."""

    def __init__(self, surface):
        self.surface = surface
        self.extent = 2.0 * float(np.sqrt((surface.points ** 2).sum(axis=0)).max())    # m: bounds any span of s
        n, k = surface.points.shape[1], len(surface.triangles)
        self._vertex = (np.empty((3, n)), np.empty(n), np.empty(n), np.empty(n, np.int64))
        self._nodes = (np.empty((3, n + 7 * k)), np.empty(n + 7 * k), np.empty(n + 7 * k),
                       np.empty((4 * k, 4), np.int64), np.empty(4 * k))

    def stretched_head(self, pose: np.ndarray, t: float, waves) -> np.ndarray:
        """(6,) (−∫ h n dS, −∫ h (r − G) × n dS) of the Wheeler-stretched head h (m) of
        ``waves`` at time t (s) over the wetted part of the surface placed at ``pose``
        (checked): m³ and m⁴, times ρg for N and N·m, earth axes. Equals
        ``surface.resultant`` with ``waves.stretched_head`` to round-off."""
        surface = self.surface
        rule = waves.series_rule
        row_phases, phases = (waves.node_phases(2.0 * r, math.ceil(self.extent / (2.0 * r)) + 1)
                              for r in (rule.row_reach, rule.reach))
        return stretched_head_resultant(surface.points, surface.triangles, rotation_matrix(*pose[3:]),
                                        surface.reference + pose[:3], rule.cos_b, rule.sin_b, waves.phasors(t),
                                        waves.k, rule.row_even, rule.row_odd, rule.row_reach, row_phases,
                                        rule.taylor, rule.reach, phases, *self._vertex, *self._nodes)
