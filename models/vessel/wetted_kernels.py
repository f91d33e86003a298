"""Compiled (numba) twin of the wetted-surface pressure resultant, for the non-linear
Froude-Krylov force every time step.

The same clipping, quadrature and Wheeler-stretched pressure as
:meth:`models.vessel.wetted.WettedSurface.resultant` with the head of
:meth:`models.vessel.waves.WaveField.stretched_head`, written as loops over vertices,
triangles and nodes: NumPy's per-call cost (about 150 array operations a step, most of
them on a few hundred elements) is what bounds the vectorised version, not arithmetic.
The wave sums use the Taylor tables the wave field builds (NumPy products), so the
kernels only place points, clip, evaluate the series and sum. Optional: without numba
the vectorised version runs (the FMU needs only NumPy/SciPy); the two agree to
round-off (``tests/test_vessel_wetted.py``).

Kernel A (:func:`wet_nodes`) places the vertices, finds their clearance, clips the
triangles and lists the quadrature nodes (wet vertices, centroids of the wet
(sub)triangles, cut points) with their clearance; kernel B (:func:`head_resultant`)
evaluates the pressure head at the nodes and sums the rule of :mod:`models.vessel.wetted`
over the wet (sub)triangles. Earth frame, m; moments about G.
"""

from __future__ import annotations

import numpy as np

from models.jit import njit

from .kinematics import rotation_matrix
from .wetted import CENTROID_WEIGHT, CORNER_WEIGHT, PARTS_ONE_DRY, PARTS_ONE_WET


@njit
def _series(table, node, x):
    """Σ_m table[node, m] x^m as two Horner chains in x² (even and odd terms), which a
    CPU runs side by side: 1.2× faster than one chain for complex x (measured, 14 terms),
    on a par for real x."""
    c = table[node]
    last = c.shape[0] - 1
    top_even, top_odd = last // 2, (last - 1) // 2          # c[2·top_even], c[2·top_odd + 1]
    even, odd = c[2 * top_even], c[2 * top_odd + 1]
    y = x * x
    for k in range(top_even - 1, -1, -1):
        even = even * y + c[2 * k]
    for k in range(top_odd - 1, -1, -1):
        odd = odd * y + c[2 * k + 1]
    return even + odd * x


@njit
def _row_value(s, lo, spacing, reach, table):
    """ζ at along-wave coordinate s from a single-depth Taylor table (WaveField.surface_table,
    transposed: (nodes, M + 1))."""
    offset = (s - lo) / spacing
    node = min(int(offset), table.shape[0] - 1)
    return _series(table, node, spacing * (offset - node) - reach)


@njit
def _add_node(xyz, s, depth, count, x, y, z, along, clearance):
    """Store node ``count`` (earth position, along-wave coordinate, clearance); returns count + 1."""
    xyz[0, count], xyz[1, count], xyz[2, count] = x, y, z
    s[count], depth[count] = along, clearance
    return count + 1


@njit
def wet_nodes(points, triangles, rot, origin, cos_b, sin_b, row_lo, row_spacing, row_reach, row_table,
              earth, height, node_of, xyz, s, depth, tris, weight):
    """Clip the hull (body-frame ``points`` (3, n) about G, ``triangles`` (k, 3)) placed by
    ``rot``, ``origin`` (G, earth) at the free surface of the single-depth table
    ``row_table`` ((nodes, M + 1), first node at row_lo + row_reach, spacing row_spacing).
    Fills the scratch arrays ``earth`` (3, n), ``height``, ``node_of`` (n,), the nodes'
    earth positions ``xyz`` (3, n + 7k), along-wave coordinate ``s`` and clearance
    ``depth``, and the wet (sub)triangles' corner and centroid nodes ``tris`` (4k, 4) and
    weights ``weight`` (4k,); returns the numbers of nodes and of (sub)triangles."""
    n, k = points.shape[1], triangles.shape[0]
    count, j = 0, 0
    for v in range(n):
        node_of[v] = -1
        for r in range(3):
            earth[r, v] = rot[r, 0] * points[0, v] + rot[r, 1] * points[1, v] + rot[r, 2] * points[2, v] + origin[r]
        along = earth[0, v] * cos_b + earth[1, v] * sin_b
        height[v] = earth[2, v] - _row_value(along, row_lo, row_spacing, row_reach, row_table)
        if height[v] < 0.0:
            node_of[v] = count
            count = _add_node(xyz, s, depth, count, earth[0, v], earth[1, v], earth[2, v], along, height[v])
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
            count = _add_node(xyz, s, depth, count, cx, cy, cz, along,
                              cz - _row_value(along, row_lo, row_spacing, row_reach, row_table))
            j += 1
    return count, j


@njit
def head_resultant(xyz, s, depth, count, tris, weight, j, origin, s_lo, d_lo, spacing, reach, columns, rows,
                   stride, table):
    """(6,) −(∫ h n dS, ∫ h (r − G) × n dS) of the Wheeler-stretched head h = −z + Re F(d + i s)
    over the wet (sub)triangles of :func:`wet_nodes`, F from the lattice Taylor table
    ``table`` (rows × stride, M + 1) complex (WaveField.lattice, transposed)."""
    head = np.empty(count)
    inverse = 1.0 / spacing
    for i in range(count):
        across, down = (s[i] - s_lo) * inverse, (depth[i] - d_lo) * inverse
        node, row = min(int(across), columns - 1), min(int(down), rows - 1)
        delta = complex(spacing * (down - row) - reach, spacing * (across - node) - reach)
        head[i] = -xyz[2, i] + _series(table, row * stride + node, delta).real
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


class CompiledResultant:
    """The compiled resultant of the Wheeler-stretched head over one WettedSurface, with
    its scratch arrays allocated once (a fresh allocation of their ~0.7 MB every step
    costs more than the arithmetic)."""

    def __init__(self, surface):
        self.surface = surface
        n, k = surface.points.shape[1], len(surface.triangles)
        self._vertex = (np.empty((3, n)), np.empty(n), np.empty(n, np.int64))
        self._nodes = (np.empty((3, n + 7 * k)), np.empty(n + 7 * k), np.empty(n + 7 * k),
                       np.empty((4 * k, 4), np.int64), np.empty(4 * k))

    def stretched_head(self, pose: np.ndarray, t: float, waves) -> np.ndarray:
        """(6,) (−∫ h n dS, −∫ h (r − G) × n dS) of the Wheeler-stretched head h (m) of
        ``waves`` at time t (s) over the wetted part of the surface placed at ``pose``
        (checked): m³ and m⁴, times ρg for N and N·m, earth axes. Equals
        ``surface.resultant`` with ``waves.stretched_head`` to round-off."""
        surface = self.surface
        rot = rotation_matrix(*pose[3:])
        origin = surface.reference + pose[:3]
        cos_b, sin_b = np.cos(waves.direction), np.sin(waves.direction)
        along = (cos_b * rot[0] + sin_b * rot[1]) @ surface.points + (cos_b * origin[0] + sin_b * origin[1])
        row = waves.surface_table(along.min(), along.max(), t)
        count, j = wet_nodes(surface.points, surface.triangles, rot, origin, cos_b, sin_b, row.lo, row.spacing,
                             row.reach, np.ascontiguousarray(row.table.T), *self._vertex, *self._nodes)
        if count == 0:
            return np.zeros(6)
        xyz, s, depth, tris, weight = self._nodes
        lattice = waves.lattice(s[:count].min(), s[:count].max(), depth[:count].min(), depth[:count].max(),
                                waves.phasors(t))
        return head_resultant(xyz, s, depth, count, tris, weight, j, origin, lattice.s_lo, lattice.d_lo,
                              lattice.spacing, lattice.reach, lattice.columns, lattice.rows, lattice.stride,
                              np.ascontiguousarray(lattice.table.T))
