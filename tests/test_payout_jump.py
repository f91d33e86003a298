"""An abrupt pay-out at a short length: the slack and snap its strain wave makes, at the
default 10 ms step, against the same run in 1 ms substeps; and a step whose solution the
model cannot represent failing, naming the input that drove it.

ROPOS's tether at 100 m in 50 elements of 2 m (a strain-wave transit of 0.51 ms): a pay-out
of 1 m/s from rest slackens the tether (the unloading wave, 11.7 kN a transit, reaches the
cage's 43 kN in three) and snaps it taut again. Before the substeps were refined at
slack/taut switches (``tether_kernel.SWITCH_TRANSITS``) the 10 ms steps gained energy at
every switch: 7.5e7 N of top tension, the cage above the sheave, every step fmi2OK.

The top tension is compared as its largest 50 ms mean: the 1 ms run carries the element
modes' ringing (hundreds of Hz; 79 kN peaks on a 67 kN envelope), which 10 ms steps do not
represent. Measured (max of the 50 ms mean, 10 ms against 1 ms): abrupt 67.03 / 66.93 kN
(+0.2 %), 0.1 s ramp 66.50 / 67.01 kN (−0.8 %); raw maxima 68.1 / 79.0 and 67.7 / 71.6 kN.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import run_in_fresh_host
from models.errors import InputError
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters
from native_path_driver import jump_payout
from test_native_path import DRIVER

DT = 0.01
STEPS = 300
MEAN = 5            # steps of the moving mean the peaks are compared by (50 ms)


def payout_jump(max_step: float, ramp: float) -> dict:
    """100 m in 50 elements paying out at 1 m/s reached over a linear ramp of ``ramp`` s
    (0: abrupt) from rest, calm sheave, ``STEPS`` steps of ``DT`` in substeps of at most
    ``max_step`` s: the top tension after each step (N), the cage depth at the end (m),
    the Newton failures."""
    model = TetherCageModel(TetherCageParameters(length=100.0, elements=50, max_step=max_step))
    top = np.empty(STEPS)
    for k in range(STEPS):
        payout, rate = jump_payout(k * DT, ramp)
        model.step(DT, 0.0, 0.0, None, payout, rate)
        top[k] = model.top_tension
    return dict(top=top, depth=model.cage_depth, failures=model.newton_failures)


def peak_mean(top: np.ndarray) -> float:
    """The largest ``MEAN``-step moving mean of the top tension (N)."""
    return float(np.convolve(top, np.ones(MEAN) / MEAN, "valid").max())


@pytest.mark.parametrize("ramp", [0.0, 0.1])
def test_an_abrupt_payout_at_100_m_stays_bounded_and_agrees_with_1_ms_substeps(ramp):
    run, reference = payout_jump(0.01, ramp), payout_jump(0.001, ramp)
    assert run["failures"] == reference["failures"] == 0
    assert peak_mean(run["top"]) == pytest.approx(peak_mean(reference["top"]), rel=0.03)
    assert run["top"].max() <= 1.02 * reference["top"].max()       # no spurious energy: below the ringing's peaks
    assert 60e3 < peak_mean(run["top"]) < 75e3                       # the snap: 1.5 static tensions
    assert run["depth"] == pytest.approx(reference["depth"], abs=0.01)


def test_the_same_strain_wave_from_the_sheave_without_payout_is_refined_alike():
    """The sheave moving down at 1 m/s over a tether at rest (the frame moving, the
    material keeping its velocity) is the abrupt pay-out without its growing top element:
    the 10 ms steps gained energy alike (3e7 N), so it is the slack/taut switch of the
    short elements, not the pay-out, that needs the shorter substeps."""
    tops = []
    for max_step in (0.01, 0.001):
        model = TetherCageModel(TetherCageParameters(length=100.0, elements=50, max_step=max_step))
        state = model.get_state()
        state["v"][1:] -= 1.0                           # at rest while the frame moves down at 1 m/s
        model.set_state(state)
        top = []
        for k in range(STEPS):
            model.step(DT, -1.0 * k * DT, -1.0, 0.0)
            top.append(model.top_tension)
        tops.append(np.array(top))
    assert peak_mean(tops[0]) == pytest.approx(peak_mean(tops[1]), rel=0.03)


def test_a_step_whose_solution_is_outside_the_model_fails_naming_the_input_and_changes_nothing():
    """Finite but garbage (a restored state with the cage 150 m above its place, or the
    cage's element stretched by 150 m over its 2 m): the step fails with InputError naming
    the input that drove it, the model left as it was (but for the pay-out's change of
    the frame's rate, which moves no node)."""
    for shift, rate, name, what in ((-150.0, 1.0, "winch.payout_rate", "took the cage up to or above the sheave"),
                                    (150.0, 0.0, "ship.heave_velocity", "strained the tether beyond 1")):
        model = TetherCageModel(TetherCageParameters(length=100.0, elements=50))
        state = model.get_state()
        state["u"][-1] += shift
        model.set_state(state)
        with pytest.raises(InputError) as err:
            model.step(DT, 0.0, -0.1, None, rate * DT, rate)
        assert err.value.name == name and what in str(err.value)
        after = model.get_state()
        kept = ("u", "a", "st") if rate else ("u", "v", "a", "tens", "st")
        assert all(np.array_equal(after[k], state[k]) for k in kept)


def test_the_fmu_native_path_takes_the_abrupt_payout_like_the_model(tethercage_fmu, tmp_path):
    """TetherCage.fmu over the abrupt pay-out (the driver's ``payout_jump`` scenario) on its
    native path: every step fmi2OK, natively but for the splits, and the top tension the
    model's 1 ms run's to the same 3 % (its 50 ms mean)."""
    result, _ = run_in_fresh_host("payout_jump", dict(fmu=str(tethercage_fmu), paths="native"), tmp_path,
                                  driver=DRIVER)
    top = np.array([float.fromhex(row[0]) for row in result["record"]])
    assert result["statuses"] == [0] * STEPS and top.size == STEPS
    native, python = result["counts"][0]
    assert native >= STEPS - 2 and native + python == STEPS
    reference = payout_jump(0.001, 0.0)["top"]
    assert peak_mean(top) == pytest.approx(peak_mean(reference), rel=0.03)
    assert top.max() <= 1.02 * reference.max()
