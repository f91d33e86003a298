"""What the FMI-boundary benchmarks share: the sheave wave they drive FMUs with, FMUs held
loaded in fmpy and timed in its two host loops, and a trivial pythonfmu FMU for scale.

Used by ``fmpy_overhead.py``, ``fmi_boundary.py`` and ``moordyn_comparison.py`` (run as
scripts from the project root or anywhere: they put the project root and this folder on
``sys.path``). Units SI, heave positive up, 10 ms communication steps (``DT``).

    wave(steps)                  the regular sheave heave and its exact velocity
    model_alone(heave, velocity) TetherCageModel.run over them, timed
    Subject(label, fmu, inputs)  one FMU loaded once; fresh initialised instances timed in a
                                 bare set/doStep/get loop (``bare``) or under simulate_fmu
    build_trivial(folder)        one Real input, one Real output, do_step copies (plain pythonfmu)
    with_entry_library(fmu)      the trivial FMU made runnable in a host without Python, as the
                                 project's FMUs are (status shim + the build's interpreter)
    fmu_argument("LABEL=PATH")   the ``--fmu`` option of the scripts
"""
from __future__ import annotations

import contextlib
import gc
import itertools
import math
import os
import shutil
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from harness.runs.fmi_slave import set_by_name  # noqa: E402
from models.tether.tether_model import TetherCageModel  # noqa: E402

DT = 0.01
"""Communication step [s]."""
WAVE_PERIOD = 1.0 / 0.15
"""Period of the regular sheave heave [s] (0.15 Hz)."""
WAVE_AMPLITUDE = 1.0
"""Its amplitude [m]."""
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

# the slave's per-step methods as no-ops (instance attributes shadow the class's)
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


def with_entry_library(fmu: Path) -> Path:
    """``fmu`` (a plain pythonfmu FMU, rewritten in place) with the project's entry library
    in front of pythonfmu's (``fmu_src.status_shim``) and the files it starts a Python
    runtime from in a host without one, as ``fmu_src.build`` gives the project's FMUs: this
    interpreter as ``resources/python_interpreter.txt``, the probe, an empty requirements list."""
    from fmu_src.build import INTERPRETER_FILE, PROBE_FILE
    from fmu_src.status_shim import install_status_shim
    with zipfile.ZipFile(fmu, "a") as archive:
        archive.writestr(f"resources/{INTERPRETER_FILE}", f"{sys.executable}\n")
        archive.write(ROOT / "fmu_src" / PROBE_FILE, f"resources/{PROBE_FILE}")
        archive.writestr("resources/requirements.txt", "")
    install_status_shim(fmu, read_model_description(str(fmu)).coSimulation.modelIdentifier)
    return fmu


def wave(steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times [s] of ``steps`` + 1 communication points from 0, the sheave heave
    ``WAVE_AMPLITUDE·sin(ωt)`` [m] and its exact velocity [m/s] there."""
    t = DT * np.arange(steps + 1)
    omega = 2.0 * math.pi / WAVE_PERIOD
    return t, WAVE_AMPLITUDE * np.sin(omega * t), WAVE_AMPLITUDE * omega * np.cos(omega * t)


def model_alone(heave: np.ndarray, velocity: np.ndarray) -> tuple[float, float]:
    """(wall, thread CPU) time per step [s] of ``TetherCageModel.run`` (ROPOS defaults, the
    compiled loop) over the sheave samples ``heave`` [m], ``velocity`` [m/s] at 10 ms."""
    model = TetherCageModel()
    start, cpu = time.perf_counter(), time.thread_time()
    model.run(DT, heave, velocity)
    return (time.perf_counter() - start) / heave.size, (time.thread_time() - cpu) / heave.size


class Subject:
    """One FMU, extracted and loaded once; ``fresh()`` gives an initialised instance.

    ``inputs``: input name → its value at every communication point of ``time_grid``
    (set before each step in the bare loop; an input signal of ``simulate_fmu``, which
    interpolates it); ``parameters``: name → value, set in initialisation mode;
    ``no_ops``: the slave's per-step methods replaced by no-ops (:data:`NO_OPS`).
    """

    def __init__(self, label: str, path: Path, inputs: dict[str, np.ndarray], time_grid: np.ndarray,
                 no_ops: bool = False, parameters: dict | None = None):
        self.label = label
        self.no_ops = no_ops
        self.parameters = parameters or {}
        self.md = read_model_description(str(path))
        self.unzip = extract(str(path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.in_names = list(inputs)
        self.vin = [self.variables[n].valueReference for n in self.in_names]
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
        set_by_name(fmu, self.variables, self.parameters)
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
        """(wall, thread CPU) time per step [s] of ``steps`` of setReal of the inputs,
        doStep, getReal of every Real output, on a fresh instance."""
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
        """(wall, thread CPU) time per step [s] of ``simulate_fmu`` over ``steps`` steps on a
        fresh instance: the inputs as input signals, output interval = step (fmpy records
        every output, Real, Integer and Boolean)."""
        fmu = self.fresh()
        start, cpu = time.perf_counter(), time.thread_time()
        with contextlib.redirect_stdout(QUIET):  # fmpy's notes on inputs without a signal
            result = simulate_fmu(self.unzip, model_description=self.md, fmu_instance=fmu, initialize=False,
                                  terminate=False, start_time=0.0, stop_time=steps * DT, step_size=DT,
                                  output_interval=DT, input=self.signal)
        wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
        if len(result) != steps + 1:
            raise RuntimeError(f"{self.label}: simulate_fmu made {len(result) - 1} steps, expected {steps}")
        self.release()
        return wall / steps, cpu / steps

    def close(self) -> None:
        self.release()
        shutil.rmtree(self.unzip, ignore_errors=True)


def fmu_argument(text: str) -> tuple[str, Path]:
    """``[LABEL=]PATH`` → (label, path); the label defaults to the FMU's folder name for a
    ``TetherCage.fmu``, else the file's stem."""
    label, sep, path = text.partition("=")
    if not sep:
        path = label
        label = Path(path).parent.name if Path(path).name == "TetherCage.fmu" else Path(path).stem
    return label, Path(path)


def per_step_line(tag: str, what: str, per_step: tuple[float, float], width: int = 60) -> str:
    """One printed line: µs per step and real-time factor of a (wall, CPU) time per step [s]."""
    wall, cpu = per_step
    return (f"{tag} {what:<{width}s} {1e6 * wall:8.2f} us/step {DT / wall:7.0f}x real time"
            f"   (cpu {1e6 * cpu:6.2f} us/step)")


def best_of(jobs: dict, repeat: int, key=None) -> dict:
    """Each job (a function giving a tuple of times) run ``repeat`` times in interleaved
    rounds; the element-wise least of each job's results, or with ``key`` (a function of
    a result) the whole result whose ``key`` is least."""
    best = {name: None for name in jobs}
    for _ in range(repeat):
        for name, job in jobs.items():
            result, kept = job(), best[name]
            if kept is None or (key is not None and key(result) < key(kept)):
                best[name] = result
            elif key is None:
                best[name] = tuple(min(b, x) for b, x in zip(kept, result))
    return best

