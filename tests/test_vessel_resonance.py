"""The floating cylinder R 5 m, draft 10 m (``tethersim vessel-fmu --hull cylinder --radius 5
--draft 10``), damped only by radiation, at its heave resonance (natural period 7.2 s), in
0.1 m regular head waves of 7 s with a 60 s ramp, over 900 s: why the non-linear model's
first-harmonic heave grows away from the linear one's when the hull floats freely, and that
it does not when it is moored (docs/vessel.md, "At resonance"); and in waves of 6 s, half
its pitch natural period, the parametric (Mathieu) pitch instability of the undamped spar
and its cure, 5 % of critical pitch damping (docs/vessel.md, "Parametric pitch"). Model
level, no FMU.

The cause: the non-linear Froude-Krylov pressure has a mean (second-order) surge force along
the waves (80 N here, −2 mm on the 40 s springs). Nothing holds the free hull, so it drifts
downwave ever faster (4.65 cm/s by 900 s) and meets the waves at the encounter
frequency ω_e = ω − kU, closer to its heave resonance; there the RAO is steep, so 0.43 % in
frequency is 13 % in heave. The linear model has no mean force and stays put. The
frequency-domain RAO at ω_e (:func:`models.vessel.rao.frequency_domain_rao` with ``speed``,
an independent solution of the impedance) predicts what the non-linear run shows, and on
springs the two models agree at ω: the non-linear path puts no energy of its own into the
resonance (its ΔF is held over each step, a lag that could pump a lightly damped mode: it
does not, to 0.1 %).

50 steps a wave period (0.14 s; 20 ms gives the same to 0.05 %: docs/vessel.md's table);
a run of 6430 non-linear steps takes ~8 s.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from conftest import ROOT
from harness.analyses.rao import regular_wave_run, window_harmonic
from models.vessel.hull_build import critical_damping, database, parameter_defaults
from models.vessel.rao import frequency_domain_rao
from models.vessel.vessel_model import LinearHydrodynamics
from models.vessel.vessel_params import VesselParameters

CACHE = ROOT / "build" / "cache"
PERIOD, HEIGHT, RAMP, DURATION = 7.0, 0.1, 60.0, 900.0
WINDOWS = (360.0, 660.0, 900.0)       # s: ends of the 10-period windows fitted
HEAVE = 2


@lru_cache(maxsize=None)
def cylinder():
    """(database, parameters, HullSpec) of the cylinder FMU's defaults (the vessel-fmu
    command's)."""
    from harness.vessel_fmu import add_arguments, hull_spec
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    spec = hull_spec(parser.parse_args(["--hull", "cylinder", "--radius", "5", "--draft", "10", "--output", "x.fmu"]))
    db = database(spec, CACHE)
    return db, VesselParameters(**parameter_defaults(spec, db)), spec


@lru_cache(maxsize=None)
def run(moored: bool, nonlinear: bool = True):
    """Times (n,), pose from equilibrium (n, 6), velocity (n, 6) and parameters of the
    non-linear (or linear) cylinder in the 7 s waves, free or on 40 s surge and sway springs."""
    db, params, _ = cylinder()
    spring = 2 * db.rho * db.volume * (2 * np.pi / 40.0) ** 2 if moored else 0.0
    params = replace(params, nonlinear=nonlinear, surge_stiffness=spring, sway_stiffness=spring)
    return (*regular_wave_run(db, params, PERIOD, HEIGHT, DURATION, PERIOD / 50, RAMP), params)


def heave_rao(params: VesselParameters, speed: float = 0.0) -> float:
    """|heave RAO| (m/m) of the linear model (its fitted radiation) at 7 s, for a hull
    drifting at ``speed`` (m/s) along the waves."""
    db, _, _ = cylinder()
    linear = LinearHydrodynamics(db, params)
    return abs(frequency_domain_rao(linear, 2 * np.pi / PERIOD, np.pi, fitted=True, speed=speed)[0, HEAVE])


def test_moored_cylinder_at_its_heave_resonance_keeps_the_linear_first_harmonic():
    """On springs the non-linear first-harmonic heave is the linear time-domain model's at
    every window to 0.1 % (measured +0.03 %, +0.02 %, +0.02 % at 360, 660 and 900 s), and
    the linear RAO's to 0.5 % from 660 s (measured +0.08 %, +0.02 %, 0.2412 m against
    0.2410 m): the non-linear path adds no energy at the resonance over 900 s. At 360 s
    both models are still 0.6 % below the RAO: the start's free heave (7.21 s, 1.4 % of
    critical: a decay time of 85 s) is not yet gone from the 10-period fit."""
    t, pose, _, params = run(True)
    t_lin, pose_lin, _, _ = run(True, nonlinear=False)
    linear = heave_rao(params) * HEIGHT / 2
    for end in WINDOWS:
        heave = abs(window_harmonic(t, pose, PERIOD, end)[1][HEAVE])
        time_domain = abs(window_harmonic(t_lin, pose_lin, PERIOD, end)[1][HEAVE])
        print(f"moored, to {end:g} s: heave {heave:.4f} m, linear model {time_domain:.4f} m, "
              f"linear RAO {linear:.4f} m")
        assert heave == pytest.approx(time_domain, rel=0.001), end
        if end > 360.0:
            assert heave == pytest.approx(linear, rel=0.005), end


def test_free_cylinder_at_its_heave_resonance_follows_its_encounter_frequency():
    """Free, the hull drifts downwave (x decreasing in head seas) ever faster, and its
    first-harmonic heave grows beyond the linear model's (which stays at the rest position),
    as the RAO at the encounter frequency of its drift speed U over each window says: within
    2 % at each window (measured −1.7, −0.4, −0.7 %: the heave lags the slowly rising U by
    its decay time), while the linear RAO at ω is left by more than 8 % at 900 s (measured
    0.2718 m against 0.2410 m, U = 4.65 cm/s)."""
    t, pose, velocity, params = run(False)
    at_rest = heave_rao(params) * HEIGHT / 2
    for end in WINDOWS:
        sel = (t > end - 10 * PERIOD) & (t <= end)
        speed = -float(velocity[sel, 0].mean())               # along the waves, β = π: towards −x
        heave = abs(window_harmonic(t, pose, PERIOD, end)[1][HEAVE])
        drifting = heave_rao(params, speed) * HEIGHT / 2
        print(f"free, to {end:g} s: drift {speed * 100:.2f} cm/s, heave {heave:.4f} m, RAO at ω_e {drifting:.4f} m, "
              f"at ω {at_rest:.4f} m")
        assert speed > 0.0
        assert heave == pytest.approx(drifting, rel=0.02), end
    assert heave > 1.08 * at_rest


def pitch_peak_to_peak(pitch_ratio: float) -> tuple[float, float]:
    """Pitch peak to peak (rad) over 0–100 s and 600–900 s of the non-linear free cylinder
    in 0.1 m head waves of 6 s from t = 0 at full height, with linear pitch damping of
    ``pitch_ratio`` of critical."""
    db, params, spec = cylinder()
    b = pitch_ratio * critical_damping(db, spec.cog, params.mass * params.gyration_pitch ** 2, 4)
    t, pose, _ = regular_wave_run(db, replace(params, nonlinear=True, pitch_linear=b), 6.0, HEIGHT, DURATION,
                                  6.0 / 50, 0.0)
    return tuple(float(np.ptp(pose[(t >= a) & (t <= e), 4])) for a, e in ((0.0, 100.0), (600.0, 900.0)))


def test_five_percent_critical_pitch_damping_keeps_the_parametric_pitch_down():
    """Undamped (radiation only: 0.03 % of critical in pitch), the pitch the abrupt start
    leaves at the 11.9 s pitch period is amplified by the heave at the wave period
    modulating the pitch restoring (2:1, Mathieu): from 0.018 rad peak to peak in the first
    100 s to 0.101 rad over 600–900 s (0.1006 at 20 ms steps; asserted > 0.06 and > 3× the
    start's). With 5 % of critical (9.4e5 N·m·s/rad) the start transient decays within a
    minute and the forced pitch, 0.0053 rad peak to peak (the linear RAO's), is all that is
    left over 600–900 s: asserted < 0.008 rad, well within the 0.03 rad asked for."""
    undamped, damped = pitch_peak_to_peak(0.0), pitch_peak_to_peak(0.05)
    print(f"pitch p-p undamped {undamped}, 5 % critical {damped} rad")
    assert undamped[1] > 0.06 and undamped[1] > 3 * undamped[0]
    assert damped[1] < 0.008
