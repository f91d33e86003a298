"""Hydrodynamic database from capytaine (coarse meshes, built once per module)
and what is derived from it: linear FK, radiation memory, state-space fit."""

import numpy as np
import pytest

import capytaine  # noqa: F401,E402  (a dependency: missing, it must fail the tests, never skip them)

from models.vessel import hulls  # noqa: E402
from models.vessel.froude_krylov import LinearFroudeKrylov, NonlinearFroudeKrylov  # noqa: E402
from models.vessel.hydrodb import HydroDatabase  # noqa: E402
from models.vessel.hydrodb_build import build_database  # noqa: E402
from models.vessel.hydrostatics import hydrostatics  # noqa: E402
from models.vessel.radiation import (added_mass_inf_from_kernel, damping_from_kernel,  # noqa: E402
                                     retardation_function)
from models.vessel.radiation_ss import fit_state_space  # noqa: E402
from models.vessel.waves import WaveField  # noqa: E402

DIRECTIONS = [np.pi, np.pi / 2]  # head and beam seas
# Meshes coarse enough for a test (3 s and 8 s of capytaine), frequencies up to
# where their panels still resolve λ/8 (capytaine's criterion).
CASES = {
    "cylinder": (lambda: hulls.cylinder(5.0, 6.0, freeboard=2.0, panel_size=1.25), (0.0, 0.0, -2.5),
                 np.linspace(0.1, 3.0, 30)),
    "wigley": (lambda: hulls.wigley(panel_size=2.0, draft_divisions=8), (0.0, 0.0, 0.6),
               np.linspace(0.09, 2.7, 30)),
}
T = np.arange(0.0, 60.0, 0.05)


@pytest.fixture(scope="module", params=list(CASES))
def case(request, tmp_path_factory):
    make, cog, omegas = CASES[request.param]
    mesh = make()
    db = build_database(mesh, cog, omegas, DIRECTIONS)
    path = tmp_path_factory.mktemp("db") / f"{request.param}.npz"
    db.save(path)
    kernel = retardation_function(db.omega, db.radiation_damping, T)
    return request.param, mesh, HydroDatabase.load(path), kernel


def test_saved_database_is_complete_and_consistent(case):
    name, mesh, db, _ = case
    assert db.added_mass.shape == (30, 6, 6) and db.froude_krylov_force.shape == (30, 2, 6)
    np.testing.assert_array_equal(db.hull().faces, mesh.faces)
    hs = hydrostatics(mesh, db.cog, rho=db.rho, g=db.g)
    assert db.volume == pytest.approx(hs.volume, rel=1e-12)
    # capytaine's stiffness: same waterplane area; its roll/pitch terms use one
    # point per panel for ∫y²dA, ∫x²dA (ours are exact for the faceted hull): 5 %
    c, c_cpt = db.restoring, db.restoring_capytaine
    assert c[2, 2] == pytest.approx(c_cpt[2, 2], rel=1e-3)
    for i in (3, 4):
        assert c[i, i] == pytest.approx(c_cpt[i, i], rel=0.05)
    # added mass is symmetric (reciprocity) to the BEM's accuracy: |A_ij − A_ji|
    # within 3 % of √(A_ii A_jj) (measured 1.8 %)
    a = db.added_mass
    d = np.abs(np.diagonal(a, axis1=1, axis2=2))
    assert np.all(np.abs(a - a.transpose(0, 2, 1)) <= 0.03 * np.sqrt(d[:, :, None] * d[:, None, :]))
    if name == "cylinder":  # axisymmetric: the dofs sit where we say they do
        np.testing.assert_allclose(a[:, 0, 0], a[:, 1, 1], rtol=1e-6)
        np.testing.assert_allclose(a[:, 3, 3], a[:, 4, 4], rtol=1e-6)
        assert np.abs(a[:, 5, 5]).max() < 1e-9 * a[:, 3, 3].max()


def test_database_validation_names_the_problem(case):
    _, _, db, _ = case
    arrays = db.as_dict()
    arrays["radiation_damping"][3, 2, 2] = np.nan
    with pytest.raises(ValueError, match="radiation_damping.*NaN"):
        HydroDatabase(arrays)
    del arrays["radiation_damping"]
    with pytest.raises(ValueError, match="lacks keys: radiation_damping"):
        HydroDatabase(arrays)


def test_excitation_interpolation(case):
    _, _, db, _ = case
    w = db.omega
    np.testing.assert_array_equal(db.diffraction(w[4], np.pi)[0], db.diffraction_force[4, 0])
    mid = db.froude_krylov(0.5 * (w[4] + w[5]), 0.75 * np.pi)[0]
    corners = db.froude_krylov_force[4:6, :, :].mean(axis=(0, 1))
    np.testing.assert_allclose(mid, corners, rtol=1e-12, atol=1e-12 * np.abs(corners).max())
    np.testing.assert_allclose(db.froude_krylov(w[3], 3 * np.pi)[0], db.froude_krylov_force[3, 0])
    with pytest.raises(ValueError, match="database range"):
        db.froude_krylov(w[-1] * 1.1, np.pi)


def test_diffraction_tail(case):
    """Above the last solved frequency ω_n, up to ``tail_omega``: X_D(ω_n)·(ω_n/ω)², phase
    kept (models/vessel/hydrodb.py); the FK table is not extended; beyond the tail, and a
    tail below ω_n, are refused."""
    _, _, db, _ = case
    w = db.omega
    assert db.tail_omega == w[-1] and db.excitation_band == (w[0], w[-1])     # build_database's default: none
    tailed = HydroDatabase({**db.as_dict(), "tail_omega": 2 * w[-1]})
    assert tailed.excitation_band == (w[0], 2 * w[-1])
    np.testing.assert_allclose(tailed.diffraction([w[-1], 1.5 * w[-1], 2 * w[-1]], np.pi),
                               db.diffraction_force[-1, 0] * np.array([1.0, 1 / 1.5 ** 2, 0.25])[:, None], rtol=1e-12)
    np.testing.assert_array_equal(tailed.diffraction(w[3], np.pi), db.diffraction(w[3], np.pi))
    with pytest.raises(ValueError, match="database range"):
        tailed.diffraction(2.01 * w[-1], np.pi)
    with pytest.raises(ValueError, match="database range"):
        tailed.froude_krylov(1.1 * w[-1], np.pi)
    with pytest.raises(ValueError, match="tail_omega"):
        HydroDatabase({**db.as_dict(), "tail_omega": 0.9 * w[-1]})


def _significant(x):
    """Dofs whose coefficient is at least 2 % of the largest of its kind (force
    or moment): the others vanish by symmetry up to the triangulation's noise."""
    forces, moments = np.abs(x[:3]), np.abs(x[3:])
    return [i for i in range(3) if forces[i] >= 0.02 * forces.max()] + \
           [3 + i for i in range(3) if moments[i] >= 0.02 * moments.max()]


def test_linear_fk_equals_nonlinear_in_small_waves_and_capytaine(case):
    """H = 0.02 m, at rest, at database frequencies near 0.4, 0.8, 1.2 rad/s
    (between them, linear interpolation of X(ω) errs by up to 10 % for the
    Wigley's surge at Δω = 0.09 rad/s): the non-linear FK's first harmonic equals
    the database's linear X_FK within 1 % of each significant term; capytaine's
    own X_FK agrees on the forces within 1 %, on the moments within 6 % (its
    one-point-per-panel rule: 2–6 % off the cylinder's closed form, see
    test_vessel_froude_krylov for ours)."""
    name, mesh, db, _ = case
    nonlinear = NonlinearFroudeKrylov(mesh, db.cog, db.rho, db.g)
    linear = LinearFroudeKrylov(hydrostatics(mesh, db.cog, rho=db.rho, g=db.g), db.froude_krylov)
    calm = WaveField.calm()
    for beta in DIRECTIONS:
        for w in db.omega[np.searchsorted(db.omega, [0.4, 0.8, 1.2])]:
            waves = WaveField(0.01, w, beta)
            t = 2 * np.pi / w * np.arange(16) / 16
            dyn_nl = np.array([nonlinear.force(np.zeros(6), ti, waves) - nonlinear.force(np.zeros(6), 0, calm)
                               for ti in t])
            dyn_l = np.array([linear.force(np.zeros(6), ti, waves) - linear.force(np.zeros(6), 0, calm)
                              for ti in t])
            x_nl = 2 / 16 * (np.exp(1j * w * t) @ dyn_nl) / 0.01
            x_l = 2 / 16 * (np.exp(1j * w * t) @ dyn_l) / 0.01
            x_db = db.froude_krylov_force[np.argmin(np.abs(db.omega - w)), DIRECTIONS.index(beta)]
            for dof in _significant(x_l):
                assert abs(x_nl[dof] - x_l[dof]) < 0.01 * abs(x_l[dof]), (name, beta, w, dof)
            cap = db.froude_krylov_capytaine[np.argmin(np.abs(db.omega - w)), DIRECTIONS.index(beta)]
            for dof in _significant(x_db):
                assert abs(cap[dof] - x_db[dof]) < (0.01 if dof < 3 else 0.06) * abs(x_db[dof]), (name, beta, w, dof)


def test_damping_rebuilt_from_kernel(case):
    """B(ω) = ∫K cos ωt dt within 2 % of max|B_ii| (heave, roll, pitch, and
    surge/sway/yaw where the hull has them); measured ≤ 0.7 %."""
    _, _, db, kernel = case
    rebuilt = damping_from_kernel(T, kernel, db.omega)
    for i in range(6):
        b = db.radiation_damping[:, i, i]
        if np.abs(b).max() < 1e-6 * np.abs(db.radiation_damping).max():
            continue
        assert np.abs(rebuilt[:, i, i] - b).max() < 0.02 * np.abs(b).max(), i


def test_ogilvie_added_mass_inf(case):
    """A∞ from K by Ogilvie within 1 % of capytaine's ω = ∞ solution, heave,
    roll, pitch (measured: cylinder ≤ 0.3 %, Wigley 0.65–0.8 % with capytaine's
    direct formulation; the indirect one gave 2.8 % on this Wigley mesh)."""
    _, _, db, kernel = case
    estimate = added_mass_inf_from_kernel(T, kernel, db.omega, db.added_mass)
    for i in (2, 3, 4):
        assert estimate[i, i] == pytest.approx(db.added_mass_inf[i, i], rel=0.01), i


def test_state_space_fit(case):
    """ERA realization, 36 states: stable; its kernel within 2 % of K_ii(0)
    and its frequency response's real part within 3 % of max|B_ii| on the
    diagonal (measured ≤ 1.5 %)."""
    _, _, db, kernel = case
    n = 800  # 40 s of memory
    ss = fit_state_space(T[:n], kernel[:n], order=36, dt=0.25)
    assert ss.stable and len(ss.A) <= 36
    fitted = ss.kernel(T[:n])
    response = ss.frequency_response(db.omega)
    for i in range(6):
        k0 = abs(kernel[0, i, i])
        if k0 < 1e-6 * np.abs(kernel[0]).max():
            continue
        assert np.abs(fitted[:, i, i] - kernel[:n, i, i]).max() < 0.02 * k0, i
        b = db.radiation_damping[:, i, i]
        assert np.abs(response[:, i, i].real - b).max() < 0.03 * np.abs(b).max(), i


# ---------------------------------------------------------------------------- mirror symmetry
@pytest.mark.parametrize("offset, axes", [((0.0, 0.0, 0.0), (1, 0)), ((1.0, 0.0, 0.0), (1,)),
                                          ((0.0, 0.5, 0.0), (0,))])
def test_mirror_symmetry_gives_the_coefficients_of_the_whole_mesh(offset, axes):
    """A box of planar panels about the origin (symmetric about y = 0 and x = 0), moved
    along x (about y = 0 only) and along y (about x = 0 only): the planes found, capytaine given the
    quarter / half, and every coefficient the same as without symmetry to 1e-12 of its
    largest (measured ≤ 5e-16; without the lid, whose grid starts on the mirror planes only
    with symmetry: with it, the two lids change A by ~1e-4). On the Wigley's warped quads the two differ by up to
    1.5e-3 (capytaine's mirror image of a quad splits it along its other diagonal), a
    twentieth of the default ship's mesh error. Run time ~4 s."""
    from models.vessel.hydrodb_build import symmetric_part
    mesh = hulls.box(12.0, 5.0, 1.25, freeboard=1.0, panel_size=1.0).translated(offset)
    part, found = symmetric_part(mesh)
    wetted = int(np.sum(mesh.vertices[mesh.faces][..., 2].min(axis=1) < 0))
    assert found == axes and len(part) * 2 ** len(axes) == wetted
    omegas = np.array([0.8, 2.0])
    on, off = (build_database(mesh, (0.0, 0.0, -0.2), omegas, DIRECTIONS, lid=False, symmetry=s) for s in (True, False))
    assert on.bem_panels == off.bem_panels == wetted
    for key in ("added_mass", "radiation_damping", "added_mass_inf", "diffraction_force", "froude_krylov_force"):
        a, b = getattr(on, key), getattr(off, key)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max(), key


def test_bem_matrices_are_freed_at_each_frequency_and_factorised_by_quarters(monkeypatch):
    """Memory (hydrodb_build's module doc): the quarter-symmetric box is solved one frequency
    at a time, capytaine's cache of its matrices' macro blocks empty before each and after
    the last (it kept every frequency's: the default ship's FMU build peaked at 5.5 GB
    instead of 2.0); the quarter-size LU solves a random 2×2×2×2 nested block circulant
    system like a dense solve of its full form, to 1e-12. Run time ~2 s."""
    import capytaine as cpt
    from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix
    from models.vessel.hydrodb_build import _QuarterLU
    cached, solve_all = [], cpt.BEMSolver.solve_all
    cache_size = lambda: NestedBlockCirculantMatrix.to_BlockCirculantMatrix.cache_info().currsize  # noqa: E731
    monkeypatch.setattr(cpt.BEMSolver, "solve_all",
                        lambda self, problems, **kw: cached.append(cache_size()) or solve_all(self, problems, **kw))
    build_database(hulls.box(12.0, 5.0, 1.25, freeboard=1.0, panel_size=1.0), (0.0, 0.0, -0.2),
                   np.array([0.8, 2.0]), DIRECTIONS, lid=False)
    assert cached == [0, 0, 0] and cache_size() == 0
    rng = np.random.default_rng(3)
    blocks = rng.normal(size=(4, 7, 7)) + 1j * rng.normal(size=(4, 7, 7)) + 8.0 * np.eye(7)
    matrix, rhs = NestedBlockCirculantMatrix(blocks), rng.normal(size=28) + 1j * rng.normal(size=28)
    exact = np.linalg.solve(np.asarray(matrix), rhs)
    assert np.abs(_QuarterLU(matrix).solve(rhs) - exact).max() <= 1e-12 * np.abs(exact).max()


def test_waterplane_lid_covers_the_waterplane_inside_the_hull():
    """The lid of a cylinder R = 5 m (grid from x = 0 and y = 0, spacing 1 m): squares
    inside the waterline (corners within R), normals down, area between that of the circle
    shrunk by a square's diagonal and πR²; a hull wholly above z = 0 has none; spacing 0
    is refused."""
    from models.vessel.waterplane_lid import waterplane_lid
    mesh = hulls.cylinder(5.0, 4.0, freeboard=1.0, panel_size=1.0)
    lid = waterplane_lid(mesh, 1.0, from_zero=(True, True))
    assert np.all(lid.vertices[:, :2] >= 0.0) and np.all(lid.vertices[:, 2] == 0.0)
    assert np.hypot(*lid.vertices[:, :2].T).max() < 5.0 and np.allclose(lid.normals, [0.0, 0.0, -1.0])
    area = 4.0 * lid.areas.sum()
    assert np.pi * (5.0 - np.sqrt(2.0)) ** 2 < area < np.pi * 25.0
    assert waterplane_lid(mesh.translated((0.0, 0.0, 10.0)), 1.0) is None
    with pytest.raises(ValueError, match="lid spacing"):
        waterplane_lid(mesh, 0.0)


def test_parametric_hulls_are_solved_on_a_quarter():
    """The default ship (Wigley, warped quads and triangles at its ends) and the cylinder are
    found symmetric about y = 0 and x = 0 (a quarter of the wetted panels goes to
    capytaine; the semi-submersible's pontoon panels straddle y = 0, so it is solved whole);
    a keel vertex moved 1 mm to port breaks both planes."""
    from models.vessel import semisub
    from models.vessel.hull_build import DEFAULT_SHIP
    from models.vessel.hydrodb_build import symmetric_part
    from models.vessel.mesh import Mesh
    for mesh in (DEFAULT_SHIP.mesh(), hulls.cylinder(5.0, 10.0, panel_size=0.833)):
        part, axes = symmetric_part(mesh)
        assert axes == (1, 0) and 4 * len(part) == np.sum(mesh.vertices[mesh.faces][..., 2].min(axis=1) < 0)
        assert symmetric_part(mesh, symmetry=False)[1] == ()
    assert symmetric_part(semisub.semisub(panel_size=5.0))[1] == ()
    ship = DEFAULT_SHIP.mesh()
    keel = int(np.flatnonzero((ship.vertices[:, 2] == -4.9) & (ship.vertices[:, 0] > 1.0))[0])
    moved = ship.vertices.copy()
    moved[keel, 1] += 1e-3                       # a keel vertex (on y = 0) moves to port
    assert symmetric_part(Mesh(moved, ship.faces))[1] == ()
