"""TetherCageModel without FMI: the sheave velocity derived from heave samples, the
check of the velocity input against the heave input, the Newton-failure warning, and
their state."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.inputs.signals import irregular_sea, ramp_in, regular_wave
from models.tether import tether_kernel as K
from models.tether.sheave_inputs import heave_rate
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters


def drive(model, motion, velocity="exact", dt=None):
    """Step ``model`` through ``motion`` (velocity "exact", "zero" or "derived");
    top tension after each step and the warnings as (sample index, name, text)."""
    dt = dt or motion.dt
    tension, found = np.empty(len(motion.heave)), []
    for k, heave in enumerate(motion.heave):
        v = {"exact": motion.velocity[k], "zero": 0.0, "derived": None}[velocity]
        found += [(k, name, text) for name, text in model.step(dt, heave, v)]
        tension[k] = model.top_tension
    return tension, found


def test_heave_rate_is_exact_for_a_parabola_with_unequal_steps():
    def parabola(t):
        return 0.3 - 1.2 * t + 0.7 * t ** 2

    t, a, b = 2.0, 0.013, 0.021
    assert heave_rate(parabola(t), parabola(t - a), parabola(t - a - b), a, b) == pytest.approx(
        -1.2 + 1.4 * t, rel=1e-9)


@pytest.mark.parametrize("dt, gain_error, lag_deg", [(0.01, 3.0e-5, 1.2e-5), (0.05, 7.4e-4, 1.5e-3)])
def test_heave_rate_gain_and_phase_at_0_15_hz_are_the_documented_ones(dt, gain_error, lag_deg):
    omega = 2 * math.pi * 0.15
    t = dt * np.arange(2, 2000)
    estimate = heave_rate(np.sin(omega * t), np.sin(omega * (t - dt)), np.sin(omega * (t - 2 * dt)), dt, dt)
    # least-squares fit estimate = ω·G·cos(ωt − φ)
    c, s = np.linalg.lstsq(np.column_stack([np.cos(omega * t), np.sin(omega * t)]), estimate / omega,
                           rcond=None)[0]
    assert math.hypot(c, s) - 1.0 == pytest.approx(gain_error, rel=0.02)
    assert math.degrees(math.atan2(s, c)) == pytest.approx(lag_deg, rel=0.05)


def test_derived_velocity_gives_the_tension_of_the_exact_one():
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, 60.0, 0.01), 15.0)
    exact, _ = drive(TetherCageModel(), motion)
    derived, found = drive(TetherCageModel(), motion, "derived")
    keep = slice(3000, None)
    assert np.std(derived[keep]) / np.std(exact[keep]) == pytest.approx(1.0, abs=1e-3)
    assert not found


def test_a_heave_only_host_is_warned_once_at_the_end_of_the_first_window():
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, 30.0, 0.01), 2.0)
    tension, found = drive(TetherCageModel(), motion, "zero")
    assert [(k, name) for k, name, _ in found] == [(500, "ship.heave_velocity")]
    assert "ship.derive_velocity = true" in found[0][2]
    assert np.ptp(tension) == 0.0                     # the silent error the warning is about


@pytest.mark.parametrize("dt", [0.01, 0.05])
@pytest.mark.parametrize("sea", ["regular", "irregular"])
def test_no_false_alarm_on_exact_heave_and_velocity(sea, dt):
    if sea == "regular":
        motion = ramp_in(regular_wave(1.0, 2.0, 60.0, dt), 10.0)   # 0.5 Hz: the integral's error is larger
    else:
        motion = ramp_in(irregular_sea(6.0, 6.0, 300.0, dt, seed=2), 20.0)
    _, found = drive(TetherCageModel(), motion)
    assert not found


def test_a_step_after_run_derives_and_checks_from_the_run_s_last_samples():
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, 40.0, 0.01), 10.0)
    exact = TetherCageModel()
    drive(exact, motion)
    derived, checked = TetherCageModel(), TetherCageModel()
    for model in (derived, checked):
        model.run(0.01, motion.heave[:2000], motion.velocity[:2000])
    for k in range(2000, len(motion.heave)):
        assert not derived.step(0.01, motion.heave[k], None)
        assert not checked.step(0.01, motion.heave[k], motion.velocity[k])
    assert derived.top_tension == pytest.approx(exact.top_tension, rel=1e-4)


def test_the_first_newton_failure_is_warned_once():
    dt = 0.05
    model = TetherCageModel(TetherCageParameters(max_step=dt))
    # 2.5 m 5 s waves at 50 ms: snaps, which took the semi-smooth Newton iteration past its 30
    # iterations until the substeps were refined at slack/taut switches (tether_kernel.SWITCH_TRANSITS);
    # they take up to 7 now, so the limit is lowered to 4 here to make failures
    model.prm[K.P_MAX_ITER] = 4
    motion = ramp_in(regular_wave(2.5, 5.0, 30.0, dt), 10.0)
    counts = []
    found = []
    for k, heave in enumerate(motion.heave):
        found += [(k, name, text) for name, text in model.step(dt, heave, motion.velocity[k])]
        counts.append(model.newton_failures)
    first = int(np.argmax(np.array(counts) > 0))
    assert counts[-1] > counts[first] > 0
    assert [(k, name) for k, name, _ in found] == [(first, "solver.newton_failures")]
    assert "solver.max_step (now 0.05 s)" in found[0][2]


def test_state_holds_the_heave_history_and_the_check():
    # restored twice at 3 s: 3 s more of derived velocity (the heave history), then a
    # heave-only host (the check window and its warning)
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, 12.0, 0.01), 2.0)
    model = TetherCageModel()
    for k in range(300):
        model.step(0.01, motion.heave[k], None)
    saved = TetherCageModel.state_from_bytes(TetherCageModel.state_to_bytes(model.get_state()))
    runs = []
    for _ in range(2):
        model.set_state(saved)
        runs.append([(model.step(0.01, h, None if k < 600 else 0.0), model.top_tension)
                     for k, h in enumerate(motion.heave[300:], start=300)])
    assert runs[0] == runs[1]
    # the check window starts at the last derived sample (5.99 s) and ends 5 s later
    assert [k for k, (w, _) in enumerate(runs[0], start=300) if w] == [1099]
