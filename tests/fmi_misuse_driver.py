"""Drive a built FMU the way a strict importer or a fuzzing harness does, in a fresh host
process: ``python fmi_misuse_driver.py SCENARIO SPEC.json`` prints one ``RESULT {json}``
line (fmu_driver.py's protocol; like it, nothing of the project is imported).

Every FMI call goes through fmpy's ``FMU2Slave`` with a logger that keeps the messages;
a call's outcome is its status (0 ok ... 4 fatal), read off fmpy's ``FMICallException``.
``spec`` names the FMU (``fmu``) and the variables a scenario uses: ``fixed`` (a fixed
Real parameter and a value for it), ``input`` and ``output`` (a Real input and a Real
output), ``dt`` (the step).

Scenarios:
  ``state``      garbage FMU states of the kinds ``spec["kinds"]`` (random bytes, half a
                 state, empty, an .npz without the variables, NaN arrays, arrays of
                 wrong shapes, variables that are not the FMU's), one after the other:
                 the statuses of fmi2DeSerializeFMUstate and fmi2SetFMUstate, then a
                 garbage collection and further calls, which must go on as from the
                 good state
  ``steps``      fmi2DoStep with the step sizes ``spec["steps"]``: status and wall time of each
  ``sequence``   calls outside the FMI 2.0 state machine, each case on a new instance
  ``references`` unknown value references, wrong types, a set of an output
  ``cycles``     instantiate/initialise/step/terminate/free cycles: memory per cycle
"""
from __future__ import annotations

import ctypes
import gc
import io
import math
import os
import sys
import time
from ctypes import byref
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2FMUstate, fmi2ValueReference

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmu_driver  # noqa: E402
from fmu_driver import recording_callbacks  # noqa: E402


class Host(fmu_driver.Host):
    """fmu_driver's host whose instances log into ``messages`` (status, text)."""

    def __init__(self, fmu: str):
        super().__init__(fmu)
        self.messages: list[tuple[int, str]] = []

        def record(_env, _instance, status, _category, message):
            self.messages.append((status, message.decode("utf-8", "replace")))

        self.callbacks = recording_callbacks(record)

    def new(self, name):
        fmu = super().new(name)
        fmu.instantiate = lambda loggingOn=True, **_: type(fmu).instantiate(fmu, callbacks=self.callbacks,
                                                                           loggingOn=loggingOn)
        return fmu

    def errors_since(self, start: int) -> list[str]:
        """Messages of status error or fatal logged since message ``start``."""
        return [text for status, text in self.messages[start:] if status >= 3]


def status(call, *args):
    """The status of an FMI call (0 when fmpy raised nothing)."""
    try:
        call(*args)
        return 0
    except FMICallException as err:
        return fmu_driver._status(err)


def outcome(host, call, *args) -> dict:
    """Status of ``call`` and the error messages it logged."""
    start = len(host.messages)
    got = {"status": status(call, *args), "errors": host.errors_since(start)}
    print(f"CALL {getattr(call, '__name__', call)} {got}", file=sys.stderr, flush=True)   # progress, if the process dies
    return got


def churn() -> None:
    """Fresh allocations and a full garbage collection: an object freed while still in
    use shows here (the crash pythonfmu's exception clean-up caused)."""
    junk = [{"i": i} for i in range(100_000)]
    del junk
    gc.collect()


def zero_steps(host, fmu, n: int, dt: float, t0: float = 0.0) -> list[list[float]]:
    """``n`` steps with the FMU's inputs as they are; the Real outputs after each."""
    vout = [v.valueReference for v in host.md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = []
    for k in range(n):
        fmu.doStep(t0 + k * dt, dt)
        rows.append(list(fmu.getReal(vout)))
    return rows


# ------------------------------------------------------------------ FMU states

def garbage(kind: str, blob: bytes, names: list[str]) -> bytes:
    """Bytes of kind ``kind`` made from the valid serialised state ``blob``."""
    if kind == "random":
        return np.random.default_rng(25).bytes(len(blob))
    if kind == "half":
        return blob[:len(blob) // 2]
    if kind == "empty":
        return b""
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        arrays = {name: z[name] for name in z.files}
    variables = arrays.pop("__variables__")
    if kind == "no_variables":
        pass
    elif kind == "nan_arrays":
        arrays = {k: np.full_like(a, np.nan) if a.dtype.kind == "f" else a for k, a in arrays.items()}
        arrays["__variables__"] = variables
    elif kind == "wrong_shapes":
        arrays = {k: np.append(a, a.ravel()[:1]) for k, a in arrays.items()}
        arrays["__variables__"] = variables
    elif kind == "foreign_variables":
        text = '{"model": 1, "do_step": null, "%s": 1.0}' % names[0]
        arrays["__variables__"] = np.frombuffer(text.encode(), dtype=np.uint8)
    else:
        raise ValueError(kind)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def scenario_state(spec, host):
    """Garbage states of the kinds ``spec["kinds"]`` given in turn to an instance that
    has run 5 steps: for each, the statuses of deserialising and (if that passed) of
    setting it, whether the FMUstate stayed NULL, then, after a garbage collection, a
    step, and whether 5 steps from the good state (fmi2SetFMUstate) equal the 5 the
    instance took from it at first."""
    dt = spec["dt"]
    fmu = host.instance("garbage", {})
    zero_steps(host, fmu, 5, dt)
    good = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(good)
    first = zero_steps(host, fmu, 5, dt, 5 * dt)
    result = {"state_bytes": len(blob), "kinds": {}}
    for kind in spec["kinds"]:
        bad = garbage(kind, blob, [v.name for v in host.md.modelVariables])
        state = fmi2FMUstate()
        got = result["kinds"][kind] = {"deserialise": outcome(host, fmu.deSerializeFMUstate, bad, state)}
        if got["deserialise"]["status"] <= 1:
            got["set"] = outcome(host, fmu.setFMUstate, state)
            got["free"] = status(fmu.freeFMUstate, state)
        got["state_after"] = state.value
        churn()
        got["step_after"] = status(zero_steps, host, fmu, 1, dt, 10 * dt)
        got["restore"] = status(fmu.setFMUstate, good)
        got["continues_identically"] = zero_steps(host, fmu, 5, dt, 5 * dt) == first
    fmu.freeFMUstate(good)
    result["good_freed_to_null"] = good.value is None
    churn()
    result["terminate"] = status(fmu.terminate)
    fmu.freeInstance()
    churn()
    return result


# ------------------------------------------------------------------ step sizes

def scenario_steps(spec, host):
    """fmi2DoStep of each size in ``spec["steps"]`` (a number, or "inf", "nan") on one
    instance, each from where the last left it: status, wall time [s] and error
    messages; then a normal step and whether the outputs are finite."""
    fmu = host.instance("steps", {})
    result = {"steps": []}
    t = 0.0
    for size in spec["steps"]:
        h = float(size)
        start = time.perf_counter()
        got = outcome(host, fmu.doStep, t, h)
        got.update(size=size, seconds=time.perf_counter() - start)
        result["steps"].append(got)
        if got["status"] <= 1:
            t += h
    rows = zero_steps(host, fmu, 1, spec["dt"], t)
    result["finite_after"] = bool(np.all(np.isfinite(rows)))
    result["terminate"] = status(fmu.terminate)
    fmu.freeInstance()
    churn()
    return result


# --------------------------------------------------------------- state machine

def _vr(host, name):
    return host.vr([name])


def case_step_before_initialisation(spec, host, fmu):
    fmu.instantiate()
    r = {"step": outcome(host, fmu.doStep, 0.0, spec["dt"])}
    r["setup"] = status(fmu.setupExperiment, None, 0.0)
    r["enter"] = status(fmu.enterInitializationMode)
    r["step_in_initialisation"] = outcome(host, fmu.doStep, 0.0, spec["dt"])
    r["exit"] = status(fmu.exitInitializationMode)
    r["step_after"] = status(fmu.doStep, 0.0, spec["dt"])
    return r


def case_exit_initialisation_twice(spec, host, fmu):
    """A second fmi2ExitInitializationMode after steps that moved the model: refused,
    and the model goes on from where it was (not rebuilt)."""
    host.initialise(fmu, spec.get("run_params", {}))
    fmu.exitInitializationMode()
    vin, vout = _vr(host, spec["input"]), _vr(host, spec["output"])
    fmu.setReal(vin, [spec["input_value"]])
    zero_steps(host, fmu, 20, spec["dt"])
    before = fmu.getReal(vout)[0]
    r = {"exit_again": outcome(host, fmu.exitInitializationMode), "enter_again": outcome(host, fmu.enterInitializationMode),
         "setup_again": outcome(host, fmu.setupExperiment, None, 0.0)}
    r["output_kept"] = fmu.getReal(vout)[0] == before
    r["moved"] = before != spec["output_at_rest"]
    r["step_after"] = status(fmu.doStep, 20 * spec["dt"], spec["dt"])
    return r


def case_fixed_parameter(spec, host, fmu):
    """A fixed parameter: settable while instantiated and in initialisation mode, refused
    after initialisation (its value and the model's stay the old ones)."""
    name, value = spec["fixed"]
    vr = _vr(host, name)
    fmu.instantiate()
    r = {"set_instantiated": status(fmu.setReal, vr, [value])}
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    r["set_initialisation"] = status(fmu.setReal, vr, [value])
    fmu.exitInitializationMode()
    r["value_after_initialisation"] = fmu.getReal(vr)[0]
    r["set_after_initialisation"] = outcome(host, fmu.setReal, vr, [2.0 * value])
    r["value_kept"] = fmu.getReal(vr)[0]
    r["step_after"] = status(fmu.doStep, 0.0, spec["dt"])
    return r


def case_get_while_instantiated(spec, host, fmu):
    fmu.instantiate()
    return {"get": outcome(host, fmu.getReal, _vr(host, spec["output"]))}


def case_after_terminate(spec, host, fmu):
    host.initialise(fmu, {})
    fmu.exitInitializationMode()
    zero_steps(host, fmu, 2, spec["dt"])
    r = {"terminate": status(fmu.terminate)}
    r["set_input"] = outcome(host, fmu.setReal, _vr(host, spec["input"]), [0.0])
    r["step"] = outcome(host, fmu.doStep, 2 * spec["dt"], spec["dt"])
    r["get"] = status(fmu.getReal, _vr(host, spec["output"]))
    r["terminate_again"] = outcome(host, fmu.terminate)
    return r


def case_reset(spec, host, fmu):
    """fmi2Reset after a run with a fixed parameter changed: back to instantiated with the
    defaults; initialised again, the FMU runs as a new instance does."""
    name, value = spec["fixed"]
    host.initialise(fmu, {name: value})
    fmu.exitInitializationMode()
    zero_steps(host, fmu, 3, spec["dt"])
    r = {"reset": status(fmu.reset)}
    r["step_after_reset"] = status(fmu.doStep, 0.0, spec["dt"])
    r["setup"] = status(fmu.setupExperiment, None, 0.0)
    r["enter"] = status(fmu.enterInitializationMode)
    r["value_after_reset"] = fmu.getReal(_vr(host, name))[0]
    r["exit"] = status(fmu.exitInitializationMode)
    again = zero_steps(host, fmu, 5, spec["dt"])
    fresh = host.instance("fresh", {})
    r["runs_as_new"] = again == zero_steps(host, fresh, 5, spec["dt"])
    fmu_driver.close(fresh)
    return r


def case_after_model_error(spec, host, fmu):
    """A NaN input fails fmi2DoStep (fmi2Error): the instance is in the error state, where
    only what the standard allows is accepted; fmi2Reset makes it usable again."""
    host.initialise(fmu, {})
    fmu.exitInitializationMode()
    vin = _vr(host, spec["input"])
    fmu.setReal(vin, [math.nan])
    r = {"failed_step": status(fmu.doStep, 0.0, spec["dt"])}
    r["step"] = outcome(host, fmu.doStep, 0.0, spec["dt"])
    r["set_input"] = status(fmu.setReal, vin, [0.0])
    r["terminate"] = status(fmu.terminate)
    r["get"] = status(fmu.getReal, _vr(host, spec["output"]))
    r["reset"] = status(fmu.reset)
    host.initialise(fmu, {})
    r["exit"] = status(fmu.exitInitializationMode)
    r["finite_after"] = bool(np.all(np.isfinite(zero_steps(host, fmu, 3, spec["dt"]))))
    return r


def case_restore_after_error(spec, host, fmu):
    """After a failed step, fmi2SetFMUstate of a state saved before it: the run goes on
    from that state as it did the first time."""
    host.initialise(fmu, {})
    fmu.exitInitializationMode()
    zero_steps(host, fmu, 3, spec["dt"])
    state = fmu.getFMUstate()
    first = zero_steps(host, fmu, 3, spec["dt"], 3 * spec["dt"])
    vin = _vr(host, spec["input"])
    fmu.setReal(vin, [math.nan])
    r = {"failed_step": status(fmu.doStep, 6 * spec["dt"], spec["dt"])}
    r["restore"] = status(fmu.setFMUstate, state)
    r["continues_identically"] = zero_steps(host, fmu, 3, spec["dt"], 3 * spec["dt"]) == first
    fmu.freeFMUstate(state)
    return r


def case_state_pointers(spec, host, fmu):
    """fmi2FreeFMUstate sets the pointer to NULL; NULL states are refused (free: ignored);
    a state freed already is refused."""
    host.initialise(fmu, {})
    fmu.exitInitializationMode()
    state = fmu.getFMUstate()
    copy = fmi2FMUstate(state.value)
    r = {"free": status(fmu.freeFMUstate, state), "nulled": state.value is None}
    r["free_null"] = status(fmu.freeFMUstate, state)
    r["set_null"] = outcome(host, fmu.setFMUstate, state)
    size = ctypes.c_size_t()
    r["size_null"] = status(fmu.fmi2SerializedFMUstateSize, fmu.component, state, byref(size))
    r["set_freed"] = outcome(host, fmu.setFMUstate, copy)
    r["free_freed"] = outcome(host, fmu.freeFMUstate, copy)
    r["step_after"] = status(fmu.doStep, 0.0, spec["dt"])
    return r


def case_unsupported_calls(spec, host, fmu):
    """Calls of capabilities the FMU does not declare: refused, the instance goes on."""
    host.initialise(fmu, {})
    fmu.exitInitializationMode()
    vin = (fmi2ValueReference * 1)(*_vr(host, spec["input"]))
    order, value = (ctypes.c_int * 1)(1), (ctypes.c_double * 1)(0.0)
    r = {"set_input_derivatives": outcome(host, fmu.fmi2SetRealInputDerivatives, fmu.component, vin, 1, order, value),
         "get_output_derivatives": status(fmu.fmi2GetRealOutputDerivatives, fmu.component, vin, 1, order, value),
         "cancel_step": outcome(host, fmu.fmi2CancelStep, fmu.component)}
    r["step_after"] = status(fmu.doStep, 0.0, spec["dt"])
    return r


SEQUENCE_CASES = {name[len("case_"):]: f for name, f in dict(globals()).items() if name.startswith("case_")}


def scenario_sequence(spec, host):
    """Each case of ``spec["cases"]`` (default all) on a new instance, freed after it."""
    result = {}
    for name in spec.get("cases", list(SEQUENCE_CASES)):
        fmu = host.new(name)
        result[name] = SEQUENCE_CASES[name](spec, host, fmu)
        fmu.freeInstance()
        churn()
    return result


# ---------------------------------------------------------- value references

def scenario_references(spec, host):
    """Calls with references the FMU does not have or of another type, a set of an
    output, NULL arrays: each refused with its message; between them the instance runs
    on, and its outputs equal a clean instance's."""
    dt = spec["dt"]
    fmu = host.instance("references", {})
    real = _vr(host, spec["output"])
    unknown = [max(v.valueReference for v in host.md.modelVariables) + 99_999]
    calls = {
        "set_unknown": (fmu.setReal, unknown, [0.0]), "get_unknown": (fmu.getReal, unknown),
        "set_output": (fmu.setReal, real, [1.0]), "get_integer_of_real": (fmu.getInteger, real),
        "set_boolean_of_real": (fmu.setBoolean, real, [True]), "get_string_of_real": (fmu.getString, real),
        "set_null_arrays": (fmu.fmi2SetReal, fmu.component, None, 1, None),
        "get_null_arrays": (fmu.fmi2GetReal, fmu.component, None, 1, None),
    }
    result, rows = {}, []
    for k, (name, call) in enumerate(calls.items()):
        result[name] = outcome(host, *call)
        churn()
        rows += zero_steps(host, fmu, 1, dt, k * dt)
    clean = host.instance("clean", {})
    result["runs_as_clean"] = rows == zero_steps(host, clean, len(calls), dt)
    fmu_driver.close(clean)
    result["terminate"] = status(fmu.terminate)
    fmu.freeInstance()
    churn()
    return result


# -------------------------------------------------------------------- leaks

class _Mallinfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                                        "fsmblks", "uordblks", "fordblks", "keepcost")]


_LIBC = ctypes.CDLL(None)
_LIBC.mallinfo2.restype = _Mallinfo2


def memory() -> tuple[float, float]:
    """The resident set (kB) after ``malloc_trim``, so that memory freed but kept by the
    allocator does not count, and the C heap in use (kB, glibc's mallinfo2)."""
    heap = _LIBC.mallinfo2()
    _LIBC.malloc_trim(0)
    with open("/proc/self/statm") as f:
        resident = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    return resident / 1024, (heap.uordblks + heap.hblkhd) / 1024


def scenario_cycles(spec, host):
    """``spec["warmup"]`` then two windows of ``spec["cycles"]`` cycles each of instantiate,
    setup, initialise, one step, terminate, free, each followed by a garbage collection;
    per cycle: the growth of the resident memory and of the C heap in use (kB) in each
    window and the smaller of the two (a leak grows both windows alike; a one-off
    allocation, such as a process-wide table doubling once, only one of them), of the
    objects the garbage collector tracks and of ``sys.path`` over both; then how many slave
    classes of the FMU's name are alive."""
    def cycle(k):
        fmu = host.instance(f"cycle{k}", {})
        fmu.doStep(0.0, spec["dt"])
        fmu_driver.close(fmu)
        gc.collect()

    for k in range(spec["warmup"]):
        cycle(k)
    n = spec["cycles"]
    marks = [memory()]
    objects, path = len(gc.get_objects()), len(sys.path)
    start = time.perf_counter()
    for window in range(2):
        for k in range(n):
            cycle(spec["warmup"] + window * n + k)
        marks.append(memory())
    seconds = time.perf_counter() - start
    rss = [(after[0] - before[0]) / n for before, after in zip(marks, marks[1:])]
    heap = [(after[1] - before[1]) / n for before, after in zip(marks, marks[1:])]
    classes = [o for o in gc.get_objects() if isinstance(o, type) and o.__name__ == host.md.modelName]
    return {"rss_kb_per_cycle": min(rss), "c_heap_kb_per_cycle": min(heap), "rss_kb_per_cycle_windows": rss,
            "c_heap_kb_per_cycle_windows": heap, "objects_per_cycle": (len(gc.get_objects()) - objects) / (2 * n),
            "sys_path_per_cycle": (len(sys.path) - path) / (2 * n), "seconds_per_cycle": seconds / (2 * n),
            "slave_classes_alive": len(classes)}


if __name__ == "__main__":
    raise SystemExit(fmu_driver.main(globals()))
