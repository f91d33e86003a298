"""Build the hydrodynamic database of a hull with capytaine (build time only).

This is the ONLY module that imports capytaine; nothing used at run time
imports it. The database is written as a NumPy ``.npz`` file read by
:mod:`models.vessel.hydrodb` (keys and units documented there).

What is solved (deep water, zero forward speed, linear potential flow, on the
hull's wetted surface at rest, clipped at z = 0):

* radiation at every ``omega`` and at ω = ∞ → A(ω), B(ω), A∞, about G;
* diffraction at every ``omega`` and wave direction β → the scattering
  (diffraction) force, kept separate from the Froude-Krylov force (the
  incident pressure on the mean wetted surface), so that a time-domain model
  with the non-linear Froude-Krylov force adds the diffraction part only and
  does not count the Froude-Krylov part twice. The stored Froude-Krylov
  coefficients are integrated by :mod:`models.vessel.froude_krylov` with the
  non-linear model's quadrature (its linear limit, exactly); capytaine's own
  (one point per panel: its moments are off by 2–6 % on coarse meshes) are
  kept as ``froude_krylov_capytaine`` for comparison;
* hydrostatics from :mod:`models.vessel.hydrostatics` (the same integration
  as the non-linear model), and capytaine's own stiffness as a cross-check.

capytaine's *direct* (potential) boundary integral formulation is used: on
the Wigley hull its A(ω), B(ω) and A∞ agree with each other (Ogilvie's
relation) within 0.8 % against 2.8 % for the default indirect (source)
formulation at the same mesh, for ~15 % more time.

Irregular frequencies are removed with a lid on the interior free surface at z = 0
(:mod:`models.vessel.waterplane_lid`, made like capytaine's ``generate_lid``), unless
``lid=False``. A lid sunk to capytaine's ``lowest_lid_position`` gave spurious peaks in
B(ω) on the Wigley hull (pitch, near 2.2 rad/s); the lid at z = 0 gave smooth curves.

Symmetry: when the wetted panels are their own mirror image about y = 0, and then also
about x = 0 (:func:`~models.vessel.mesh.mirror_half`: the Wigley, box and cylinder; not the
semi-submersible, whose pontoon panels straddle y = 0), capytaine is
given the half (quarter) and its mirror planes (``ReflectionSymmetricMesh``), and the lid
is made of a quadrant and its mirror images. The BEM matrices are then block circulant:
capytaine evaluates a half (quarter) of the influence coefficients and solves 2 (4)
systems of half (quarter) size. On planar panels the coefficients are those of the full
mesh to rounding (tests/test_vessel_hydrodb.py); a warped quad's mirror image is split by
capytaine along its other diagonal (its centre and area move by the warp), and the default
ship's database (with this lid instead of capytaine's) moved by at most 1.5e-3 of each
coefficient's largest value, in 9 s CPU instead of 22 s.

Memory: with both mirror planes capytaine (3.0) holds the influence matrices S and D as
``NestedBlockCirculantMatrix``, whose ``to_BlockCirculantMatrix`` (two half-size macro
blocks, made by S @ b and by the LU factorisation of D) is a ``functools.lru_cache`` on the
class: it kept every solved frequency's S and D with their macro blocks alive for the life
of the process (6 (N/4)² complex numbers per frequency, N panels with the lid). So the
problems are solved one frequency at a time and that cache is cleared after each (no
operation changes: the same coefficients, bit for bit), and D is factorised as its four
quarter-size diagonal blocks (:class:`_QuarterLU`; capytaine factorises the two half-size
macro blocks: twice the memory, four times the LU work; the coefficients move by round-off:
the default ship's A, B, X_D by ≤ 2e-15 of the largest of each, its report's fine-mesh
values by ≤ 4e-16). Peak RSS of one process (OMP_NUM_THREADS=1), the default ship's database
(1152 hull + 496 lid panels, 26 frequencies) and then its mesh convergence report (4512 +
1948 panels, 3 frequencies): 1.96 GB and 5.53 GB before, 0.36 GB and 1.98 GB with the cache
cleared, 0.32 GB and 1.13 GB with the quarter-size LU as well. Without the symmetries a
frequency needs S, D and D's LU in full: 2.2 GB at N = 6460.
"""

from __future__ import annotations

import time

import capytaine as cpt
import numpy as np
import scipy.linalg
from capytaine.bem.engines import DefaultMatrixEngine
from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix

from .froude_krylov import linear_froude_krylov_coefficients
from .hydrodb import FORMAT_VERSION, HydroDatabase
from .hydrostatics import hydrostatics
from .mesh import Mesh, mirror_half
from .waterplane_lid import waterplane_lid

DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
_PLANES = {0: "yOz", 1: "xOz"}
"""capytaine's name of the mirror plane {coordinate axis = 0}."""


def symmetric_part(mesh: Mesh, symmetry: bool = True) -> tuple[np.ndarray, tuple[int, ...]]:
    """The wetted panels of ``mesh`` (those reaching below z = 0) that the BEM needs, and
    the axes of the mirror planes that give the others: y = 0 (axis 1) and then x = 0
    (axis 0) when the panels are symmetric about them (module doc; none if not
    ``symmetry``)."""
    part = mesh.wetted
    axes = []
    for axis in (1, 0) if symmetry else ():
        half = mirror_half(mesh, part, axis)
        if half is not None:
            part = half
            axes.append(axis)
    return part, tuple(axes)


def _capytaine_mesh(vertices, faces, axes, name):
    """capytaine mesh of ``faces`` (our (m, 4) convention) mirrored about ``axes``."""
    part = cpt.Mesh(vertices, [list(f[:3]) if f[3] == f[2] else list(f) for f in faces], name=name)
    for axis in reversed(axes):
        part = cpt.ReflectionSymmetricMesh(part, plane=_PLANES[axis], name=name)
    return part


def capytaine_body(mesh: Mesh, cog, lid: bool = True, symmetry: bool = True):
    """capytaine FloatingBody of the wetted part of ``mesh`` (clipped at z = 0; with its
    mirror symmetries unless not ``symmetry``, and a lid: module doc), with the six
    rigid-body dofs about ``cog`` (rotations about G, as the whole model)."""
    part, axes = symmetric_part(mesh, symmetry)
    hull = _capytaine_mesh(mesh.vertices, mesh.faces[part], axes, "hull").immersed_part()
    lid_mesh = None
    if lid:
        radii = np.linalg.norm(mesh.vertices[mesh.faces[part]] - mesh.centroids[part, None, :], axis=2)
        spacing = np.sqrt(2.0) * radii.mean()          # about capytaine's generate_lid's default
        quadrant = waterplane_lid(mesh, spacing, from_zero=(0 in axes, 1 in axes))
        if quadrant is not None:
            lid_mesh = _capytaine_mesh(quadrant.vertices, quadrant.faces, axes, "lid")
    return cpt.FloatingBody(mesh=hull, lid_mesh=lid_mesh, dofs=cpt.rigid_body_dofs(rotation_center=cog),
                            center_of_mass=cog, name="hull")


def _values(data_array, *dims, **selection):
    """Array of a dataset variable in our dof order, axes ``dims``."""
    dof_axes = {d: list(DOFS) for d in ("influenced_dof", "radiating_dof") if d in data_array.dims}
    return data_array.sel(**dof_axes, **selection).transpose(*dims).values


def solve(mesh: Mesh, cog, omegas, directions, *, rho: float = 1025.0, g: float = 9.81, lid: bool = True,
          infinite: bool = True, symmetry: bool = True):
    """capytaine's dataset of the radiation problems at ``omegas`` (and ω = ∞ if
    ``infinite``) and the diffraction problems at ``omegas`` × ``directions``; also the
    body and the wall time (s). Arguments as :func:`build_database`."""
    start = time.perf_counter()
    body = capytaine_body(mesh, cog, lid=lid, symmetry=symmetry)
    env = dict(rho=rho, g=g, water_depth=np.inf)
    problems = [cpt.RadiationProblem(body=body, omega=w, radiating_dof=d, **env)
                for w in [*omegas, *([np.inf] if infinite else [])] for d in DOFS]
    problems += [cpt.DiffractionProblem(body=body, omega=w, wave_direction=b, **env)
                 for w in omegas for b in directions]
    return cpt.assemble_dataset(_solve_by_frequency(problems), hydrostatics=False), body, time.perf_counter() - start


_HADAMARD = np.array([[1, 1, 1, 1], [1, -1, 1, -1], [1, 1, -1, -1], [1, -1, -1, 1]], float)


class _QuarterLU:
    """LU factors of a matrix with both mirror symmetries (capytaine's 2×2×2×2
    ``NestedBlockCirculantMatrix``, first column of blocks a, b, c, d): the four
    quarter-size blocks a ± b ± c ± d of its block-diagonal form (module doc: memory)."""

    def __init__(self, matrix: NestedBlockCirculantMatrix):
        a, b, c, d = matrix.blocks
        self.dtype, self.shape = matrix.dtype, matrix.shape
        self._lu = [scipy.linalg.lu_factor(block, overwrite_a=True, check_finite=False)
                    for block in (a + b + c + d, a - b + c - d, a + b - c - d, a - b - c + d)]

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        parts = _HADAMARD @ rhs.reshape(4, -1)
        solved = np.stack([scipy.linalg.lu_solve(lu, part) for lu, part in zip(self._lu, parts)])
        return (_HADAMARD @ solved / 4.0).reshape(rhs.shape)


class _QuarterEngine(DefaultMatrixEngine):
    """capytaine's default engine, a matrix with both mirror symmetries factorised as
    :class:`_QuarterLU` (and kept so, in the engine's cache, for the frequency's other
    problems)."""

    def linear_solver(self, A, b):
        if isinstance(A, NestedBlockCirculantMatrix) and A.nb_blocks == 4:
            factors = _QuarterLU(A)
            if A is self.last_computed_matrices[1]:
                self.last_computed_matrices = (self.last_computed_matrices[0], factors)
            return factors.solve(b)
        return A.solve(b) if isinstance(A, _QuarterLU) else super().linear_solver(A, b)


def _solve_by_frequency(problems) -> list:
    """capytaine's results of ``problems``, solved one frequency at a time, the influence
    matrices of each frequency freed before the next (module doc: memory)."""
    solver = cpt.BEMSolver(engine=_QuarterEngine(), method="direct")
    results = []
    for omega in dict.fromkeys(p.omega for p in problems):
        results += solver.solve_all([p for p in problems if p.omega == omega], progress_bar=False)
        NestedBlockCirculantMatrix.to_BlockCirculantMatrix.cache_clear()
    return results


def coefficients(ds, omegas, directions) -> dict:
    """A(ω), B(ω) (n, 6, 6) and X_FK, X_D (n, m, 6) of a :func:`solve` dataset, in our dof order."""
    radiation = ds.sel(omega=omegas)
    pairs = ("omega", "influenced_dof", "radiating_dof")
    excitation = ("omega", "wave_direction", "influenced_dof")
    return dict(added_mass=_values(radiation["added_mass"], *pairs),
                radiation_damping=_values(radiation["radiation_damping"], *pairs),
                froude_krylov_capytaine=_values(radiation["Froude_Krylov_force"], *excitation,
                                                wave_direction=directions),
                diffraction_force=_values(radiation["diffraction_force"], *excitation, wave_direction=directions))


def build_database(mesh: Mesh, cog, omegas, directions, *, rho: float = 1025.0, g: float = 9.81,
                   lid: bool = True, tail_omega: float | None = None, symmetry: bool = True) -> HydroDatabase:
    """Solve the radiation and diffraction problems and return the database.

    mesh: closed hull (body frame, z up, origin on the waterline); cog: G in
    the body frame (m); omegas: increasing circular frequencies (rad/s);
    directions: wave propagation directions β (rad, π = head seas); tail_omega: the
    diffraction tail's end (rad/s, :mod:`models.vessel.hydrodb`; None: no tail); symmetry:
    use the mesh's mirror symmetries (module doc; the same coefficients, faster)."""
    mesh.check_closed()
    cog = np.asarray(cog, float)
    omegas = np.asarray(omegas, float)
    directions = np.asarray(directions, float)
    if omegas.ndim != 1 or np.any(np.diff(omegas) <= 0) or omegas[0] <= 0:
        raise ValueError("omegas must be a 1-D increasing array of positive frequencies (rad/s)")
    tail_omega = omegas[-1] if tail_omega is None else float(tail_omega)
    if not tail_omega >= omegas[-1]:
        raise ValueError(f"tail_omega must be at least the last frequency {omegas[-1]:g} rad/s, got {tail_omega:g}")
    ds, body, seconds = solve(mesh, cog, omegas, directions, rho=rho, g=g, lid=lid, symmetry=symmetry)
    hs = hydrostatics(mesh, cog, rho=rho, g=g)
    cpt_stiffness = body.immersed_part().compute_hydrostatic_stiffness(rho=rho, g=g)
    return HydroDatabase(dict(
        format_version=FORMAT_VERSION,
        omega=omegas,
        direction=directions,
        **coefficients(ds, omegas, directions),
        added_mass_inf=_values(ds.sel(omega=np.inf)["added_mass"], "influenced_dof", "radiating_dof"),
        froude_krylov_force=linear_froude_krylov_coefficients(mesh, cog, omegas, directions, rho, g),
        restoring=hs.restoring_matrix(),
        restoring_capytaine=_values(cpt_stiffness, "influenced_dof", "radiating_dof"),
        cog=cog,
        volume=hs.volume,
        centre_of_buoyancy=hs.centre_of_buoyancy,
        waterplane_area=hs.waterplane_area,
        rho=rho,
        g=g,
        hull_vertices=mesh.vertices,
        hull_faces=mesh.faces,
        bem_panels=body.mesh.nb_faces,
        bem_seconds=seconds,
        tail_omega=tail_omega,
    ))
