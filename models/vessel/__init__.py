"""Vessel: MOTSIM-style time-domain seakeeping model of the support ship
(thesis ch. 3–4; docs/model.md). Foundations for Vessel.fmu.

Run time (NumPy/SciPy, numba where importable):

- :mod:`.mesh` — closed panel mesh, checks (watertight, orientation, facing panels)
- :mod:`.hulls`, :mod:`.semisub` — parametric box, cylinder, Wigley, multi-column semi-submersible
- :mod:`.kinematics` — pose (6 dof about G) and body → earth placement
- :mod:`.waves` — incident Airy wave field and its Wheeler-stretched pressure
- :mod:`.wetted` — clipping of the placed hull at the free surface, vertex–centroid quadrature
- :mod:`.wetted_kernels` — its compiled twin for the Froude-Krylov force every step (used when numba is importable)
- :mod:`.wave_kernels` — compiled Taylor tables of the wave sums, for those kernels
- :mod:`.hydrostatics` — hydrostatic properties and the 6×6 restoring matrix
- :mod:`.froude_krylov` — non-linear FK + hydrostatics, and the linear fallback
- :mod:`.morison` — Morison drag (drag only) on declared slender members
- :mod:`.hydrodb` — the hydrodynamic database (.npz) reader
- :mod:`.radiation` — retardation function K(t), Ogilvie's relations
- :mod:`.radiation_ss` — stable state-space realization of K(t)
- :mod:`.equilibrium` — static equilibrium (sinkage, heel, trim) under a load
- :mod:`.reference_point` — moving the linear coefficients to another G
- :mod:`.vessel_params` — the model's parameters (names, units, checks, hull defaults)
- :mod:`.vessel_model` — the time-domain model (Cummins, exact linear step), what Vessel.fmu runs
- :mod:`.rao` — frequency-domain RAOs of the same linear coefficients (the time-domain model's reference)

Build time: :mod:`.mesh_io` (mesh files; meshio for STL & co.),
:mod:`.hydrodb_build` (capytaine, the only module importing it) and
:mod:`.hull_build` (hull description → mesh, cached database, FMU resources).
"""
