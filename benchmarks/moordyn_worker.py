"""One timed run of ``moordyn_comparison.py`` in a fresh process: MoorDyn, or a TetherCage FMU
through fmpy, stepped from a Python loop by the sheave motion of the comparison.

    python benchmarks/moordyn_worker.py SPEC.json

SPEC (written by the comparison): ``kind`` ("moordyn" or "tethercage"), ``steps``, ``dt``
[s], the sheave's ``amplitude`` [m], ``frequency`` [Hz] and ``fade_in`` [s]; for MoorDyn
its ``input`` file, for TetherCage the ``fmu`` and its ``parameters`` (by name); ``out``:
where the result goes (JSON: ``loop``, the stepping loop's wall time [s]; ``static``, the
top tension [N] before the first step; ``tension``, the top tension [N] after every step;
``marks``, wall-clock times ``time.time()`` [s] of the run's phases: ``started`` (the
worker's first line), ``imported`` (the code's imports done), for TetherCage ``unpacked``
(modelDescription read, FMU extracted) and ``instantiated`` (fmi2Instantiate: the FMU's
code imported, its compiled kernels loaded) and ``ready`` (initial conditions computed));
then ``OUT.finished``: the wall-clock time the result was written (what follows is the
interpreter's exit).
Imports only what each code needs (MoorDyn: numpy and moordyn; TetherCage: numpy, fmpy),
so that a whole-process time is that code's start-up and run.
"""
from __future__ import annotations

import time

STARTED = time.time()

import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402


def sheave(spec: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times t_k = k·dt (k = 0 … steps) [s], the faded-in heave [m], its exact velocity [m/s]
    and acceleration [m/s²] there: h = A·r(t)·sin(ωt), r = ½(1 − cos(πt/T)) for t < T, else 1."""
    t = spec["dt"] * np.arange(spec["steps"] + 1)
    omega, rate, amplitude = 2.0 * math.pi * spec["frequency"], math.pi / spec["fade_in"], spec["amplitude"]
    fading = t < spec["fade_in"]
    r = np.where(fading, 0.5 * (1.0 - np.cos(rate * t)), 1.0)
    dr = np.where(fading, 0.5 * rate * np.sin(rate * t), 0.0)
    ddr = np.where(fading, 0.5 * rate ** 2 * np.cos(rate * t), 0.0)
    s, c = amplitude * np.sin(omega * t), amplitude * np.cos(omega * t)
    return t, r * s, dr * s + r * omega * c, ddr * s + 2.0 * dr * omega * c - r * omega ** 2 * s


def run_moordyn(spec: dict) -> dict:
    """MoorDyn: per step ``moordyn.Step`` with the coupled top point's position and velocity;
    the top tension is −F_z plus the top node's mass times the sheave's acceleration at the
    end of the step (MoorDyn leaves a coupled node's inertia to the host)."""
    import moordyn
    marks = {"imported": time.time()}
    system = moordyn.Create(spec["input"])
    moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
    origin = [0.0, 0.0, 0.0]
    if moordyn.Init(system, origin, origin) != moordyn.ERRCODE_SUCCESS:
        raise RuntimeError("MoorDyn's initialisation failed")
    static = -moordyn.Step(system, origin, origin, 0.0, 0.0)[2]
    top_mass = moordyn.GetPointM(moordyn.GetPoint(system, 1))[2][2]
    marks["ready"] = time.time()
    t, heave, velocity, acceleration = sheave(spec)
    positions = [[0.0, 0.0, z] for z in heave.tolist()]
    velocities = [[0.0, 0.0, v] for v in velocity.tolist()]
    steps, dt, times, step = spec["steps"], spec["dt"], t.tolist(), moordyn.Step
    force = [0.0] * steps
    start = time.perf_counter()
    for k in range(steps):
        force[k] = step(system, positions[k], velocities[k], times[k], dt)[2]
    loop = time.perf_counter() - start
    moordyn.Close(system)
    tension = -np.array(force) + top_mass * acceleration[1:]
    return {"loop": loop, "static": static, "tension": tension.tolist(), "marks": marks}


def run_tethercage(spec: dict) -> dict:
    """A TetherCage FMU through fmpy's FMU2Slave: per step one setReal of the sheave inputs
    (with ``ship.use_acceleration_input`` also the step's mean acceleration
    (V(t+H) − V(t))/H), doStep, getReal of ``tension.top``."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from harness.runs.fmi_slave import set_by_name
    marks = {"imported": time.time()}
    md = read_model_description(spec["fmu"])
    variables = {v.name: v for v in md.modelVariables}
    unzip = extract(spec["fmu"], unzipdir=str(Path(spec["out"]).with_suffix("")))   # in the comparison's folder
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="TetherCage")
    marks["unpacked"] = time.time()
    fmu.instantiate()
    marks["instantiated"] = time.time()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    set_by_name(fmu, variables, spec["parameters"])
    fmu.exitInitializationMode()
    vout = [variables["tension.top"].valueReference]
    static = fmu.getReal(vout)[0]
    marks["ready"] = time.time()
    steps, dt = spec["steps"], spec["dt"]
    t, heave, velocity, _ = sheave(spec)
    columns = {"ship.heave": heave[:-1], "ship.heave_velocity": velocity[:-1]}
    if spec["parameters"].get("ship.use_acceleration_input"):
        columns["ship.heave_acceleration"] = np.diff(velocity) / dt
    rows = np.column_stack(list(columns.values())).tolist()
    vin = [variables[n].valueReference for n in columns]
    set_real, do_step, get_real = fmu.setReal, fmu.doStep, fmu.getReal
    tension, times = [0.0] * steps, t.tolist()
    start = time.perf_counter()
    for k in range(steps):
        set_real(vin, rows[k])
        do_step(times[k], dt)
        tension[k] = get_real(vout)[0]
    loop = time.perf_counter() - start
    fmu.terminate()
    fmu.freeInstance()
    return {"loop": loop, "static": static, "tension": tension, "marks": marks}


def main(spec_file: str) -> int:
    spec = json.loads(Path(spec_file).read_text())
    result = (run_moordyn if spec["kind"] == "moordyn" else run_tethercage)(spec)
    result["marks"]["started"] = STARTED
    out = Path(spec["out"])
    out.write_text(json.dumps(result))
    out.with_suffix(".finished").write_text(repr(time.time()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1]))
