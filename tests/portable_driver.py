"""Our FMUs as a user's own script runs them, outside this project: ``python
portable_driver.py SCENARIO SPEC.json`` prints one ``RESULT {json}`` line and writes
arrays to ``spec["out"]`` (.npz).

Imports only fmpy, NumPy and (scenario ``libcosim``) libcosimpy, so it runs in the clean
virtualenv the portability tests build (fmpy + the FMUs' requirements.txt, no project
install, no checkout on ``sys.path``) as well as in the project's.

Scenarios:
  ``alone``    the FMUs of ``spec["fmus"]`` loaded together, each run alone, unloaded
  ``coupled``  Vessel + TetherCage in one process, the harness's Gauss–Seidel master with
               the sheave's end-of-step state (harness.runs.coupling, tether_input="end"),
               instantiated in the order ``spec["order"]``
  ``libcosim`` libcosim runs the OspSystemStructure.xml ``spec["config"]``
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

SHEAVE = ("aframe.heave", "aframe.heave_velocity", "aframe.heave_acceleration")
TETHER_IN = ("ship.heave", "ship.heave_velocity", "ship.heave_acceleration")
TENSION_OUT, TENSION_IN = "tension.top", "aframe.tether_tension"


class Instance:
    """One FMU instance with variables by name; its log kept."""

    def __init__(self, fmu: str, name: str):
        self.md = read_model_description(fmu)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log: list[str] = []
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(fmu),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(loggingOn=True, callbacks=None)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()

    def vr(self, names) -> list[int]:
        return [self.vars[n].valueReference for n in names]

    def set(self, values: dict) -> None:
        for name, value in values.items():
            kind = self.vars[name].type
            {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
             "Boolean": self.fmu.setBoolean}[kind](self.vr([name]), [value])

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def bundle_modules() -> list[str]:
    """Top-level packages of the FMUs' code now imported (fmu_src/bundle.py names)."""
    return sorted({m.split(".")[0] for m in sys.modules if m.startswith("tethersim_")})


def scenario_alone(spec):
    """Every FMU of ``spec["fmus"]`` instantiated in that order and alive together, each
    given the values of ``spec["start"]`` (a dict per FMU, optional) in initialisation mode,
    stepped ``spec["duration"]`` [s] at its default step (inputs held at those values),
    then all freed: the final Real outputs of each, in order."""
    made = [Instance(fmu, f"instance{i}") for i, fmu in enumerate(spec["fmus"])]
    finals = []
    for inst, values in zip(made, spec.get("start", [{}] * len(made))):
        inst.set(values)
        inst.fmu.exitInitializationMode()
        dt = float(inst.md.defaultExperiment.stepSize)
        outputs = [v.name for v in inst.md.modelVariables if v.causality == "output" and v.type == "Real"]
        for k in range(int(round(spec["duration"] / dt))):
            inst.fmu.doStep(k * dt, dt)
        finals.append(dict(zip(outputs, inst.fmu.getReal(inst.vr(outputs)))))
    for inst in made:
        inst.close()
    return {"finals": finals, "bundles": bundle_modules()}


def scenario_coupled(spec):
    """harness.runs.coupling's Gauss–Seidel master, vessel first, tether_input="end": the same
    FMI calls in the same order (tether initialised first, the vessel under its static
    tension)."""
    made = {}
    for name in spec["order"]:
        made[name] = Instance(spec[name], name)
    vessel, tether = made["vessel"], made["tether"]
    tether.set({**spec.get("tether_params", {}), "ship.use_acceleration_input": True})
    tether.set(dict(zip(TETHER_IN, (0.0, 0.0, 0.0))))
    tether.fmu.exitInitializationMode()
    t_out = tether.vr([TENSION_OUT])
    static = float(tether.fmu.getReal(t_out)[0])
    vessel.set({**spec.get("vessel_params", {}), TENSION_IN: static})
    vessel.fmu.exitInitializationMode()
    v_out, v_in, t_in = vessel.vr(SHEAVE), vessel.vr([TENSION_IN]), tether.vr(TETHER_IN)
    dt = spec["dt"]
    n = int(round(spec["duration"] / dt))
    tension = np.empty(n + 1)
    tension[0] = static
    for k in range(n):
        vessel.fmu.setReal(v_in, [tension[k]])
        vessel.fmu.doStep(k * dt, dt)
        tether.fmu.setReal(t_in, vessel.fmu.getReal(v_out))
        tether.fmu.doStep(k * dt, dt)
        tension[k + 1] = tether.fmu.getReal(t_out)[0]
    for inst in made.values():
        inst.close()
    np.savez(spec["out"], tension=tension)
    return {"bundles": bundle_modules(), "static": static}


def scenario_libcosim(spec):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    def refs(fmu):
        return {v.name: (v.valueReference, v.type) for v in read_model_description(fmu).modelVariables}

    start = time.perf_counter()
    execution = CosimExecution.from_osp_config_file(spec["config"])
    vessel = execution.slave_index_from_instance_name("vessel")
    tether = execution.slave_index_from_instance_name("tether")
    vrefs, trefs = refs(spec["vessel"]), refs(spec["tether"])
    for name, value in spec.get("vessel_params", {}).items():
        vr, kind = vrefs[name]
        {"Real": execution.real_initial_value, "Integer": execution.integer_initial_value,
         "Boolean": execution.boolean_initial_value}[kind](vessel, vr, value)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    v_out = [vrefs[n][0] for n in SHEAVE + (TENSION_IN,)]
    t_out = [trefs[n][0] for n in (TENSION_OUT, "cage.heave")]
    n = int(round(spec["duration"] / spec["dt"]))
    sheave, tension_in = np.empty((n + 1, 3)), np.full(n, np.nan)
    tension, cage = np.empty(n + 1), np.empty(n + 1)
    sheave[0], tension[0], cage[0] = np.nan, np.nan, np.nan
    for k in range(1, n + 1):
        # the first step() also initialises; the last-value observer has nothing before it,
        # so row 0 (t = 0) stays NaN
        if not execution.step():
            raise RuntimeError(f"libcosim step {k} failed")
        values = observer.last_real_values(vessel, v_out)
        sheave[k], tension_in[k - 1] = values[:3], values[3]
        tension[k], cage[k] = observer.last_real_values(tether, t_out)
    status = execution.status()
    np.savez(spec["out"], sheave=sheave, tension=tension, tension_input=tension_in, cage_heave=cage)
    return {"steps": n, "wall": time.perf_counter() - start, "time": status.current_time * 1e-9,
            "bundles": bundle_modules()}


def main(namespace: dict | None = None) -> int:
    """Run scenario argv[1] with spec argv[2]; ``namespace``: where the ``scenario_*``
    functions are (default this module's; tests/coupling_driver.py passes its own)."""
    name, spec_path = sys.argv[1], sys.argv[2]
    spec = json.loads(Path(spec_path).read_text())
    result = (namespace or globals())[f"scenario_{name}"](spec)
    print("RESULT " + json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
