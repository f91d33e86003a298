"""Import of hull meshes from standard files (build time).

Formats: WAMIT ``.gdf`` and NEMOH ``.dat`` (read here, NumPy only; a symmetry
flag mirrors the half hull about y = 0, x = 0 for GDF's ISX) and everything
meshio reads (``.stl``, ``.obj``, ``.ply``, ``.vtk``, ``.msh``, ...; meshio
is imported only when such a file is loaded). Coordinates are taken as m in
the body frame (x forward, y port, z up, origin on the calm waterline).

The result is welded (coincident vertices merged, as STL repeats them per
facet) and must be a closed hull with normals into the fluid:
:meth:`Mesh.check_closed` raises :class:`MeshError` otherwise — a wetted
surface only (as a BEM code takes) is refused, the non-linear Froude-Krylov
force needs the hull up to a closed deck.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .mesh import Mesh, MeshError, weld


def _mirrored(vertices, faces, axis: int):
    """Append the mirror image about the plane ``axis`` = 0 (orientation restored)."""
    m = vertices.copy()
    m[:, axis] *= -1
    return np.vstack([vertices, m]), np.vstack([faces, faces[:, ::-1] + len(vertices)])


def read_gdf(path) -> tuple[np.ndarray, np.ndarray]:
    """WAMIT GDF: title, ULEN GRAV, ISX ISY, NPAN, then 4 vertices per panel."""
    with open(path) as f:
        f.readline()
        f.readline()
        isx, isy = (int(float(t)) for t in f.readline().split()[:2])
        npan = int(f.readline().split()[0])
        numbers = np.array(f.read().split(), dtype=float)
    if numbers.size != npan * 12:
        raise MeshError(f"{path}: GDF header announces {npan} panels but the file holds "
                        f"{numbers.size / 12:g} panels of 4 vertices")
    vertices = numbers.reshape(-1, 3)
    faces = np.arange(len(vertices)).reshape(-1, 4)
    if isy:
        vertices, faces = _mirrored(vertices, faces, 1)
    if isx:
        vertices, faces = _mirrored(vertices, faces, 0)
    return vertices, faces


def read_nemoh(path) -> tuple[np.ndarray, np.ndarray]:
    """NEMOH mesh: ``2 isym``, vertex lines ``id x y z`` ended by a line of
    zeros, panel lines ``i1 i2 i3 i4`` (1-based) ended by a line of zeros."""
    with open(path) as f:
        lines = [ln.split() for ln in f if ln.strip()]
    isym = int(lines[0][1]) if len(lines[0]) > 1 else 0
    end_v = next(i for i, t in enumerate(lines[1:], 1) if int(t[0]) == 0)
    vertices = np.array([t[1:4] for t in lines[1:end_v]], dtype=float)
    end_f = next(i for i, t in enumerate(lines[end_v + 1:], end_v + 1) if int(t[0]) == 0)
    faces = np.array([t[:4] for t in lines[end_v + 1:end_f]], dtype=np.int64) - 1
    if isym:
        vertices, faces = _mirrored(vertices, faces, 1)
    return vertices, faces


def read_meshio(path) -> tuple[np.ndarray, np.ndarray]:
    """Any surface format meshio reads: its triangle and quad cells."""
    import meshio  # build-time dependency, only needed for these formats

    m = meshio.read(path)
    cells = [c.data for c in m.cells if c.type in ("triangle", "quad")]
    if not cells:
        raise MeshError(f"{path}: no triangle or quad cells in this file")
    faces = np.vstack([np.column_stack([c, c[:, 2]]) if c.shape[1] == 3 else c for c in cells])
    return np.asarray(m.points, dtype=float)[:, :3], faces


def load_mesh(path, tol: float = 1e-6) -> Mesh:
    """Read a closed hull mesh from ``path``; format from the suffix (``.gdf``,
    ``.dat`` NEMOH, otherwise meshio). Vertices closer than ``tol`` m are
    merged. Raises MeshError if it is not closed and outward-oriented."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    reader = {".gdf": read_gdf, ".dat": read_nemoh}.get(path.suffix.lower(), read_meshio)
    vertices, faces = reader(path)
    mesh = weld(vertices, faces, tol)
    try:
        mesh.check_closed()
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from None
    return mesh
