"""TetherCage.fmu under hosts that connect ship.heave only: the warning that names
ship.heave_velocity, ``ship.derive_velocity``, no false alarm on a correctly connected
host, FMU state of the new bookkeeping, and solver health (``solver.newton_failures``).

The FMU is built from this checkout into a temporary folder and run by
``tests/heave_only_driver.py`` in fresh host processes. Run with ``-s`` for the figures.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import run_in_fresh_host
from fmu_src.build import build
from harness import run as run_tethercage
from harness.inputs.signals import irregular_sea, ramp_in, regular_wave

DRIVER = Path(__file__).with_name("heave_only_driver.py")
DT = 0.01
WARNING = 1  # fmi2Warning
RAMP, DURATION = 15.0, 90.0


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return build("TetherCage", tmp_path_factory.mktemp("heave_only_fmu"))


def drive(fmu, tmp_path, name, rows, params=None, dt=DT, scenario="run", **extra):
    """Run the driver on ``rows`` (one column: a heave-only host); (result, outputs)."""
    np.save(tmp_path / f"{name}.npy", rows)
    spec = dict(fmu=str(fmu), inputs=str(tmp_path / f"{name}.npy"), dt=dt, params=params or {},
                out=str(tmp_path / f"{name}.npz"), **extra)
    result, _ = run_in_fresh_host(scenario, spec, tmp_path, driver=DRIVER)
    return result, (np.load(tmp_path / f"{name}.npz")["outputs"] if scenario == "run" else None)


def warnings(result):
    return [m for m in result["log"] if m[0] == WARNING]


@pytest.fixture(scope="module")
def sheave_runs(fmu, tmp_path_factory):
    """ROPOS defaults, a regular 0.15 Hz sheave wave of 1 m, 90 s at 10 ms: the exact
    heave and velocity, the heave only, the heave only with ship.derive_velocity."""
    work = tmp_path_factory.mktemp("sheave_runs")
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, DURATION, DT), RAMP)
    heave = motion.heave[:, None]
    both = np.column_stack([motion.heave, motion.velocity])
    return {name: drive(fmu, work, name, rows, params) for name, rows, params in (
        ("exact", both, None), ("heave_only", heave, None),
        ("derived", heave, {"ship.derive_velocity": True}))}


def tension_std(outputs):
    return float(np.std(outputs[int(2 * RAMP / DT):, 0]))


def test_a_heave_only_host_is_warned_once_naming_ship_heave_velocity(sheave_runs):
    result, outputs = sheave_runs["heave_only"]
    found = warnings(result)
    print(f"\nwarning: {found[0][2] if found else None}")
    assert len(found) == 1
    status, category, message = found[0]
    assert category == "logStatusWarning"
    assert "ship.heave_velocity" in message and "ship.derive_velocity = true" in message
    assert "t = 5 s" in message                       # the end of the first 5 s window
    # what it warns about: the tether moved rigidly with the ship, static tension
    assert tension_std(outputs) < 1e-6 * tension_std(sheave_runs["exact"][1])


def test_derived_velocity_gives_the_tension_of_the_exact_velocity(sheave_runs):
    exact, derived = sheave_runs["exact"][1], sheave_runs["derived"][1]
    ratio = tension_std(derived) / tension_std(exact)
    pointwise = float(np.max(np.abs(derived[:, 0] - exact[:, 0])) / tension_std(exact))
    print(f"\ntension.top std: exact {tension_std(exact):.1f} N, derived {tension_std(derived):.1f} N, "
          f"ratio {ratio:.6f}; max point-wise difference {pointwise:.2e} of the std; "
          f"loop wall time exact {sheave_runs['exact'][0]['wall_time']:.2f} s, "
          f"derived {sheave_runs['derived'][0]['wall_time']:.2f} s for {sheave_runs['exact'][0]['steps']} steps")
    assert abs(ratio - 1.0) < 0.03
    assert not warnings(sheave_runs["derived"][0])


def test_a_correctly_connected_host_gets_no_warning_and_no_newton_failure(sheave_runs):
    result, outputs = sheave_runs["exact"]
    assert not warnings(result), warnings(result)
    assert np.all(outputs[:, 3] == 0)                 # solver.newton_failures


def test_no_false_alarm_in_the_irregular_sea_at_50_ms(fmu, tmp_path):
    motion = ramp_in(irregular_sea(3.0, 9.0, 300.0, 0.05, seed=1), 20.0)
    result, _ = drive(fmu, tmp_path, "irregular", np.column_stack([motion.heave, motion.velocity]), dt=0.05)
    assert not warnings(result), warnings(result)


def _without_instance(logs):
    return [[message.split(": ", 1)[1] for message in log] for log in logs]


@pytest.mark.parametrize("params, split", [({}, 300), ({"ship.derive_velocity": True}, 1234)])
def test_a_restored_run_continues_bit_for_bit_with_the_same_warnings(fmu, tmp_path, params, split):
    # A heave-only host. Without ship.derive_velocity: split at 3 s, before the first
    # check window ends, so each continuation warns at 5 s (the tension stays static).
    # With it: split at 12.34 s, the derived velocity depends on the heave history.
    motion = ramp_in(regular_wave(1.0, 1.0 / 0.15, 20.0, DT), 2.0)
    result, _ = drive(fmu, tmp_path, "state", motion.heave[:, None], params, scenario="state", split=split)
    assert result["changes"] == bool(params)
    assert result["rollback_identical"] and result["deserialised_identical"]
    logs = _without_instance(result["logs"])
    assert logs[0] == logs[1] == logs[2]
    assert len(logs[0]) == (0 if params else 1)


NEWTON_CASE = dict(params={"solver.max_step": 0.05}, dt=0.05, amplitude=2.5, period=5.0, duration=30.0)
"""Snap loads in a 2.5 m, 5 s sheave wave with 50 ms solver steps: 6 Newton failures from
24.0 s before the substeps were refined at slack/taut switches (tether_kernel.SWITCH_TRANSITS)."""


def test_the_snaps_that_failed_newton_are_refined_and_warn_nothing(fmu, tmp_path):
    case = NEWTON_CASE
    motion = ramp_in(regular_wave(case["amplitude"], case["period"], case["duration"], case["dt"]), 10.0)
    result, outputs = drive(fmu, tmp_path, "newton", np.column_stack([motion.heave, motion.velocity]),
                            case["params"], dt=case["dt"])
    assert np.all(outputs[:, 3] == 0)                   # solver.newton_failures
    assert outputs[:, 0].max() > 1.5 * 87142.0          # the snaps are there (static top tension 87 kN)
    assert warnings(result) == []


def test_summary_json_reports_the_newton_failures(fmu):
    case = NEWTON_CASE
    overrides = {"run.duration": case["duration"], "run.step": case["dt"], "input.ramp": 10.0,
                 "input.kind": "sine", "input.amplitude": case["amplitude"],
                 "input.period": case["period"], **case["params"]}
    snapping = run_tethercage(overrides=overrides, write=False, fmu=fmu)
    normal = run_tethercage(overrides={"run.duration": 20.0, "sea.ramp": 5.0}, write=False, fmu=fmu)
    assert snapping.summary["solver_newton_failures"] == int(snapping["solver.newton_failures"][-1]) == 0
    assert normal.summary["solver_newton_failures"] == 0
