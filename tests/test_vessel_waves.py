"""Incident wave field: lattice Taylor evaluation, JONSWAP realisation, bad input."""

import numpy as np
import pytest

from models.vessel.waves import WaveField

G = 9.81


def brute_force(field, points, t):
    """ζ and the Wheeler-stretched head by the textbook double loop."""
    x, y, z = points.T
    s = x * np.cos(field.direction) + y * np.sin(field.direction)
    zeta = np.zeros(len(points))
    for a, w, e in zip(field.amplitude, field.omega, field.phase):
        zeta += a * np.cos(w * w / G * s - w * t + e)
    head = -z.copy()
    for a, w, e in zip(field.amplitude, field.omega, field.phase):
        k = w * w / G
        head += a * np.cos(k * s - w * t + e) * np.exp(k * (z - zeta))
    return zeta, head


@pytest.fixture(scope="module")
def sea():
    return WaveField.jonswap(hs=3.0, tp=9.0, gamma=2.2, direction=np.radians(160.0), seed=7, n_components=120)


def test_lattice_sums_equal_the_direct_sums(sea):
    points = np.random.default_rng(0).uniform([-40, -10, -8], [40, 10, 0], (500, 3))
    zeta, head = brute_force(sea, points, 123.4)
    got_head, got_zeta = sea.pressure_head(points, 123.4)
    np.testing.assert_allclose(got_zeta, zeta, atol=1e-12 * 3.0)
    np.testing.assert_allclose(got_head, head, atol=1e-12 * 10.0)
    np.testing.assert_allclose(sea.elevation(points[:, 0], points[:, 1], 123.4), zeta, atol=1e-12 * 3.0)
    # wavenumbers need not be equally spaced
    uneven = WaveField(sea.amplitude[::7], sea.omega[::7] * np.linspace(1, 1.1, len(sea.omega[::7])), 0.3,
                       sea.phase[::7])
    zeta, head = brute_force(uneven, points, 5.0)
    np.testing.assert_allclose(uneven.pressure_head(points, 5.0)[0], head, atol=1e-12 * 10.0)


def test_jonswap_energy_peak_and_seed(sea):
    # the scale is set so that the variance is exactly Hs²/16
    assert 4 * np.sqrt(0.5 * np.sum(sea.amplitude ** 2)) == pytest.approx(3.0, rel=1e-12)
    # the largest spectral density a²/(2Δω) sits in the bin of ω_p = 2π/Tp
    density = sea.amplitude ** 2 / 2 / np.gradient(sea.omega)
    assert abs(sea.omega[np.argmax(density)] - 2 * np.pi / 9.0) <= np.gradient(sea.omega)[np.argmax(density)]
    again = WaveField.jonswap(3.0, 9.0, 2.2, np.radians(160.0), seed=7, n_components=120)
    other = WaveField.jonswap(3.0, 9.0, 2.2, np.radians(160.0), seed=8, n_components=120)
    np.testing.assert_array_equal(again.phase, sea.phase)
    assert not np.allclose(other.phase, sea.phase)


def test_jonswap_three_hour_record_has_the_target_hs(sea):
    """Over 3 h at a point the sample variance is Σa²/2 up to the cross terms
    ~ 1/(Δω·T) between components: realised Hs within 0.5 % (measured ≤ 0.12 %
    over four seeds)."""
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    zeta = np.array([sea.elevation(0.0, 0.0, ti) for ti in t]).ravel()
    assert 4 * zeta.std() == pytest.approx(3.0, rel=0.005)


def direct_series(field, s, depth, c):
    """Re Σ_j c_j e^{k_j (depth + i s)}, term by term."""
    return (np.exp(np.multiply.outer(depth + 1j * s, field.k)) @ c).real


@pytest.mark.parametrize("tp, points, spread", [
    (9.0, 5, 80.0),          # fewer than _TAYLOR_POINTS: term by term
    (9.0, 3000, 80.0),       # a hull: ~36 × 4 nodes
    (5.0, 3000, 150.0),      # short waves, long span: ~300 × 20 nodes
    (15.0, 200, 1.0e-3),     # all points within one node
])
def test_real_series_equals_the_term_by_term_sum(tp, points, spread):
    """The lattice Taylor sums (real_series) equal the textbook sum within 1e-12 of Σ a_j,
    at a single depth (elevations, real arithmetic) and at scattered depths."""
    field = WaveField.jonswap(hs=4.0, tp=tp, gamma=3.3, direction=0.4, seed=3, n_components=150)
    rng = np.random.default_rng(1)
    s = rng.uniform(-spread / 2, spread / 2, points)
    depth = rng.uniform(-min(spread, 12.0), 0.0, points)
    c = field.phasors(42.0)
    scale = field.amplitude.sum()
    np.testing.assert_allclose(field.real_series(s, depth, c), direct_series(field, s, depth, c), atol=1e-12 * scale)
    np.testing.assert_allclose(field.real_series(s, 0.0, c), direct_series(field, s, 0.0, c), atol=1e-12 * scale)
    np.testing.assert_allclose(field.real_series(s, -3.0, c), direct_series(field, s, -3.0, c), atol=1e-12 * scale)
    same = np.full(points, -2.0)           # an array of equal depths: one row of nodes, complex δ
    np.testing.assert_allclose(field.real_series(s, same, c), direct_series(field, s, same, c), atol=1e-12 * scale)
    # shapes are kept
    grid = s[: points - points % 5].reshape(5, -1)
    assert field.real_series(grid, 0.0, c).shape == grid.shape


def test_phasors_follow_the_time(sea):
    first = sea.phasors(3.0).copy()
    np.testing.assert_array_equal(first, sea.amplitude * np.exp(1j * (sea.phase - sea.omega * 3.0)))
    np.testing.assert_array_equal(sea.phasors(4.0), sea.amplitude * np.exp(1j * (sea.phase - sea.omega * 4.0)))
    np.testing.assert_array_equal(sea.phasors(3.0), first)


@pytest.mark.parametrize("kwargs, word", [
    (dict(hs=-1.0, tp=9.0, gamma=2.2), "hs"),
    (dict(hs=3.0, tp=0.0, gamma=2.2), "tp"),
    (dict(hs=3.0, tp=9.0, gamma=2.2, band=(1.2, 3.0)), "band"),
    (dict(hs=3.0, tp=9.0, gamma=2.2, n_components=2), "n_components"),
])
def test_jonswap_bad_input_named(kwargs, word):
    with pytest.raises(ValueError, match=word):
        WaveField.jonswap(direction=np.pi, seed=1, **kwargs)


def test_regular_and_calm():
    wave = WaveField.regular(2.0, 8.0, np.pi)
    assert wave.amplitude[0] == 1.0 and wave.k[0] == pytest.approx((2 * np.pi / 8.0) ** 2 / G)
    # head seas: the crest at the origin at t = 0 travels towards −x
    assert wave.elevation(0.0, 0.0, 0.0) == pytest.approx(1.0)
    c = (2 * np.pi / 8.0) / wave.k[0]
    assert wave.elevation(-c * 1.0, 0.0, 1.0) == pytest.approx(1.0)
    head, zeta = WaveField.calm().pressure_head(np.array([[0.0, 0.0, -2.0]]), 0.0)
    assert head[0] == 2.0 and zeta[0] == 0.0
    with pytest.raises(ValueError, match="period"):
        WaveField.regular(1.0, -3.0, 0.0)


def test_start_up_ramp_scales_every_wave_quantity():
    """``ramp`` T_r: r(t) = ½(1 − cos πt/T_r) up to T_r (0 at the start, ½ halfway, 1 from
    T_r on, C¹ at both ends), multiplying the phasors and so the elevation, the pressure
    and the kinematics alike; the raw phasors are the unramped ones; no ramp: r ≡ 1."""
    ramped, plain = WaveField.regular(2.0, 8.0, np.pi, ramp=40.0), WaveField.regular(2.0, 8.0, np.pi)
    assert [ramped.ramp_factor(t) for t in (-1.0, 0.0, 20.0, 40.0, 99.0)] == pytest.approx([0.0, 0.0, 0.5, 1.0, 1.0])
    assert plain.ramp_factor(-1.0) == plain.ramp_factor(0.0) == 1.0
    h = 1e-4                                                             # slopes at the ends vanish
    assert ramped.ramp_factor(h) / h < 1e-3 and (1.0 - ramped.ramp_factor(40.0 - h)) / h < 1e-3
    point = np.array([[3.0, 1.0, -2.0]])
    for t in (5.0, 20.0, 55.0):
        r = ramped.ramp_factor(t)
        np.testing.assert_allclose(ramped.phasors(t), r * plain.phasors(t), rtol=1e-15)
        np.testing.assert_array_equal(ramped.raw_phasors(t), plain.phasors(t))
        assert ramped.elevation(3.0, 1.0, t) == pytest.approx(r * plain.elevation(3.0, 1.0, t), abs=1e-14)
        np.testing.assert_allclose(ramped.particle_velocity(point, 0.0, t), r * plain.particle_velocity(point, 0.0, t),
                                   atol=1e-14)
    jonswap = WaveField.jonswap(3.0, 9.0, 3.3, np.pi, 1, ramp=30.0)
    assert jonswap.ramp == 30.0 and abs(jonswap.phasors(0.0)).max() == 0.0
    with pytest.raises(ValueError, match="ramp"):
        WaveField.regular(1.0, 8.0, 0.0, ramp=-1.0)
