"""Coupled runs of Vessel.fmu + TetherCage.fmu: ``harness.run_coupled(...)`` (also what
``tethersim coupled`` does).

Example::

    import harness

    # the coupled default case (default ship + ROPOS at 1730 m, JONSWAP Hs 3 m, Tp 9 s,
    # Gauss-Seidel at 50 ms, 1 h) into results/coupled/
    result = harness.run_coupled()
    print(result.folder, result.summary["coupling"]["energy_residual_relative"])

    # a scenario file with changes, arrays only
    result = harness.run_coupled("workboat.toml", {"coupling.master": "iterative",
                                                   "run.duration": 120.0}, write=False)
    result["aframe.heave"], result["tension.top"], result.time   # SI, heave up
    result.run                                  # harness.runs.coupling.CoupledRun

Scenario keys and defaults: :mod:`harness.inputs.coupled_scenario` (``tethersim scenario
--coupled`` prints them).

The results folder, written atomically (:func:`harness.runs.results.atomic_folder`):

* ``timeseries.csv`` — at every communication point: the sheave (``aframe.heave``,
  ``_velocity``, ``_acceleration``: m, m/s, m/s², up, from equilibrium), ``tension.top``
  (N, the tether's pull on the sheave), ``cage.heave`` (m, up, from static equilibrium),
  the six vessel motions of G (``motion.surge``, ``sway``, ``heave`` in m, earth axes,
  z up, static sinkage included; ``motion.roll``, ``pitch``, ``yaw`` in rad, Z-Y-X Euler)
  and ``wave.elevation`` (m, up);
* ``summary.json`` — :func:`summary`: the coupling-error indicator
  (``coupling``: :meth:`harness.runs.coupling.CoupledRun.summary`, the interface energy seen
  from each side, their residual absolute [J] and relative to the throughput, the
  iterative master's iteration counts), wall time and real-time factor, and the
  statistics (mean, std, rms, min, max) of every time-series signal;
* ``scenario.toml`` (reloadable) and the figures (:func:`figures`).

FMUs: pythonfmu FMUs run in this interpreter; each runs its own bundled code, under
package names of its own (fmu_src/bundle.py), never the project's ``models``.
"""

from __future__ import annotations

import errno
import time as clock
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
from fmpy import read_model_description

from harness.runs import coupling
from harness.analyses import plots as plot
from harness.analyses.analysis import welch_spectrum
from harness.inputs.coupled_scenario import VESSEL, CoupledScenario, load_coupled_scenario
from harness.runs.fmu_runner import DEFAULT_FMU, DEFAULT_VESSEL_FMU
from harness.analyses.report import segment_duration
from harness.runs.results import write_run_folder
from harness.inputs.scenario import ScenarioError

MOTIONS = tuple(f"motion.{dof}" for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw"))
SIGNALS = (*coupling.SHEAVE, coupling.TENSION_OUT, "cage.heave", *MOTIONS, "wave.elevation")
"""The columns of ``timeseries.csv`` after time, in this order."""


@dataclass(frozen=True, eq=False)
class CoupledResult:
    """One coupled run: the scenario, the master's record, the time series by name
    (:data:`SIGNALS`) with their units, the summary and the folder (None: no files)."""

    scenario: CoupledScenario
    run: coupling.CoupledRun
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    summary: dict
    folder: Path | None

    @property
    def time(self) -> np.ndarray:
        """Time [s] of every communication point."""
        return self.run.time

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]


def time_series(run: coupling.CoupledRun) -> dict[str, np.ndarray]:
    """The :data:`SIGNALS` of a run, (n+1,) each, by FMU variable name."""
    columns = {**dict(zip(coupling.SHEAVE, run.sheave.T)), coupling.TENSION_OUT: run.tension,
               "cage.heave": run.cage_heave, **run.vessel_outputs}
    return {name: columns[name] for name in SIGNALS}


def _statistics(x: np.ndarray) -> dict[str, float]:
    return {"mean": float(np.mean(x)), "std": float(np.std(x)), "rms": float(np.sqrt(np.mean(x ** 2))),
            "min": float(np.min(x)), "max": float(np.max(x))}


def summary(scenario: CoupledScenario, run: coupling.CoupledRun, signals: Mapping[str, np.ndarray],
            simulation_wall_time: float, wall_time: float, fmus: Mapping[str, Path],
            files: list[str]) -> dict:
    """The content of ``summary.json``: the scenario echo, the coupling-error indicator
    (``coupling``), run figures (``simulation_wall_time_s``: the master call, loading the
    FMUs included; ``real_time_factor``: simulated over that; ``fmu_setup_wall_time_s`` and
    ``loop_wall_time_s``: its two parts, loading and initialising the FMUs and the
    communication steps; ``loop_real_time_factor``: simulated over the loop) and signal
    statistics."""
    simulated = float(run.time[-1] - run.time[0])
    return {
        "scenario": scenario.nested(),
        "scenario_file": str(scenario.source) if scenario.source else None,
        "fmus": {name: str(path) for name, path in fmus.items()},
        "simulated_time_s": simulated,
        "steps": len(run.time) - 1,
        "simulation_wall_time_s": simulation_wall_time,
        "real_time_factor": simulated / simulation_wall_time,
        "fmu_setup_wall_time_s": run.setup_seconds,
        "loop_wall_time_s": run.loop_seconds,
        "loop_real_time_factor": simulated / run.loop_seconds if run.loop_seconds > 0 else None,
        "wall_time_s": wall_time,
        "coupling": run.summary(),
        "statistics": {name: _statistics(x) for name, x in signals.items()},
        "files": files,
    }


def figures(run: coupling.CoupledRun, signals: Mapping[str, np.ndarray], folder: Path) -> list[Path]:
    """The coupled run's figures into ``folder``: vessel motions and sheave heave, top
    tension and cage heave, their spectra (when the run has 8 samples a segment), and the
    interface energies."""
    duration = float(run.time[-1] - run.time[0])
    paths = [plot.coupled_motions(run.time, signals, folder / "motions.png"),
             plot.coupled_tension(run.time, signals, folder / "tension.png")]
    segment = segment_duration(duration)
    if segment >= 8 * run.dt:
        spectra = {name: welch_spectrum(signals[name], run.dt, segment_duration=segment)
                   for name in ("aframe.heave", "tension.top")}
        paths.append(plot.coupled_spectra(spectra, folder / "spectra.png"))
    vessel, tether, _ = coupling.step_energies(run)
    paths.append(plot.interface_energy(run.time, vessel, tether, folder / "interface_energy.png"))
    return paths


def _variables(fmu: Path) -> dict:
    if not fmu.is_file():
        raise FileNotFoundError(errno.ENOENT, "FMU not found (build it with './build.sh fmus')", str(fmu))
    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


def _check_fmus(scenario: CoupledScenario, vessel_fmu: Path, tether_fmu: Path) -> dict[str, str]:
    """Units of :data:`SIGNALS`; ScenarioError for a parameter the FMU does not have."""
    found = {"vessel": _variables(vessel_fmu), "tether": _variables(tether_fmu)}
    for side, parameters, prefix in (("vessel", scenario.vessel_parameters, VESSEL),
                                     ("tether", scenario.tether_parameters, "")):
        for name in parameters:
            if getattr(found[side].get(name), "causality", None) != "parameter":
                fmu = vessel_fmu if side == "vessel" else tether_fmu
                raise ScenarioError(scenario.label, prefix + name, f"not a parameter of {fmu}")
    variables = {**found["tether"], **found["vessel"]}
    return {name: variables[name].unit or "" for name in SIGNALS}


def run_coupled(scenario: CoupledScenario | str | Path | None = None,
                overrides: Mapping[str, object] | None = None,
                output: str | Path | None = None, *, vessel_fmu: str | Path = DEFAULT_VESSEL_FMU,
                tether_fmu: str | Path = DEFAULT_FMU, plots: bool = True, write: bool = True,
                progress: bool | None = None) -> CoupledResult:
    """Run a coupled scenario with its master (harness.runs.coupling.MASTERS) and write its
    results folder (module docstring).

    scenario: a :class:`CoupledScenario`, a TOML file or None (the coupled default case);
    overrides: typed values by dotted key, e.g. ``{"coupling.master": "jacobi"}``;
    output: the results folder (default ``run.output/run.name``), replaced atomically;
    plots: write the PNG figures; write: False for no files at all; progress: tqdm bar
    (None: if stderr is a terminal).  Raises ScenarioError for a bad scenario, FmuError
    when an FMI call fails, FileNotFoundError for a missing FMU.
    """
    started = clock.perf_counter()
    if not isinstance(scenario, CoupledScenario):
        scenario = load_coupled_scenario(scenario, values=overrides)
    elif overrides:
        scenario = scenario.with_values(overrides)
    vessel_fmu, tether_fmu = Path(vessel_fmu).resolve(), Path(tether_fmu).resolve()
    units = _check_fmus(scenario, vessel_fmu, tether_fmu)
    master = coupling.MASTERS[scenario.master]
    began = clock.perf_counter()
    run = master(vessel_fmu, tether_fmu, scenario.duration, scenario.step, scenario.vessel_parameters,
                 scenario.tether_parameters, **scenario.master_options, progress=progress)
    simulation_wall_time = clock.perf_counter() - began
    signals = time_series(run)
    fmus = {"vessel": vessel_fmu, "tether": tether_fmu}
    if not write:
        content = summary(scenario, run, signals, simulation_wall_time, clock.perf_counter() - started, fmus, [])
        return CoupledResult(scenario, run, signals, units, content, None)
    folder = Path(output) if output is not None else scenario.output_folder
    content = write_run_folder(
        folder, run.time, signals, units, scenario.to_toml(),
        lambda staging: figures(run, signals, staging) if plots else [],
        lambda files: summary(scenario, run, signals, simulation_wall_time, clock.perf_counter() - started, fmus,
                              files))
    return CoupledResult(scenario, run, signals, units, content, folder)
