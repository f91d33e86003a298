"""TetherCage.fmu's and Winch.fmu's native hot path (``fmu_src/native_path.c``, ``docs/native_path.md``):
the same bits, statuses and messages as the Python path (``$TETHERSIM_NATIVE`` = 0) over
the scenario corpus of ``tests/native_path_driver.py``, the built FMU in fresh processes,
and the native path really taking the steps it covers (the entry library's step counts).
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import pytest

from conftest import run_in_fresh_host
from native_path_driver import DT, SCENARIOS, SHEAVE, WINCH, WINCH_SCENARIOS, step_size

from models.errors import InputError
from models.parameter_fields import field_names
from models.tether import tether_payout
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters

DRIVER = Path(__file__).with_name("native_path_driver.py")
# scenario: the step refused with fmi2Error (a NaN or inf input; a pay-out jump no step can make)
REFUSED = {"bad_input": 200, "winch_bad_input": 200, "tiny_step_jump": 600}
# 100 m in 50 elements of 2 m (a last step of 1e-11 s in the tiny_* ones; 1 m/s at once from rest in
# payout_jump); the defaults, 1730 m in 50 of 34.6 m
PAYOUT_SCENARIOS = ("payout", "payout_jump", "tiny_last_step", "tiny_step_jump", "launch")
WARNING, ERROR = 1, 3
ALL_SCENARIOS = {**SCENARIOS, **WINCH_SCENARIOS}


@functools.lru_cache(maxsize=None)
def resize_steps(scenario: str) -> tuple[int, ...]:
    """The steps before which the model splits or merges the top
    element: the model alone (``TetherCageModel.step``, the FMU's Python path) over the
    scenario's inputs up to the step it refuses, ``tether_payout.split_top``/``merge_top``
    counted."""
    params, steps, inputs = SCENARIOS[scenario]
    names = field_names(TetherCageParameters)
    model = TetherCageModel(TetherCageParameters(**{names[k]: v for k, v in params.items()}))
    resized, calls = [], []
    originals = tether_payout.split_top, tether_payout.merge_top

    def counted(function):
        def call(*args):
            calls.append(1)
            return function(*args)
        return call

    tether_payout.split_top, tether_payout.merge_top = (counted(f) for f in originals)
    try:
        for k in range(steps):
            values = inputs(k * DT)
            heave, velocity, _ = (values.get(name, 0.0) for name in SHEAVE)
            payout, rate = (values.get(name, 0.0) for name in WINCH)
            before = len(calls)
            try:
                model.step(step_size(scenario, k), heave, velocity, None, payout, rate)
            except InputError:
                break
            if len(calls) > before:
                resized.append(k)
    finally:
        tether_payout.split_top, tether_payout.merge_top = originals
    return tuple(resized)


def drive(fmu, tmp_path, scenario, paths):
    spec = dict(fmu=str(fmu), paths=paths)
    result, _ = run_in_fresh_host(scenario, spec, tmp_path, driver=DRIVER)
    return result


@pytest.mark.parametrize("scenario", sorted(SCENARIOS) + sorted(WINCH_SCENARIOS))
def test_native_path_gives_the_python_paths_bits_statuses_and_messages(tethercage_fmu, winch_fmu, tmp_path,
                                                                         scenario):
    fmu = winch_fmu if scenario in WINCH_SCENARIOS else tethercage_fmu
    native = drive(fmu, tmp_path, scenario, "native")
    python = drive(fmu, tmp_path, scenario, "python")
    steps = len(native["statuses"])
    assert native["record"] == python["record"]
    assert native["statuses"] == python["statuses"]
    assert native["log"] == python["log"]
    if scenario in REFUSED:           # fmi2Error naming the input, the run stops there
        assert steps == REFUSED[scenario] + 1 and native["statuses"][-1] == ERROR
        assert native["log"][-1][1] == "logModelError"
    else:                             # every step fmi2OK (warnings are logged, the step succeeds)
        assert native["statuses"] == [0] * ALL_SCENARIOS[scenario][1]
    assert python["counts"] == [[0, steps]]
    # Python takes the refused step and exactly the steps that split or merge the top element
    python_steps = (scenario in REFUSED) + (len(resize_steps(scenario)) if scenario in PAYOUT_SCENARIOS else 0)
    assert python_steps <= 0.01 * steps
    assert native["counts"] == [[steps - python_steps, python_steps]]


def test_a_tiny_last_step_is_taken_and_a_payout_jump_in_it_refused_naming_winch_payout(tethercage_fmu, tmp_path):
    """A master's closing step of 1e-11 s with winch.payout 1e-4 m ahead (the re-sync over
    the step before: 1e-2 m/s, not 1e7): fmi2OK, and the outputs what they were (a step of
    1e-11 s moves nothing measurably; 1e-4 of the tensions: the HHT acceleration's share of
    the cage node's balance at such a step). A 1000 m jump there is refused (1e5 m/s over
    the step before). Both on the native path; the Python path's bits are the same
    (test_native_path_gives_the_python_paths_bits_statuses_and_messages)."""
    taken = drive(tethercage_fmu, tmp_path, "tiny_last_step", "native")
    assert taken["statuses"][-1] == 0 and taken["log"] == []
    before, after = ([float.fromhex(x) for x in row[:7]] for row in taken["record"][-2:])
    assert all(math.isfinite(x) for x in after)
    assert after[:2] == pytest.approx(before[:2], rel=1e-4)                 # tension.top, tension.cage (N)
    assert after[2] == pytest.approx(before[2], abs=1e-9)                  # cage.depth (m)
    assert after[6] == pytest.approx(before[6], abs=1e-9)                  # tether.deployed_length (m)
    # cage.heave (m): the sheave's heave sample against the last step's path to it (7e-8 m)
    assert after[3] == pytest.approx(before[3], abs=1e-6)
    assert after[4:6] == pytest.approx(before[4:6], abs=1e-3)              # cage velocity m/s, acceleration m/s²
    refused = drive(tethercage_fmu, tmp_path, "tiny_step_jump", "native")
    assert refused["statuses"][-1] == ERROR
    message = refused["log"][-1][2]
    assert "winch.payout: 1004 m is 1000 m from the pay-out integrated so far, a rate of 100001 m/s over 0.01 s, " \
           "the step before (this step: 1e-11 s), beyond the ±" in message


@pytest.mark.parametrize("scenario", ["payout", "launch"])
def test_the_payout_scenarios_split_and_merge_the_top_element(scenario):
    """The pay-out scenarios resize the top element both ways: splits while lowering,
    merges while recovering (the steps of the native path's comparison above)."""
    steps = resize_steps(scenario)
    _, count, inputs = SCENARIOS[scenario]
    rates = [inputs(k * DT)["winch.payout_rate"] for k in steps]
    assert sum(r > 0 for r in rates) >= 2 and sum(r < 0 for r in rates) >= 2
    assert len(steps) <= 0.01 * count


def test_the_parameter_forces_the_python_path(tethercage_fmu, tmp_path):
    native = drive(tethercage_fmu, tmp_path, "irregular", "native")
    forced = drive(tethercage_fmu, tmp_path, "irregular", "parameter")
    assert forced["record"] == native["record"]
    assert forced["counts"] == [[0, 3000]] and native["counts"] == [[3000, 0]]


def test_the_warnings_of_native_steps_are_the_python_paths(tethercage_fmu, tmp_path):
    native = drive(tethercage_fmu, tmp_path, "heave_only", "native")
    assert native["counts"] == [[1500, 0]]
    assert [(status, category, message.split(",")[0]) for status, category, message in native["log"]] == [
        (WARNING, "logStatusWarning", "first: ship.heave_velocity: in the step from t = 5 s")]


@pytest.mark.parametrize("paths", ["native-python", "python-native"])
@pytest.mark.parametrize("scenario", ["slack_snap", "payout", "launch", "derive_velocity"])
def test_a_state_saved_on_one_path_continues_bit_for_bit_on_the_other(tethercage_fmu, tmp_path, scenario, paths):
    result = drive(tethercage_fmu, tmp_path, scenario, paths)
    half = SCENARIOS[scenario][1] // 2
    assert len(result["record"]) == half
    assert result["restored"] == result["record"]
    native_instance = 0 if paths.startswith("native") else 1
    assert result["counts"][1 - native_instance][0] == 0
    # the native instance: Python took exactly the steps that split or merge the top element
    resized = resize_steps(scenario) if scenario in PAYOUT_SCENARIOS else ()
    taken, python_steps = (2 * half, len(resized)) if native_instance == 0 else (half, sum(k >= half for k in resized))
    assert result["counts"][native_instance] == [taken - python_steps, python_steps]
