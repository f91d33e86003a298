"""TetherCage.fmu's own per-step overhead under fmpy, against a trivial pythonfmu FMU (issue 14).

ROPOS defaults, 10 ms steps, a regular 0.15 Hz sheave wave (1 m amplitude: heave and its
exact velocity as the two input columns ``ship.heave``, ``ship.heave_velocity``). Timed,
in this one process (pythonfmu runs the slaves in the host's interpreter), in interleaved
rounds, best of ``--repeat``, per communication step:

(a) the model alone: ``TetherCageModel.run`` (the compiled loop) over the same samples;
(b) each TetherCage FMU in a bare loop: ``FMU2Slave.setReal`` of the two inputs,
    ``doStep``, ``getReal`` of all Real outputs;
(c) each TetherCage FMU under ``fmpy.simulate_fmu`` with the wave as input signal
    (output interval = step: fmpy records every output, Real, Integer and Boolean);
(d), (e) the same two host loops over a trivial pythonfmu FMU (one Real input, one Real
    output, ``do_step`` copies; built here with plain pythonfmu ``FmuBuilder`` in a
    temporary folder), its input the wave's heave.

Instantiation and initialisation are outside the timings (a fresh, initialised instance
for every timed run, handed to ``simulate_fmu`` as ``fmu_instance`` with
``initialize=False``). The FMU's own overhead per step = (b) − (a) resp. (c) − (a); the
ratio printed is that overhead over the trivial FMU's whole per-step time in the same
host loop, (d) resp. (e) (goal of issue 14: ≤ 1.5). Wall time is the measure; the
thread's CPU time is printed beside it (on a shared machine it is the steadier of the two).

``--floor`` adds (f): each TetherCage FMU with its slave's per-step methods (``do_step``,
``set_real``, ``get_real``/``_integer``/``_boolean``) replaced by no-ops on the instance:
what the FMI calls of this interface cost the host and pythonfmu with nothing behind
them, the least the ratio can be.

    .venv/bin/python benchmarks/fmpy_overhead.py [--fmu [LABEL=]PATH ...] [--duration 20]
                                                 [--repeat 9] [--floor] [--profile]

Give ``--fmu`` several times to compare FMUs (e.g. a build of older code) in one sitting;
default ``build/fmu/TetherCage.fmu``. ``--profile`` adds a cProfile of each TetherCage
FMU's bare loop and simulate_fmu run (where the microseconds go).
"""
from __future__ import annotations

import argparse
import contextlib
import cProfile
import gc
import io
import itertools
import math
import os
import pstats
import re
import shutil
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from models.tether.tether_model import TetherCageModel  # noqa: E402

DT = 0.01
WAVE_PERIOD = 1.0 / 0.15
WAVE_AMPLITUDE = 1.0
QUIET = open(os.devnull, "w")
_NAMES = itertools.count()

TRIVIAL_SOURCE = textwrap.dedent('''\
    from pythonfmu import Fmi2Causality, Fmi2Slave, Real


    class Trivial(Fmi2Slave):
        """One Real input, one Real output; do_step copies the input to the output."""

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.u = 0.0
            self.y = 0.0
            self.register_variable(Real("u", causality=Fmi2Causality.input))
            self.register_variable(Real("y", causality=Fmi2Causality.output))

        def do_step(self, current_time, step_size):
            self.y = self.u
            return True
    ''')

# (f): the slave's per-step methods as no-ops (instance attributes shadow the class's)
NO_OPS = {
    "do_step": lambda current_time, step_size: True,
    "set_real": lambda vrs, values: None,
    "get_real": lambda vrs: [0.0] * len(vrs),
    "get_integer": lambda vrs: [0] * len(vrs),
    "get_boolean": lambda vrs: [False] * len(vrs),
}


def build_trivial(folder: Path) -> Path:
    """The trivial pythonfmu FMU, built with plain pythonfmu into ``folder``."""
    from pythonfmu.builder import FmuBuilder
    script = folder / "Trivial.py"
    script.write_text(TRIVIAL_SOURCE)
    return Path(FmuBuilder.build_FMU(script, dest=folder))


def wave(steps: int):
    t = DT * np.arange(steps + 1)
    omega = 2.0 * math.pi / WAVE_PERIOD
    return t, WAVE_AMPLITUDE * np.sin(omega * t), WAVE_AMPLITUDE * omega * np.cos(omega * t)


class Subject:
    """One FMU, extracted and loaded once; ``fresh()`` gives an initialised instance."""

    def __init__(self, label: str, path: Path, inputs: dict[str, np.ndarray], time_grid: np.ndarray,
                 no_ops: bool = False):
        self.label = label
        self.no_ops = no_ops
        self.md = read_model_description(str(path))
        self.unzip = extract(str(path))
        by_name = {v.name: v for v in self.md.modelVariables}
        self.in_names = list(inputs)
        self.vin = [by_name[n].valueReference for n in self.in_names]
        self.vout = [v.valueReference for v in self.md.modelVariables
                     if v.causality == "output" and v.type == "Real"]
        self.rows = np.column_stack([inputs[n] for n in self.in_names]).tolist()
        self.signal = np.array(list(zip(time_grid, *(inputs[n] for n in self.in_names))),
                               dtype=[("time", float)] + [(n, float) for n in self.in_names])
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=label)
        self.live = False

    def fresh(self) -> FMU2Slave:
        self.release()
        fmu = self.fmu
        fmu.instanceName = f"bench{next(_NAMES)}"
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal(self.vin, self.rows[0])
        fmu.exitInitializationMode()
        self.live = True
        if self.no_ops:
            slave, = [o for o in gc.get_objects() if callable(getattr(type(o), "do_step", None))
                      and getattr(o, "__dict__", {}).get("instance_name") == fmu.instanceName]
            vars(slave).update(NO_OPS)
        return fmu

    def release(self) -> None:
        # the instance only: the library stays loaded (unloading pythonfmu's is not safe)
        if self.live:
            self.fmu.terminate()
            self.fmu.fmi2FreeInstance(self.fmu.component)
            self.live = False

    def bare(self, steps: int) -> tuple[float, float]:
        fmu = self.fresh()
        vin, vout, rows = self.vin, self.vout, self.rows
        set_real, do_step, get_real = fmu.setReal, fmu.doStep, fmu.getReal
        start, cpu = time.perf_counter(), time.thread_time()
        for k in range(steps):
            set_real(vin, rows[k])
            do_step(k * DT, DT)
            get_real(vout)
        wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
        self.release()
        return wall / steps, cpu / steps

    def simulate(self, steps: int) -> tuple[float, float]:
        fmu = self.fresh()
        start, cpu = time.perf_counter(), time.thread_time()
        with contextlib.redirect_stdout(QUIET):  # fmpy's note that ship.heave_acceleration has no signal
            result = simulate_fmu(self.unzip, model_description=self.md, fmu_instance=fmu, initialize=False,
                                  terminate=False, start_time=0.0, stop_time=steps * DT, step_size=DT,
                                  output_interval=DT, input=self.signal)
        wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
        if len(result) != steps + 1:
            raise RuntimeError(f"{self.label}: simulate_fmu made {len(result) - 1} steps, expected {steps}")
        self.release()
        return wall / steps, cpu / steps


def model_alone(heave, velocity) -> tuple[float, float]:
    model = TetherCageModel()
    start, cpu = time.perf_counter(), time.thread_time()
    model.run(DT, heave, velocity)
    return (time.perf_counter() - start) / heave.size, (time.thread_time() - cpu) / heave.size


def profile(subject: Subject, steps: int, lines: int) -> str:
    out = []
    for kind in ("bare", "simulate"):
        profiler = cProfile.Profile()
        profiler.enable()
        getattr(subject, kind)(steps)
        profiler.disable()
        buf = io.StringIO()
        pstats.Stats(profiler, stream=buf).sort_stats("tottime").print_stats(lines)
        text = re.sub(r"/\S*/resources/", "<fmu>/", buf.getvalue())
        text = text.replace(str(ROOT / ".venv"), "<venv>")
        out.append(f"--- cProfile, {subject.label}, {kind} ({steps} steps; profiler overhead included)\n"
                   + "\n".join(l for l in text.splitlines() if l.strip()))
    return "\n".join(out)


def fmu_argument(text: str) -> tuple[str, Path]:
    label, sep, path = text.partition("=")
    if not sep:
        path = label
        label = Path(path).parent.name if Path(path).name == "TetherCage.fmu" else Path(path).stem
    return label, Path(path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", action="append", type=fmu_argument,
                        help="[LABEL=]PATH of a TetherCage FMU (repeatable; default build/fmu/TetherCage.fmu)")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated s per timed run")
    parser.add_argument("--repeat", type=int, default=9, help="timed runs of each (best taken)")
    parser.add_argument("--floor", action="store_true", help="also time (f), the FMUs with no-op slave methods")
    parser.add_argument("--profile", action="store_true", help="also print a cProfile of each TetherCage FMU")
    args = parser.parse_args()
    fmus = args.fmu or [fmu_argument(str(ROOT / "build" / "fmu" / "TetherCage.fmu"))]
    steps = int(round(args.duration / DT))
    t, heave, velocity = wave(steps)
    sheave = {"ship.heave": heave, "ship.heave_velocity": velocity}

    tmp = Path(tempfile.mkdtemp(prefix="fmpy_overhead_"))
    try:
        trivial = Subject("trivial", build_trivial(tmp), {"u": heave}, t)
        cages = [Subject(label, path, sheave, t) for label, path in fmus]
        floors = [Subject(label, path, sheave, t, no_ops=True) for label, path in fmus] if args.floor else []
        subjects = [*cages, *floors, trivial]
        # warm-up (JIT cache load, first calls), then interleaved rounds
        model_alone(heave[:100], velocity[:100])
        for s in subjects:
            s.bare(100)
            s.simulate(100)
        jobs = {"model": lambda: model_alone(heave[:steps], velocity[:steps])}
        for s in subjects:
            jobs[(s, "bare")] = (lambda s=s: s.bare(steps))
            jobs[(s, "simulate")] = (lambda s=s: s.simulate(steps))
        best = {key: [math.inf, math.inf] for key in jobs}
        for _ in range(args.repeat):
            for key, job in jobs.items():
                best[key] = [min(b, x) for b, x in zip(best[key], job())]

        def line(tag, what, per_step):
            wall, cpu = per_step
            print(f"{tag} {what:<48s} {1e6 * wall:8.2f} us/step {DT / wall:7.0f}x real time"
                  f"   (cpu {1e6 * cpu:6.2f} us/step)")

        print(f"ROPOS defaults, 10 ms steps, 0.15 Hz regular wave {WAVE_AMPLITUDE:g} m, {args.duration:g} s "
              f"({steps} steps) per run, best of {args.repeat}, interleaved rounds")
        model = best["model"]
        line("(a)", "model alone (TetherCageModel.run)", model)
        for s in cages:
            line("(b)", f"TetherCage [{s.label}] bare set/doStep/get", best[(s, "bare")])
            line("(c)", f"TetherCage [{s.label}] simulate_fmu", best[(s, "simulate")])
        line("(d)", "trivial FMU bare set/doStep/get", best[(trivial, "bare")])
        line("(e)", "trivial FMU simulate_fmu", best[(trivial, "simulate")])
        for s in floors:
            line("(f)", f"TetherCage [{s.label}] no-op slave, bare loop", best[(s, "bare")])
            line("(f)", f"TetherCage [{s.label}] no-op slave, simulate_fmu", best[(s, "simulate")])
        print("overhead = TetherCage per step - model alone; ratio = overhead / trivial FMU per step (goal <= 1.5)")
        for s in cages:
            for kind, tag in (("bare", "bare loop   "), ("simulate", "simulate_fmu")):
                figures = []
                for clock, name in ((0, "wall"), (1, "cpu")):
                    overhead = best[(s, kind)][clock] - model[clock]
                    reference = best[(trivial, kind)][clock]
                    figures.append(f"{name}: overhead {1e6 * overhead:6.2f} / trivial {1e6 * reference:6.2f} "
                                   f"us = ratio {overhead / reference:4.2f}")
                print(f"    [{s.label}] {tag}  " + ";  ".join(figures))
        for s in floors:
            for kind, tag in (("bare", "bare loop   "), ("simulate", "simulate_fmu")):
                print(f"    [{s.label}] {tag}  floor (f)/trivial: wall "
                      f"{best[(s, kind)][0] / best[(trivial, kind)][0]:4.2f}, cpu "
                      f"{best[(s, kind)][1] / best[(trivial, kind)][1]:4.2f}")
        if args.profile:
            for s in cages:
                print(profile(s, min(steps, 3000), 22))
        for s in subjects:
            s.release()
            shutil.rmtree(s.unzip, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
