"""The FMI 2.0 contract under misuse, for TetherCage.fmu, Winch.fmu and Vessel.fmu.

Each FMU is driven the way a strict importer or a fuzzing harness drives it
(``tests/fmi_misuse_driver.py`` through fmpy's ``FMU2Slave``, a fresh process each time
that must exit 0, ``conftest.run_in_fresh_host``): garbage FMU states, steps of any size,
calls outside the FMI 2.0 state machine (section 4.2.4), unknown references and wrong
types, and instantiate/free cycles. What the FMUs promise: a call the contract does not
allow is fmi2Error with a message naming the call (and the state, the variable or the
reference), no process dies, no NaN comes back with fmi2OK, a refused call leaves the
instance as it was, and instantiating again and again keeps no memory.

Before this contract was enforced (fmu_src/status_shim.c, fmu_src/fmi_contract.c):
garbage states were fmi2Fatal and the next call after a garbage collection died with
SIGSEGV; a 1e6 s step did not return for minutes (Vessel: hours); a second
fmi2ExitInitializationMode rebuilt the model; a fixed parameter set after
initialisation was reported back while the model kept the old value; an unknown value
reference was fmi2Fatal; every instantiation kept 31-42 kB (its class never died).

The bytes that are not a state (each kind a crash before) get a process each; the other
cases of one FMU share a process, each followed by a garbage collection and further calls.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import STATIC_TENSION, built_fmu, run_in_fresh_host

DRIVER = Path(__file__).with_name("fmi_misuse_driver.py")

SPECS = {
    "TetherCage": dict(dt=0.01, fixed=["tether.length", 1000.0], input="ship.heave_velocity", input_value=0.5,
                       output="tension.top", output_at_rest=STATIC_TENSION, largest=1000.0),
    "Winch": dict(dt=0.01, fixed=["winch.max_speed", 1.5], input="winch.speed_command", input_value=0.5,
                  output="winch.payout", output_at_rest=0.0, run_params={"winch.mode": 1}, largest=1000.0),
    "Vessel": dict(dt=0.05, fixed=["mooring.surge_stiffness", 1e5], input="aframe.tether_tension", input_value=1e5,
                   output="motion.heave", output_at_rest=0.0, largest=100.0),
}
"""Per FMU: its step, a fixed parameter and a value it accepts, a Real input and a value
that moves the output named, that output at rest, and the largest step at the defaults
(s: the variable solver.largest_step, README)."""

NAMES = list(SPECS)


def run(name: str, scenario: str, tmp_path: Path, **spec) -> dict:
    result, _ = run_in_fresh_host(scenario, {"fmu": str(built_fmu(name)), **SPECS[name], **spec}, tmp_path,
                                  driver=DRIVER, timeout=600)
    return result


def refused(outcome: dict, *words: str) -> bool:
    """fmi2Error with one error message holding every one of ``words``."""
    return outcome["status"] == 3 and len(outcome["errors"]) == 1 and all(w in outcome["errors"][0] for w in words)


# ----------------------------------------------------------------- FMU states

@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("kind", ["random", "half", "empty", "no_variables"])
def test_bytes_that_are_not_a_state_are_refused_and_the_instance_goes_on(name, kind, tmp_path):
    """fmi2DeSerializeFMUstate of bytes that are no state: fmi2Error saying so (it was
    fmi2Fatal, and the process died at its next garbage collection); the FMUstate stays
    NULL, and after a garbage collection the instance steps on and, restored from its
    good state, continues bit for bit as it did from it."""
    [got] = run(name, "state", tmp_path, kinds=[kind])["kinds"].values()
    assert refused(got["deserialise"], "fmi2DeSerializeFMUstate", "not a state of this FMU"), got
    assert got["state_after"] is None
    assert (got["step_after"], got["restore"], got["continues_identically"]) == (0, 0, True)


@pytest.mark.parametrize("name", NAMES)
def test_readable_states_the_model_cannot_take_are_refused(name, tmp_path):
    """A readable .npz whose arrays are NaN (accepted before, and the next step gave NaN
    with fmi2OK, or fmi2Fatal), of wrong shapes (fmi2Fatal) or whose variables are not
    the FMU's (pythonfmu set them as attributes of the slave, and the next step was
    fmi2Fatal): deserialised, then refused at fmi2SetFMUstate with a message naming the
    state's fault; nothing of it was restored, so the instance steps on from where it
    was; freeing the refused state sets the pointer to NULL."""
    result = run(name, "state", tmp_path, kinds=["nan_arrays", "wrong_shapes", "foreign_variables"])
    faults = {"nan_arrays": "NaN", "wrong_shapes": "has shape", "foreign_variables": "not variables of this FMU"}
    for kind, got in result["kinds"].items():
        assert got["deserialise"]["status"] == 0, (kind, got)
        assert refused(got["set"], "fmu_state", faults[kind], "nothing was restored"), (kind, got)
        assert (got["free"], got["state_after"]) == (0, None), (kind, got)
        assert (got["step_after"], got["restore"], got["continues_identically"]) == (0, 0, True), (kind, got)
    assert result["good_freed_to_null"] and result["terminate"] == 0


# ----------------------------------------------------------------- step sizes

@pytest.mark.parametrize("name", NAMES)
def test_steps_beyond_the_largest_are_refused_at_once(name, tmp_path):
    """The largest step (solver.largest_step) is taken; just above it, 1e6 s (it ran for
    minutes to hours, and the test's process would time out), 1e300 s, ±inf, NaN, 0 and
    a negative step are each refused before the slave sees them, with fmi2Error naming
    communicationStepSize, and the instance steps on (Winch took inf with fmi2OK and gave
    -inf/NaN from then on). benchmarks/fmu_contract.py times them."""
    largest = SPECS[name]["largest"]
    too_large = [largest * (1 + 1e-9), 1e6, 1e300]
    invalid = ["inf", "-inf", "nan", 0.0, -0.01]
    result = run(name, "steps", tmp_path, steps=[largest, *too_large, *invalid])
    taken, *refusals = result["steps"]
    assert taken["status"] == 0, taken
    for got in refusals[:len(too_large)]:
        assert refused(got, "fmi2DoStep", "larger than the largest step", "solver.largest_step"), got
    for got in refusals[len(too_large):]:
        assert refused(got, "fmi2DoStep", "communicationStepSize", "must be a finite number > 0"), got
    assert result["finite_after"] and result["terminate"] == 0


# --------------------------------------------------------------- state machine

@pytest.mark.parametrize("name", NAMES)
def test_calls_outside_the_state_machine_are_refused(name, tmp_path):
    r = run(name, "sequence", tmp_path)

    before = r["step_before_initialisation"]
    assert refused(before["step"], "fmi2DoStep", "state instantiated")
    assert refused(before["step_in_initialisation"], "fmi2DoStep", "state initialization mode")
    assert (before["setup"], before["enter"], before["exit"], before["step_after"]) == (0, 0, 0, 0)

    twice = r["exit_initialisation_twice"]   # it rebuilt the model (TetherCage: back to the static tension)
    assert refused(twice["exit_again"], "fmi2ExitInitializationMode", "state step complete")
    assert refused(twice["enter_again"], "fmi2EnterInitializationMode", "state step complete")
    assert refused(twice["setup_again"], "fmi2SetupExperiment", "state step complete")
    assert twice["moved"] and twice["output_kept"] and twice["step_after"] == 0

    name_fixed, value = SPECS[name]["fixed"]
    fixed = r["fixed_parameter"]             # accepted, and read back while the model kept the old value
    assert (fixed["set_instantiated"], fixed["set_initialisation"]) == (0, 0)
    assert fixed["value_after_initialisation"] == value
    assert refused(fixed["set_after_initialisation"], "fmi2SetReal", name_fixed, "fixed parameter",
                   "state step complete")
    assert fixed["value_kept"] == value and fixed["step_after"] == 0

    assert refused(r["get_while_instantiated"]["get"], "fmi2GetReal", "state instantiated")

    ended = r["after_terminate"]
    assert ended["terminate"] == 0 and ended["get"] == 0
    assert refused(ended["set_input"], "fmi2SetReal", "state terminated")
    assert refused(ended["step"], "fmi2DoStep", "state terminated")
    assert refused(ended["terminate_again"], "fmi2Terminate", "state terminated")

    reset = r["reset"]                       # back to instantiated, the parameters at their defaults
    assert reset["reset"] == 0 and reset["step_after_reset"] == 3
    assert reset["value_after_reset"] != value and reset["runs_as_new"]
    assert (reset["setup"], reset["enter"], reset["exit"]) == (0, 0, 0)

    failed = r["after_model_error"]          # a NaN input: fmi2Error, then only what the error state allows
    assert failed["failed_step"] == 3
    assert refused(failed["step"], "fmi2DoStep", "state error")
    assert (failed["set_input"], failed["terminate"], failed["get"]) == (3, 3, 0)
    assert (failed["reset"], failed["exit"], failed["finite_after"]) == (0, 0, True)

    restored = r["restore_after_error"]
    assert (restored["failed_step"], restored["restore"], restored["continues_identically"]) == (3, 0, True)

    pointers = r["state_pointers"]
    assert pointers["free"] == 0 and pointers["nulled"] and pointers["free_null"] == 0
    assert pointers["size_null"] == 3 and pointers["step_after"] == 0
    for call in ("set_null", "set_freed", "free_freed"):
        assert refused(pointers[call], "FMUstate is not a state of this FMU"), (call, pointers[call])

    unsupported = r["unsupported_calls"]
    assert refused(unsupported["set_input_derivatives"], "fmi2SetRealInputDerivatives", "canInterpolateInputs")
    assert refused(unsupported["cancel_step"], "fmi2CancelStep", "no step is in progress")
    assert unsupported["get_output_derivatives"] == 3 and unsupported["step_after"] == 0


# ---------------------------------------------------------- value references

@pytest.mark.parametrize("name", NAMES)
def test_unknown_references_and_wrong_types_are_errors_not_fatal(name, tmp_path):
    """Each was fmi2Fatal (pythonfmu's KeyError/TypeError): now fmi2Error naming the call
    and the reference, and the instance runs on as a clean one does."""
    r = run(name, "references", tmp_path)
    output = SPECS[name]["output"]
    assert refused(r["set_unknown"], "fmi2SetReal", "is not a variable of this FMU")
    assert refused(r["get_unknown"], "fmi2GetReal", "is not a variable of this FMU")
    assert refused(r["set_output"], "fmi2SetReal", output, "an output")
    assert refused(r["get_integer_of_real"], "fmi2GetInteger", output, "type Real, not Integer")
    assert refused(r["set_boolean_of_real"], "fmi2SetBoolean", output, "type Real, not Boolean")
    assert refused(r["get_string_of_real"], "fmi2GetString", output, "type Real, not String")
    assert refused(r["set_null_arrays"], "fmi2SetReal", "NULL")
    assert refused(r["get_null_arrays"], "fmi2GetReal", "NULL")
    assert r["runs_as_clean"] and r["terminate"] == 0


# -------------------------------------------------------------------- leaks

CYCLES = {"TetherCage": (30, 60, 5.0), "Winch": (30, 60, 5.0), "Vessel": (2, 12, 10.0)}
"""(warm-up, cycles per window, bound on the resident memory kept per cycle, kB) of
instantiate/initialise/step/free; the driver measures two consecutive windows and the
test takes the smaller growth of the two: a leak grows every window alike, a one-off
allocation only one. Winch's process makes one allocation of ~0.9 MB that stays, once
(not traced further; by its size a process-wide table doubling): between its 20th and
30th instance in one build, after its 30th in the next. Over a window of 60 cycles that
reads as 15.7 kB a cycle; the window without it reads 0.0, as 200 cycles after it do. Vessel's
cycles cost ~2 s each (its hydrodynamic model is built twice), so 12 a window; over so
few, the resident memory, which grows by whole pages and allocator arenas, scatters more
(measured 3.4-9.7 kB a cycle over 12-24 cycles, 3.4 over 60 in
benchmarks/fmu_contract.py), hence its bound of 10 kB, still a third of the 31 kB kept
before."""


@pytest.mark.parametrize("name", NAMES)
def test_instantiating_again_and_again_keeps_no_memory(name, tmp_path):
    """Every fmi2Instantiate ran the slave module again and made a slave class that never
    died (71 alive after 70 cycles) and a sys.path entry: 31-42 kB a cycle. Now one class,
    sys.path as it was, one object tracked by the garbage collector a cycle (the list
    pythonfmu's class search keeps), a C heap that grows by less than 2.5 kB a cycle
    (measured 0.1-1.2; 4.5-20 before), and the resident memory, after malloc_trim, by less than 5 kB a
    cycle over 60 cycles (the smaller of two windows, ``CYCLES``; measured 1.9-3.4, docs/fmi-contract.md; Vessel: ``CYCLES``)."""
    warmup, cycles, rss_bound = CYCLES[name]
    r = run(name, "cycles", tmp_path, warmup=warmup, cycles=cycles)
    assert r["slave_classes_alive"] == 1 and r["sys_path_per_cycle"] == 0, r
    assert r["objects_per_cycle"] <= 1.5, r
    assert r["c_heap_kb_per_cycle"] < 2.5, r
    assert r["rss_kb_per_cycle"] < rss_bound, r
