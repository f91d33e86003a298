"""Coupled Vessel.fmu + TetherCage.fmu runs in a fresh host process (issue 5):
``python coupling_driver.py SCENARIO SPEC.json``; prints one ``RESULT {json}`` line and
writes arrays to ``spec["out"]`` (.npz).

Scenarios: ``harness`` (harness.runs.coupling masters, each of ``spec["masters"]``),
``failure`` (each master with ``spec``'s parameters, expected to fail: its FmuError),
``libcosim`` (build/fmu/OspSystemStructure.xml in libcosimpy: portable_driver.py's),
``fmpy_ssp`` (fmpy on the .ssp). Only ``harness.runs.coupling`` of the project is imported (it imports fmpy only),
so the FMUs run their bundled ``models``.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from harness.runs import coupling  # noqa: E402
from portable_driver import scenario_libcosim  # noqa: E402,F401  (libcosim: no project code needed)


def scenario_harness(spec):
    out, result = {}, {}
    for key in spec["masters"]:
        master, _, variant = key.partition(":")
        kwargs = {"tether_input": variant} if variant else {}
        kwargs.update(spec.get("master_kwargs", {}).get(key, {}))
        start = time.perf_counter()
        run = coupling.MASTERS[master](spec["vessel"], spec["tether"], spec["duration"], spec["dt"],
                                       spec.get("vessel_params"), spec.get("tether_params"), **kwargs)
        summary = run.summary()
        summary["wall"] = time.perf_counter() - start
        result[key] = summary
        out[f"{key}.sheave"], out[f"{key}.tension"] = run.sheave, run.tension
        out[f"{key}.tension_input"], out[f"{key}.cage_heave"] = run.tension_input, run.cage_heave
        if run.iterations is not None:
            out[f"{key}.iterations"], out[f"{key}.residual"] = run.iterations, run.residual
    np.savez(spec["out"], **out)
    return result


def scenario_fmpy_ssp(spec):
    """fmpy.simulate_fmu on the .ssp, then fmpy.ssp.simulation.simulate_ssp (calm water,
    the SSD's defaults); report what each did."""
    import fmpy
    result = {}
    try:
        fmpy.simulate_fmu(spec["ssp"], stop_time=spec["duration"], output_interval=spec["dt"])
        result["simulate_fmu"] = "ran"
    except Exception as err:
        result["simulate_fmu"] = f"{type(err).__name__}: {err}"[:300]
    try:
        from fmpy.ssp.simulation import simulate_ssp
        rows = simulate_ssp(spec["ssp"], stop_time=spec["duration"], step_size=spec["dt"])
        result["simulate_ssp"] = "ran"
        result["simulate_ssp_final"] = {name: float(rows[name][-1]) for name in rows.dtype.names}
    except Exception as err:
        result["simulate_ssp"] = f"{type(err).__name__}: {err}"[:300]
    return result


def scenario_failure(spec):
    """Each master of ``spec["masters"]`` with parameters an FMU rejects: the FmuError's
    message, per master (and that the host went on to the next)."""
    from harness.runs.fmu_runner import FmuError
    result = {}
    for master in spec["masters"]:
        try:
            coupling.MASTERS[master](spec["vessel"], spec["tether"], 1.0, spec["dt"], spec.get("vessel_params"),
                                     spec.get("tether_params"))
            result[master] = "no error"
        except FmuError as err:
            result[master] = str(err)
    return result


def main() -> int:
    name, spec_path = sys.argv[1], sys.argv[2]
    spec = json.loads(Path(spec_path).read_text())
    result = globals()[f"scenario_{name}"](spec)
    print("RESULT " + json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
