"""Winch speed: µs per 10 ms communication step, the model alone and Winch.fmu under fmpy.

Cases (default parameters unless said; line pull 87 kN, the ROPOS static top tension;
``--steps`` steps of 10 ms):

- ``mode 1``: speed command 1 m/s·sin(2π t/50 s), no compensation (within the limits);
- ``mode 2 unsaturated``: AHC on a 2 m / 0.15 Hz sheave heave with limits no motion
  reaches (100 m/s, 1000 m/s², 1 TW);
- ``mode 2 saturated``: the same heave with the default limits (its 1.78 m/s² exceed the
  1 m/s² drive: saturated most of the time);
- ``mode 2 power limited``: the same with ``winch.max_power`` 120 kW, so the power
  limit's bisection runs in the substeps where it acts.

Timed in this one process (pythonfmu runs the slaves in the host's interpreter), in
interleaved rounds, best of ``--repeat``: (a) ``WinchModel.step`` in a plain loop over
the precomputed input rows; (b) each Winch FMU in a bare fmpy loop (``setReal`` of the six
inputs, ``doStep``, ``getReal`` of the four Real outputs, ``getBoolean`` of
``winch.saturated``), instantiated and initialised outside the timing
(``harness.runs.fmi_slave.Slave``, as the harness does). Wall time and the thread's CPU
time are printed (on a shared machine the CPU time is the steadier). The first FMU
instance's instantiate-to-first-step wall time is printed too (it includes loading or
compiling the numba kernel: compiled once per machine, then cached, models/jit.py).

    .venv/bin/python benchmarks/winch_benchmark.py [--model PATH] [--fmu [LABEL=]PATH ...]
                                                   [--steps 5000] [--repeat 5]

``--model`` times the ``WinchModel`` of another ``winch_model.py`` file (a copy of an
older version) instead of the checkout's; give ``--fmu`` several times to compare FMUs
(e.g. a build of older code) in one sitting; default ``build/fmu/Winch.fmu``.
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import time
from contextlib import ExitStack
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmu_src.interface import WINCH_REAL_OUT, WINCH_SATURATED  # noqa: E402
from harness.runs.fmi_slave import Slave  # noqa: E402
from harness.runs.fmu_runner import DEFAULT_WINCH_FMU, FmuSession  # noqa: E402
from models.winch.winch_model import INPUT_NAMES  # noqa: E402
from models.parameter_fields import with_structured_names  # noqa: E402
from models.winch.winch_params import SPEED, SPEED_AHC, WinchParameters  # noqa: E402

DT = 0.01
TENSION = 87.0e3
"""Line pull [N]."""
HEAVE, FREQUENCY = 2.0, 0.15
"""Sheave heave amplitude [m] and frequency [Hz]."""
UNLIMITED = {"winch.max_speed": 100.0, "winch.max_acceleration": 1000.0, "winch.max_power": 1e12}
CASES = {
    "mode 1": {"winch.mode": SPEED},
    "mode 2 unsaturated": {"winch.mode": SPEED_AHC, **UNLIMITED},
    "mode 2 saturated": {"winch.mode": SPEED_AHC},
    "mode 2 power limited": {"winch.mode": SPEED_AHC, "winch.max_power": 120e3},
}
"""Case → FMU parameter values (structured names)."""


def input_rows(steps: int, mode: int) -> list[list[float]]:
    """The inputs (INPUT_NAMES order) at the steps' start times."""
    t = DT * np.arange(steps)
    w = 2.0 * math.pi * FREQUENCY
    rows = np.zeros((steps, len(INPUT_NAMES)))
    if mode == SPEED:
        rows[:, 0] = np.sin(2.0 * math.pi * t / 50.0)
    rows[:, 2:5] = np.column_stack([HEAVE * np.sin(w * t), HEAVE * w * np.cos(w * t), -HEAVE * w * w * np.sin(w * t)])
    rows[:, 5] = TENSION
    return rows.tolist()


def load_model_module(path: Path | None):
    """The winch_model module: the checkout's, or the one in file ``path``."""
    if path is None:
        from models.winch import winch_model
        return winch_model
    spec = importlib.util.spec_from_file_location("winch_model_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def model_parameters(values: dict) -> WinchParameters:
    """WinchParameters from structured names."""
    return with_structured_names(WinchParameters(), values)


class FmuCase:
    """One Winch FMU under ``label``, extracted once (``session``:
    harness.runs.fmu_runner.FmuSession, entered): fresh initialised instances of a case
    (harness.runs.fmi_slave.Slave, as the harness's hosts drive it)."""

    def __init__(self, label: str, session: FmuSession):
        self.label, self.session = label, session

    def instance(self, params: dict, first: list[float]) -> Slave:
        slave = self.session.slave()
        slave.initialise(params, dict(zip(INPUT_NAMES, first)))
        return slave

    @staticmethod
    def loop(slave: Slave, rows: list[list[float]]) -> None:
        fmu, vin, vout, vsat = slave.fmu, slave.vr(INPUT_NAMES), slave.vr(WINCH_REAL_OUT), slave.vr([WINCH_SATURATED])
        for k, row in enumerate(rows):
            fmu.setReal(vin, row)
            fmu.doStep(k * DT, DT)
            fmu.getReal(vout)
            fmu.getBoolean(vsat)


def clocks() -> np.ndarray:
    """(wall, thread CPU) clock readings [s]."""
    return np.array([time.perf_counter(), time.thread_time()])


def elapsed(start: np.ndarray) -> np.ndarray:
    """(wall, thread CPU) time [s] since the readings ``start``."""
    return clocks() - start


def time_model(module, params: dict, rows: list[list[float]]) -> np.ndarray:
    """(wall, CPU) time [s] of WinchModel.step over ``rows``."""
    model = module.WinchModel(model_parameters(params))
    model.reset(*rows[0][2:5])
    step = model.step
    start = clocks()
    for row in rows:
        step(DT, *row)
    return elapsed(start)


def time_fmu(fmu: FmuCase, params: dict, rows: list[list[float]]) -> tuple[float, np.ndarray]:
    """(wall time [s] to instantiate and initialise a fresh instance, (wall, CPU) time [s] of
    the bare fmpy loop over ``rows`` after it)."""
    start = clocks()
    slave = fmu.instance(params, rows[0])
    setup = elapsed(start)[0]
    start = clocks()
    fmu.loop(slave, rows)
    times = elapsed(start)
    slave.fmu.terminate()
    slave.close()
    return setup, times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, help="a winch_model.py file to time instead of the checkout's")
    parser.add_argument("--fmu", action="append", default=[], help="[LABEL=]PATH of a Winch FMU (repeatable)")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    module = load_model_module(args.model)
    specs = [s.split("=", 1) if "=" in s else [Path(s).stem, s] for s in args.fmu] \
        or [["Winch", str(DEFAULT_WINCH_FMU)]]
    with ExitStack() as stack:
        fmus = [FmuCase(label, stack.enter_context(FmuSession(path, inputs=INPUT_NAMES))) for label, path in specs]
        timings = _time_cases(module, fmus, args.steps, args.repeat, args.model)
    print(f"{'case':22s} {'timed':28s} {'us/step wall':>13s} {'CPU':>7s}")
    for (case, label), (wall, cpu) in timings.items():
        print(f"{case:22s} {label:28s} {wall / args.steps * 1e6:13.1f} {cpu / args.steps * 1e6:7.1f}")
    return 0


def _time_cases(module, fmus: list[FmuCase], steps: int, repeat: int, model: Path | None) -> dict:
    """Best (wall, CPU) time [s] of each case by (case, what was timed), after printing the
    first instance's set-up time of each FMU."""
    rows = {case: input_rows(steps, params["winch.mode"]) for case, params in CASES.items()}
    print(f"model: {model or 'models/winch/winch_model.py'}; {steps} steps of {DT * 1e3:g} ms, best of {repeat}")
    for fmu in fmus:
        setup, times = time_fmu(fmu, CASES["mode 2 saturated"], rows["mode 2 saturated"][:1])
        print(f"{fmu.label}: first instance, instantiate to first step {setup + times[0]:.2f} s")
    time_model(module, CASES["mode 1"], rows["mode 1"][:10])    # compile or load the kernel
    best = {}
    for _ in range(repeat):
        for case, params in CASES.items():
            timings = [("WinchModel.step", time_model(module, params, rows[case]))]
            timings += [(f"{fmu.label} via fmpy", time_fmu(fmu, params, rows[case])[1]) for fmu in fmus]
            for label, times in timings:
                best[case, label] = np.minimum(best.get((case, label), np.inf), times)
    return best


if __name__ == "__main__":
    raise SystemExit(main())
