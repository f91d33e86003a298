"""TetherCage pay-out speed: pay-out runs through fmpy, and the cost per simulated second
against the deployed length.

(a) TetherCage.fmu through fmpy's bare loop in a fresh process (per step: setReal of
    ``winch.payout`` and ``winch.payout_rate``, doStep, getReal of four outputs), calm
    sheave, 10 ms steps, the winch inputs a pay-out rate and its trapezoidal integral,
    half-cosine ramps of 10 s, ROPOS (wake on). Two runs:

    * lowering: from 50 m to 1730 m at 1 m/s; the nominal element length is
      tether.length / tether.elements at 50 m (``--start-elements``: 2 gives 25 m
      elements, 69 at 1730 m);
    * launch: at the defaults (1730 m in 50 elements of 34.6 m) ``--launch-length`` m
      (300) paid out at 1 m/s.

    Prints the wall time, µs per step (the timed thread's wall and CPU time), the
    real-time factor, the element count at the end and the steps the FMU's native path
    and Python took (``tethersim_native_counts`` of its entry library). ``--fmu`` several
    times compares builds in one sitting (interleaved, best of ``--repeat``).
(b) The model alone (``TetherCageModel.step``, the FMU's Python path without fmpy),
    wake on, calm sheave, a slow pay-out of 0.1 m/s (so the pay-out path with its
    splits is what is timed) at deployed lengths 100, 500, 1730, 3000 m with 34.6 m
    elements (ROPOS's 1730 m / 50): wall time per simulated second, best of ``--repeat``,
    beside the same without pay-out (inputs 0: the fixed-length path). ``--no-model``
    skips it.
(c) With ``--winch`` (a Winch.fmu per ``--fmu`` label): a coupled launch of the harness
    (``tethersim run``'s default job, the main job's irregular sea, with a ``[winch]``
    section: mode 2, speed command plus heave compensation, ``--launch-length`` m paid
    out at 1 m/s from 100 s, 600 s in all; fresh processes): the loop's real-time
    factor, best of ``--repeat``.

    .venv/bin/python benchmarks/payout_benchmark.py [--fmu [LABEL=]PATH ...] [--winch [LABEL=]PATH ...]
        [--start-elements 2] [--launch-length 300] [--repeat 3] [--no-model]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from models.tether.tether_model import TetherCageModel  # noqa: E402
from models.tether.tether_params import TetherCageParameters  # noqa: E402

DT = 0.01
ELEMENT_LENGTH = 1730.0 / 50

FMU_LOOP = r"""
import ctypes, json, sys, time
sys.path.insert(0, sys.argv[6])
import numpy as np
from fmu_driver import Host, close
fmu_path, inputs_path, dt, length, elements = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
host = Host(fmu_path)
fmu = host.instance("bench", {"tether.length": length, "tether.elements": elements})
vin = host.vr(["winch.payout", "winch.payout_rate"])
vout = host.vr(["tension.top", "tension.cage", "cage.depth", "tether.deployed_length"])
rows = np.load(inputs_path).tolist()
start, cpu = time.perf_counter(), time.thread_time()
for k, row in enumerate(rows):
    fmu.setReal(vin, row)
    fmu.doStep(k * dt, dt)
    out = fmu.getReal(vout)
wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
native, python = ctypes.c_longlong(), ctypes.c_longlong()
fmu.dll.tethersim_native_counts(ctypes.c_void_p(fmu.component), ctypes.byref(native), ctypes.byref(python))
close(fmu)
print(json.dumps({"wall": wall, "cpu": cpu, "steps": len(rows), "last": out, "native": native.value,
                  "python": python.value}))
"""


def ramped_inputs(start: float, stop: float, speed: float, ramp: float) -> np.ndarray:
    """Rows (winch.payout, winch.payout_rate) at 10 ms for a pay-out from ``start`` to
    ``stop`` m of tether deployed at ``speed`` m/s with half-cosine ramps of ``ramp`` s,
    then 5 s held."""
    duration = (stop - start) / speed + ramp
    t = DT * np.arange(int(round((duration + 5.0) / DT)) + 1)
    up = np.clip(t / ramp, 0.0, 1.0)
    down = np.clip((duration - t) / ramp, 0.0, 1.0)
    rate = speed * 0.5 * (1.0 - np.cos(np.pi * np.minimum(up, down)))
    position = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * DT)])
    return np.column_stack([position, rate])[:-1]


def fmu_payout(fmu: Path, rows: np.ndarray, length: float, elements: int) -> dict:
    """``FMU_LOOP`` of ``fmu`` (``tether.length``, ``tether.elements``) over ``rows`` in a
    fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        inputs = Path(tmp) / "inputs.npy"
        np.save(inputs, rows)
        proc = subprocess.run([sys.executable, "-c", FMU_LOOP, str(fmu.resolve()), str(inputs), str(DT), str(length),
                               str(elements), str(ROOT / "tests")], capture_output=True, text=True, check=True,
                              cwd=tmp)
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["simulated"] = result["steps"] * DT
    return result


def fmu_line(label: str, result: dict) -> str:
    """One printed line of an ``fmu_payout`` result."""
    top, cage, depth, deployed = result["last"]
    steps, python = result["steps"], result["python"]
    return (f"    {label:<12s} {result['simulated']:.0f} s simulated in {result['wall']:.2f} s wall, "
            f"{1e6 * result['wall'] / steps:.2f} us/step (cpu {1e6 * result['cpu'] / steps:.2f}), "
            f"{result['simulated'] / result['wall']:.0f}x real time; steps native {result['native']}, "
            f"Python {python} ({100.0 * python / steps:.3g} %); at the end deployed {deployed:.3f} m, cage depth "
            f"{depth:.2f} m, top tension {top:.0f} N")


COUPLED_RUN = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
from harness import api
spec = json.loads(sys.argv[2])
result = api.run(None, spec["overrides"], fmu=spec["fmu"], winch_fmu=spec["winch_fmu"], write=False, progress=False)
t = result.trajectory
print(json.dumps({"rtf": t.real_time_factor, "wall": t.wall_time, "simulated": float(t.time[-1] - t.time[0]),
                  "deployed": float(t["tether.deployed_length"][-1]), "steps": len(t.time) - 1}))
"""


def coupled_launch(fmu: Path, winch_fmu: Path, length: float) -> dict:
    """The main job's sea (``tethersim run``'s default scenario) with Winch.fmu (mode 2:
    speed command plus heave compensation) paying out ``length`` m at 1 m/s from 100 s
    (10 s ramps), 600 s in all, in a fresh process: its loop's real-time factor."""
    spec = {"fmu": str(fmu.resolve()), "winch_fmu": str(winch_fmu.resolve()), "overrides": {
        "run.duration": 600.0, "winch.mode": 2,
        "winch.programme.time": [0.0, 100.0, 110.0, 100.0 + length, 110.0 + length],
        "winch.programme.speed_command": [0.0, 0.0, 1.0, 1.0, 0.0]}}
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, "-c", COUPLED_RUN, str(ROOT), json.dumps(spec)], capture_output=True,
                              text=True, check=True, cwd=tmp)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def cost_per_simulated_second(length: float, duration: float, repeat: int, rate: float) -> tuple[float, int]:
    """(wall s per simulated s, elements) of ``TetherCageModel.step`` paying out ``rate``
    (m/s; 0: the fixed length) at ``length``."""
    params = TetherCageParameters(length=length, elements=max(2, round(length / ELEMENT_LENGTH)))
    steps = int(round(duration / DT))
    walls = []
    for _ in range(repeat):
        model = TetherCageModel(params)
        model.step(DT, 0.0, 0.0, None, 0.0, rate)          # JIT warm-up
        start = time.perf_counter()
        for k in range(1, steps + 1):
            model.step(DT, 0.0, 0.0, None, rate * k * DT, rate)
        walls.append(time.perf_counter() - start)
    return min(walls) / duration, model.n_elements


def main() -> int:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from fmpy_subjects import best_of, fmu_argument
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start-elements", type=int, default=2)
    parser.add_argument("--launch-length", type=float, default=300.0, help="m paid out in the launch of (a)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s per length in (b)")
    parser.add_argument("--fmu", type=fmu_argument, action="append",
                        help="[LABEL=]PATH of a TetherCage.fmu (repeatable; default build/fmu/TetherCage.fmu)")
    parser.add_argument("--winch", type=fmu_argument, action="append",
                        help="[LABEL=]PATH of a Winch.fmu for (c), the LABEL of its --fmu (repeatable; none: no (c))")
    parser.add_argument("--no-model", action="store_true", help="skip (b)")
    args = parser.parse_args()
    fmus = args.fmu or [fmu_argument(str(ROOT / "build" / "fmu" / "TetherCage.fmu"))]
    runs = {"lowering": (f"50 m -> 1730 m at 1 m/s, {args.start_elements} elements of "
                         f"{50.0 / args.start_elements:g} m at the start", ramped_inputs(50.0, 1730.0, 1.0, 10.0),
                         50.0, args.start_elements),
            "launch": (f"the defaults (1730 m, 50 elements), {args.launch_length:g} m paid out at 1 m/s",
                       ramped_inputs(1730.0, 1730.0 + args.launch_length, 1.0, 10.0), 1730.0, 50)}
    print("(a) FMU via fmpy's bare loop, best of", args.repeat)
    for name, (what, rows, length, elements) in runs.items():
        best = best_of({label: lambda path=path: fmu_payout(path, rows, length, elements) for label, path in fmus},
                       args.repeat, key=lambda result: result["wall"])
        print(f"  {name}: {what}")
        for label, _ in fmus:
            print(fmu_line(label, best[label]))
    winches = dict(args.winch) if args.winch else {}
    if winches:
        print(f"(c) Winch.fmu + TetherCage.fmu, the main job's sea, mode 2, {args.launch_length:g} m paid out at "
              f"1 m/s, 600 s: the loop's real-time factor, best of {args.repeat}")
        winch_of = {label: winches.get(label, next(iter(winches.values()))) for label, _ in fmus}
        best = best_of({label: lambda path=path, label=label: coupled_launch(path, winch_of[label], args.launch_length)
                        for label, path in fmus}, args.repeat, key=lambda result: -result["rtf"])
        for label, _ in fmus:
            r = best[label]
            print(f"    {label:<12s} {r['simulated']:.0f} s simulated in {r['wall']:.2f} s ({r['rtf']:.0f}x real time, "
                  f"{1e6 * r['wall'] / r['steps']:.1f} us/step); deployed at the end {r['deployed']:.2f} m")
    if args.no_model:
        return 0
    print(f"(b) model alone, wake on, pay-out 0.1 m/s, elements of {ELEMENT_LENGTH:g} m, 10 ms steps:")
    for length in (100.0, 500.0, 1730.0, 3000.0):
        cost, elements = cost_per_simulated_second(length, args.duration, args.repeat, 0.1)
        fixed, _ = cost_per_simulated_second(length, args.duration, args.repeat, 0.0)
        print(f"    L = {length:6.0f} m, N = {elements:3d}: {1e3 * cost:7.3f} ms per simulated s "
              f"({1.0 / cost:7.0f}x real time; the fixed length {1e3 * fixed:.3f} ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
