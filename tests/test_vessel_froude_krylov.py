"""Non-linear Froude-Krylov + hydrostatics against linear theory and closed forms."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import i1, jv

from models.vessel import hulls
from models.vessel.froude_krylov import LinearFroudeKrylov, NonlinearFroudeKrylov
from models.vessel.hydrostatics import hydrostatics
from models.vessel.waves import WaveField

RHO, G = 1025.0, 9.81
CALM = WaveField.calm()


def first_harmonic(model, waves, pose=np.zeros(6), n=16):
    """Complex amplitude X of F(t) − F_calm = Re[X e^{−iωt}], from n samples over a period."""
    omega = waves.omega[0]
    t = 2 * np.pi / omega * np.arange(n) / n
    calm = model.force(pose, 0.0, CALM)
    f = np.array([model.force(pose, ti, waves) - calm for ti in t])
    return 2.0 / n * (np.exp(1j * omega * t) @ f)


@pytest.fixture(scope="module")
def wigley():
    return hulls.wigley()


def test_calm_rest_force_is_buoyancy(wigley):
    cog = (0.0, 0.0, 0.6)
    f = NonlinearFroudeKrylov(wigley, cog, RHO, G).force(np.zeros(6), 0.0, CALM)
    v = hydrostatics(wigley, cog).volume
    np.testing.assert_allclose(f, [0, 0, RHO * G * v, 0, 0, 0], atol=1e-9 * RHO * G * v)


@pytest.mark.parametrize("dof, step", [(0, 0.05), (1, 0.05), (2, 0.02), (3, 0.01), (4, 0.002), (5, 0.01)])
def test_calm_small_displacement_matches_restoring_matrix(wigley, dof, step):
    """F(δ·e_j) − F(0) = −C[:, j]·δ within 1 % of the column's largest term.
    G is 2 m forward of B so that the couplings C35, C46 are exercised."""
    cog = (2.0, 0.0, 0.6)
    fk = NonlinearFroudeKrylov(wigley, cog, RHO, G)
    c = hydrostatics(wigley, cog, rho=RHO, g=G).restoring_matrix()
    pose = np.zeros(6)
    pose[dof] = step
    delta = fk.force(pose, 0.0, CALM) - fk.force(np.zeros(6), 0.0, CALM)
    scale = max(np.abs(c[:, dof]).max() * step, 1e-6 * RHO * G * 4900.0 * step)
    np.testing.assert_allclose(delta, -c[:, dof] * step, atol=0.01 * scale)


def cylinder_fk(radius, draft, zg, omega):
    """Linear FK coefficients (per unit amplitude, waves along +x) on a
    vertical cylinder: bottom disk and wall integrals of ρg e^{kz} e^{ikx}."""
    k = omega ** 2 / G
    kr = k * radius
    zint = -1 / k ** 2 + np.exp(-k * draft) * (draft / k + 1 / k ** 2) - zg * (1 - np.exp(-k * draft)) / k
    f1 = -2j * np.pi * RHO * G * radius * jv(1, kr) * (1 - np.exp(-k * draft)) / k
    f3 = RHO * G * np.exp(-k * draft) * 2 * np.pi * radius * jv(1, kr) / k
    m5 = (-RHO * G * np.exp(-k * draft) * 2j * np.pi * radius ** 2 * jv(2, kr) / k
          - RHO * G * radius * 2j * np.pi * jv(1, kr) * zint)
    return np.array([f1, 0, f3, 0, m5, 0])


@pytest.mark.parametrize("period", [5.0, 8.0, 14.0])
def test_small_waves_cylinder_matches_linear_closed_form(period):
    """H = 0.02 m: the non-linear FK's first harmonic equals the linear FK
    within 0.1 % (the issue asks 1 %; measured ≤ 2e-6: the area-preserving
    40-gon and the second-order terms of a 1 cm wave are far below)."""
    radius, draft, zg = 5.0, 10.0, -6.0
    mesh = hulls.cylinder(radius, draft, freeboard=2.0, panel_size=0.8)
    waves = WaveField.regular(0.02, period, 0.0)
    x = first_harmonic(NonlinearFroudeKrylov(mesh, (0, 0, zg), RHO, G), waves)
    ref = 0.01 * cylinder_fk(radius, draft, zg, waves.omega[0])
    for dof in (0, 2, 4):
        assert abs(x[dof] - ref[dof]) < 1e-3 * abs(ref[dof]), dof
    assert np.abs(x[[1, 3, 5]]).max() < 1e-6 * np.abs(ref).max()


def test_linear_fallback_equals_nonlinear_in_small_waves():
    """LinearFroudeKrylov with the closed-form X_FK reproduces the non-linear
    model for a small wave and a small offset (within 1 % of each term)."""
    radius, draft, zg = 5.0, 10.0, -6.0
    mesh = hulls.cylinder(radius, draft, freeboard=2.0, panel_size=0.8)
    nonlinear = NonlinearFroudeKrylov(mesh, (0, 0, zg), RHO, G)
    linear = LinearFroudeKrylov(hydrostatics(mesh, (0, 0, zg), rho=RHO, g=G),
                                lambda w, b: np.array([cylinder_fk(radius, draft, zg, wi) for wi in w]))
    waves = WaveField.regular(0.02, 8.0, 0.0, phase=0.3)
    pose = np.array([0.0, 0.0, 0.01, 0.0, 0.002, 0.0])
    for t in (0.0, 1.3, 2.9):
        fl, fn = linear.force(pose, t, waves), nonlinear.force(pose, t, waves)
        dyn_l = fl - linear.force(np.zeros(6), t, CALM)
        dyn_n = fn - nonlinear.force(np.zeros(6), t, CALM)
        np.testing.assert_allclose(dyn_l, dyn_n, atol=0.01 * np.abs(dyn_n).max())


def test_steep_waves_mean_set_down_on_box():
    """Steep head wave (H/λ = 1/10) on a wall-sided box at rest: the vertical
    walls carry no vertical force and the bottom is always wet, so the time-mean
    heave force is ρgA(T − a I₁(ka) e^{−kT}) for the Wheeler-stretched pressure:
    a mean downward (sinkage) force of second order, ≈ ½ρgk a² A e^{−kT}, with the
    sign of the Bernoulli set-down −½ρ|∇φ|². Linear FK has zero mean."""
    length, beam, draft = 20.0, 10.0, 5.0
    box = hulls.box(length, beam, draft, freeboard=4.0, panel_size=1.0)
    fk = NonlinearFroudeKrylov(box, (0, 0, 0), RHO, G)
    wavelength = 50.0
    k = 2 * np.pi / wavelength
    a = wavelength / 20
    waves = WaveField(a, np.sqrt(G * k), np.pi)
    n = 64
    t = 2 * np.pi / waves.omega[0] * np.arange(n) / n
    mean_fz = np.mean([fk.force(np.zeros(6), ti, waves)[2] for ti in t])
    area = length * beam
    deficit = RHO * G * area * draft - mean_fz
    expected = RHO * G * area * a * i1(k * a) * np.exp(-k * draft)
    assert deficit > 0
    # the time-mean at every bottom point is exact with 64 samples (aliasing ~ I₆₄(ka)): round-off only
    assert deficit == pytest.approx(expected, rel=1e-9)
    assert deficit == pytest.approx(0.5 * RHO * G * k * a ** 2 * area * np.exp(-k * draft), rel=0.03)


def test_large_long_wave_crest_trough_asymmetry_on_wigley(wigley):
    """A = 3 m, 60 s wave (λ ≈ 5.6 km ≫ L: quasi-static) on the Wigley hull:
    under the crest the wall-sided topsides add ρgA_wp·a, in the trough the
    narrowing sections lose only ρgA_wp(a − a³/(3T²)) (A(z) = A_wp(1 − z²/T²)).
    Linear restoring/FK gives ±ρgA_wp·a."""
    L, T, a = 69.0, 4.9, 3.0
    fk = NonlinearFroudeKrylov(wigley, (0, 0, 0), RHO, G)
    waves = WaveField(a, 2 * np.pi / 60.0, np.pi)
    rest = fk.force(np.zeros(6), 0.0, CALM)[2]
    period = 60.0
    crest = fk.force(np.zeros(6), 0.0, waves)[2] - rest           # crest at the origin at t = 0
    trough = rest - fk.force(np.zeros(6), period / 2, waves)[2]
    a_wp = hydrostatics(wigley).waterplane_area
    k = waves.k[0]
    # quasi-static references, with the depth decay e^{kz} and the crest's
    # phase variation along the hull (kL/2 = 0.04) as 1-D integrals
    gain = RHO * G * quad(lambda x: 2 * 0.5 * 14.5 * (1 - (2 * x / L) ** 2) * a * np.cos(k * x),
                          -L / 2, L / 2)[0]
    loss = RHO * G * a_wp * (a - a ** 3 / (3 * T ** 2))
    # measured −0.74 % and −0.19 %: the Wheeler decay over the draft (kT = 0.005)
    # and the small non-quasi-static part, of order kT
    assert crest == pytest.approx(gain, rel=0.01)
    assert trough == pytest.approx(loss, rel=0.01)
    assert trough < 0.9 * crest


def test_bad_pose_named(wigley):
    fk = NonlinearFroudeKrylov(wigley, (0, 0, 0))
    with pytest.raises(ValueError, match="pose"):
        fk.force([0, 0, np.nan, 0, 0, 0], 0.0, CALM)
    with pytest.raises(ValueError, match="pose"):
        fk.force([0, 0, 0], 0.0, CALM)
    with pytest.raises(ValueError, match="time"):
        fk.force(np.zeros(6), np.nan, CALM)
    with pytest.raises(ValueError, match="wave amplitude"):
        WaveField([np.nan], [1.0], 0.0)
