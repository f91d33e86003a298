"""Non-linear vs linear Froude-Krylov + hydrostatics in irregular seas (issue 4,
acceptance 7; the regular-wave checks are in test_vessel_model.py): long-crested JONSWAP
(Tp 9 s, γ 3.3, head seas) on the coarse Wigley of test_vessel_model.py, with a 40 s
surge spring.

The database here has 49 frequencies (Δω = 0.05 rad/s) and head seas only: the linear
model interpolates X_FK and X_D linearly between database frequencies while the
non-linear one integrates the pressure exactly, and a JONSWAP sea has components between
the grid points. With the 27-frequency database (Δω = 0.1) that interpolation alone makes
1.5 % of rms pitch difference in a 0.1 m sea (the X_FK of a 69 m hull turns fast with ω at
the high-frequency end); halving Δω divides it by four."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from conftest import ROOT
from models.vessel.froude_krylov import NonlinearFroudeKrylov, linear_froude_krylov_coefficients
from models.vessel.hull_build import database
from models.vessel.vessel_model import VesselModel
from models.vessel.vessel_params import VesselParameters
from models.vessel.waves import WaveField
from test_vessel_model import SPECS, run

SPEC = replace(SPECS["wigley"], omega=(0.1, 2.5, 49), directions=1)
TP, SEED, DT = 9.0, 3, 0.05


@pytest.fixture(scope="module")
def wigley():
    pytest.importorskip("capytaine")
    db = database(SPEC, ROOT / "build" / "cache")
    spec = SPEC
    params = VesselParameters(mass=db.rho * db.volume, cog_x=spec.cog[0], cog_y=spec.cog[1], cog_z=spec.cog[2],
                              gyration_roll=spec.gyration[0], gyration_pitch=spec.gyration[1],
                              gyration_yaw=spec.gyration[2], aframe_x=spec.aframe[0], aframe_y=spec.aframe[1],
                              aframe_z=spec.aframe[2],
                              surge_stiffness=db.rho * db.volume * 1.05 * (2 * np.pi / 40.0) ** 2)
    return db, params


def compare(db, params, hs: float, duration: float) -> tuple[np.ndarray, float]:
    """rms(non-linear − linear)/rms(linear) of heave and pitch from equilibrium, and the
    mean heave difference (m)."""
    sea = dict(wave_kind=2, wave_height=hs, wave_period=TP, wave_heading=180.0, wave_seed=SEED)
    nonlinear = run(VesselModel(db, replace(params, **sea)), duration, DT)[:, [2, 4]]
    linear = run(VesselModel(db, replace(params, nonlinear=False, **sea)), duration, DT)[:, [2, 4]]
    difference = nonlinear - linear
    return np.sqrt(np.mean(difference ** 2, axis=0) / np.mean(linear ** 2, axis=0)), difference[:, 0].mean()


def test_small_irregular_sea_nonlinear_equals_linear(wigley):
    """Hs 0.1 m, 120 s: heave and pitch of the two models differ by < 1 % rms of the
    response (measured 0.39 %, 0.48 %)."""
    db, params = wigley
    rel, _ = compare(db, params, 0.1, 120.0)
    print(f"Hs 0.1 m: rms difference / rms = {rel}")
    assert np.all(rel < 0.01), rel


def test_steep_irregular_sea_difference_is_second_order(wigley):
    """Hs 3 and 4.5 m (Hs/λ_p = 1/42, 1/28): the non-linear FK adds terms of second order
    in the wave height (pressure to the instantaneous surface, Wheeler set-down, the
    changing wetted hull), so the relative rms difference of heave and pitch grows in
    proportion to Hs: well above the small-sea figure (> 5 %) and in the ratio
    r(4.5)/r(3) = 1.5 within ±0.3 (measured heave, pitch: 11.0 %, 12.0 % at 3 m, ratios
    1.49, 1.50; 120 s runs at 6 m gave ratios 2.0, 2.1 to 3 m). The non-linear hull also
    rides higher on average, by a mean heave ∝ Hs² (ratio 2.25 within ±0.75; measured
    3.7 mm, 9.1 mm, ratio 2.48): consistent with Pinkster's body-motion term of the
    second-order mean force, ⟨x·∂p/∂z⟩ = ρgk e^{kz}⟨x ζ⟩ > 0 for a hull heaving in phase
    with 9 s waves, outweighs the Wheeler set-down at the keel (the fixed hull of the next
    test is pulled down); the linear model has no mean at all."""
    db, params = wigley
    (low, rise_low), (high, rise_high) = (compare(db, params, hs, 90.0) for hs in (3.0, 4.5))
    print(f"rms difference / rms: Hs 3 m {low}, Hs 4.5 m {high}, ratio {high / low}; "
          f"mean heave difference {rise_low:.4g} m, {rise_high:.4g} m, ratio {rise_high / rise_low:.3f}")
    assert np.all(low > 0.05), low
    np.testing.assert_allclose(high / low, 1.5, atol=0.3)
    assert rise_low > 0.001
    assert rise_high / rise_low == pytest.approx(2.25, abs=0.75)


def test_steep_irregular_sea_pulls_the_fixed_hull_down_more_in_troughs_than_crests(wigley):
    """Hull held at rest in Hs 4 m, 240 s: vertical FK force of the non-linear model
    minus the linear one (the exact linear X_FK at the component frequencies, same
    surface quadrature). Its mean is downward — the Wheeler set-down of the mean pressure,
    −½ρg k a² e^{kz} per component, acting on the bottom (the Wigley is wall-sided at the
    waterline, so the crest-trough volume change has no mean) — and below the bound
    ½ρg A_wp Σ k_j a_j² (e^{kz} ≤ 1) but above a tenth of it (measured −268 kN, 0.54 of
    the bound, 7.6 % of the linear force's rms); the force is skewed: its upper 1 %
    quantile is smaller, relative to the lower one, than the linear force's (crests push
    up less than troughs pull down; measured q99/|q01| 0.82 against 0.955)."""
    db, _ = wigley
    waves = WaveField.jonswap(4.0, TP, 3.3, np.pi, SEED)
    fk = NonlinearFroudeKrylov(db.hull(), SPEC.cog, db.rho, db.g)
    rest = fk.force(np.zeros(6), 0.0, WaveField.calm())[2]
    x_fk = linear_froude_krylov_coefficients(db.hull(), SPEC.cog, waves.omega, [np.pi], db.rho, db.g)[:, 0, 2]
    t = np.arange(0.0, 240.0, 0.25)
    nonlinear = np.array([fk.force(np.zeros(6), ti, waves)[2] for ti in t]) - rest
    linear = (waves.amplitude * np.exp(1j * (waves.phase - np.multiply.outer(t, waves.omega))) @ x_fk).real
    mean = np.mean(nonlinear - linear)
    bound = 0.5 * db.rho * db.g * db.waterplane_area * np.sum(waves.k * waves.amplitude ** 2)
    skew = [np.quantile(f, 0.99) / -np.quantile(f, 0.01) for f in (nonlinear, linear)]
    print(f"mean vertical force difference {mean:.4g} N, bound {bound:.4g} N; q99/|q01| non-linear "
          f"{skew[0]:.3f}, linear {skew[1]:.3f}; rms linear {linear.std():.4g} N")
    assert -bound < mean < -0.1 * bound
    assert skew[0] < skew[1] - 0.03
