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
  statistics (mean, std, rms, min, max) of every time-series signal over the analysis
  window after the sea's fade-in (``sea.ramp``, as a tether run's);
* ``scenario.toml`` (reloadable) and the figures (:func:`figures`).

With a ``[winch]`` section (Vessel → Winch → TetherCage → Vessel, harness.runs.coupling's
``winch``; Winch.fmu ``build/fmu/Winch.fmu``): ``timeseries.csv`` adds
:data:`WINCH_SIGNALS` — ``winch.payout`` (m, + pays out, 0 at the start),
``winch.payout_rate`` (m/s), ``winch.power`` (W, + drawn from the grid, − regenerated),
``winch.energy`` (J, net drawn since the start), ``winch.saturated`` (0/1: a drive limit
active), ``tether.deployed_length`` (m, unstretched) and ``cage.depth`` (m, down from the
sheave); ``summary.json`` a ``winch``
section (:func:`winch_summary`: those of ``tethersim run`` with a winch — pay-out and
deployed length ranges, largest rope speed, peak power, net energy, the fraction of the
run saturated, the compensation's wave-band figures — and the snap loads); the figures
:func:`winch_figures`: ``winch_depth.png``, ``winch_power.png``, ``compensation.png`` (the names
of ``tethersim run``'s).

FMUs: pythonfmu FMUs run in this interpreter; each runs its own bundled code, under
package names of its own (fmu_src/bundle.py), never the project's ``models``.
"""

from __future__ import annotations

import time as clock
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from harness.runs import coupling
from harness.analyses import plots as plot
from harness.analyses.analysis import welch_spectrum
from harness.inputs.coupled_scenario import CoupledScenario, load_coupled_scenario
from harness.inputs.winch_settings import SCENARIO_KEYS as WINCH_KEYS
from harness.runs.fmu_runner import DEFAULT_FMU, DEFAULT_VESSEL_FMU, DEFAULT_WINCH_FMU, FmuSession, Trajectory
from harness.analyses.report import MIN_SEGMENT, segment_duration, static_tensions, winch_analysis
from harness.runs.results import check_output, write_run_folder
from harness.runs.progress import phase
from harness.runs.stops import RunStopped, status_fields
from harness.analyses.analysis import analysis_window
from harness.inputs.scenario import ScenarioError

MOTIONS = tuple(f"motion.{dof}" for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw"))
SIGNALS = (*coupling.SHEAVE, coupling.TENSION_OUT, "cage.heave", *MOTIONS, "wave.elevation")
"""The columns of ``timeseries.csv`` after time, in this order."""
WINCH_SIGNALS = (*coupling.WINCH_REAL_OUT, coupling.WINCH_SATURATED, *coupling.TETHER_WINCH_OUT)
"""The columns a run with a winch adds after :data:`SIGNALS`."""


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
    """The :data:`SIGNALS` of a run (and :data:`WINCH_SIGNALS` with a winch), (n+1,) each,
    by FMU variable name."""
    columns = {**dict(zip(coupling.SHEAVE, run.sheave.T)), coupling.TENSION_OUT: run.tension,
               "cage.heave": run.cage_heave, **run.vessel_outputs, **run.winch_outputs}
    return {name: columns[name] for name in SIGNALS + (WINCH_SIGNALS if run.winch_outputs else ())}


def _statistics(x: np.ndarray) -> dict[str, float]:
    return {"mean": float(np.mean(x)), "std": float(np.std(x)), "rms": float(np.sqrt(np.mean(x ** 2))),
            "min": float(np.min(x)), "max": float(np.max(x))}


def summary(scenario: CoupledScenario, run: coupling.CoupledRun, signals: Mapping[str, np.ndarray],
            simulation_wall_time: float, wall_time: float, fmus: Mapping[str, Path],
            files: list[str], winch: dict | None = None, stop: RunStopped | None = None) -> dict:
    """The content of ``summary.json``: how the run ended (``status``, ``partial``,
    ``stopped_at_s``, ``error``: :func:`harness.runs.stops.status_fields`; a partial
    run's figures cover the steps done), the scenario echo, the coupling-error indicator
    (``coupling``), run figures (``simulation_wall_time_s``: the master call, loading the
    FMUs included; ``real_time_factor``: simulated over that; ``fmu_setup_wall_time_s`` and
    ``loop_wall_time_s``: its two parts, loading and initialising the FMUs and the
    communication steps; ``loop_real_time_factor``: simulated over the loop), ``winch``
    (a run with a winch: :func:`winch_summary`), ``skipped`` (:func:`skipped`: what a
    short run's figures leave out) and signal statistics after the sea's fade-in
    (:func:`harness.analyses.analysis.analysis_window`)."""
    simulated = float(run.time[-1] - run.time[0])
    window = analysis_window(run.time, scenario.ramp)
    return {
        **status_fields(stop),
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
        **({"winch": winch} if winch is not None else {}),
        "skipped": skipped(run, winch is not None),
        "analysis_window_s": [float(run.time[window][0]), float(run.time[window][-1])],
        "statistics": {name: _statistics(x[window]) for name, x in signals.items()},
        "files": files,
    }


def figures(run: coupling.CoupledRun, signals: Mapping[str, np.ndarray], folder: Path,
            winch: Trajectory | None = None) -> list[Path]:
    """The coupled run's figures into ``folder``: vessel motions and sheave heave, top
    tension and cage heave, their spectra (when the run has 8 samples a segment), the
    interface energies, and with a winch (``winch``: :func:`winch_trajectory`) its
    figures (:func:`winch_figures`)."""
    paths = [plot.coupled_motions(run.time, signals, folder / "motions.png"),
             plot.coupled_tension(run.time, signals, folder / "tension.png")]
    segment = _spectra_segment(run)
    if segment is not None:
        spectra = {name: welch_spectrum(signals[name], run.dt, segment_duration=segment)
                   for name in ("aframe.heave", "tension.top")}
        paths.append(plot.coupled_spectra(spectra, folder / "spectra.png"))
    vessel, tether, _ = coupling.step_energies(run)
    paths.append(plot.interface_energy(run.time, vessel, tether, folder / "interface_energy.png"))
    return paths + (winch_figures(run, winch, folder) if winch is not None else [])


def _spectra_segment(run: coupling.CoupledRun) -> float | None:
    """The Welch segment [s] of the figures' spectra, None when the run is too short for
    8 samples a segment."""
    segment = segment_duration(float(run.time[-1] - run.time[0]))
    return segment if segment >= 8 * run.dt else None


def skipped(run: coupling.CoupledRun, winch: bool) -> list[str]:
    """What the run is too short for (a run stopped early), and why; [] for none."""
    duration = float(run.time[-1] - run.time[0])
    notes = [] if _spectra_segment(run) is not None else [
        f"spectra.png: the {duration:g} s run is too short for Welch spectra (needs {32 * run.dt:g} s)"]
    if winch and _winch_segment(run) is None:
        notes.append(f"the winch's wave-band figures: the {duration:g} s run is shorter than "
                     f"{4 * MIN_SEGMENT:g} s")
    return notes


def winch_trajectory(run: coupling.CoupledRun, signals: Mapping[str, np.ndarray], units: Mapping[str, str],
                     fmus: Mapping[str, Path]) -> Trajectory:
    """A winch run's signals under the names of a ``tethersim run`` with a winch
    (harness.runs.winch_runner), for the winch analysis and figures made for those
    (:func:`harness.analyses.report.winch_analysis`, ``harness.analyses.plots.winch_*``):
    ``ship.heave`` is the sheave's heave, and the programme's command is given at every
    communication point (the value held over the step that starts there; the last one
    repeated at the end)."""
    extra = {"ship.heave": signals["aframe.heave"],
             **{name: np.append(values, values[-1:]) for name, values in run.winch_inputs.items()}}
    return Trajectory(run.time, {**signals, **extra}, {**units, "ship.heave": units["aframe.heave"]},
                      run.loop_seconds, fmus["tether"], fmus["winch"])


def _winch_segment(run: coupling.CoupledRun) -> float | None:
    """The Welch segment [s] of the winch's wave-band figures (the whole run), None when
    the run is too short for them (harness.analyses.report.MIN_SEGMENT)."""
    segment = segment_duration(float(run.time[-1] - run.time[0]))
    return segment if segment >= MIN_SEGMENT else None


def winch_summary(run: coupling.CoupledRun, trajectory: Trajectory, parameters: Mapping[str, object]) -> dict:
    """``summary.json``'s ``winch`` section: :func:`harness.analyses.report.winch_analysis`
    over the whole run (pay-out and deployed length ranges, largest rope speed, peak
    power, net energy, saturated fraction, the compensation's wave-band figures) and the
    snap loads: top tension extremes [N], the largest ratio of the top tension to the
    static top tension at the length deployed at that sample (TetherCage ``parameters``
    by name; :func:`~harness.analyses.report.static_tensions`) and TetherCage's
    ``snap.count`` at the end."""
    static = static_tensions(parameters, trajectory["tether.deployed_length"])["tension.top"]
    return {**winch_analysis(trajectory, float(run.time[0]), _winch_segment(run)),
            "snap_loads": {"tension_max_n": float(np.max(run.tension)), "tension_min_n": float(np.min(run.tension)),
                           "tension_max_over_static": float(np.max(run.tension / static)),
                           "snap_count": run.snap_count}}


def winch_figures(run: coupling.CoupledRun, trajectory: Trajectory, folder: Path) -> list[Path]:
    """A winch run's figures into ``folder`` (those of ``tethersim run`` with a winch):
    ``winch_depth.png`` (cage depth, deployed length, rope speed and command), ``winch_power.png``
    (electrical power, line pull) and ``compensation.png`` (sheave, tether top end and cage
    heave above 0.05 Hz, and their spectra when the run is long enough)."""
    window = (float(run.time[0]), float(run.time[-1])) if _winch_segment(run) is not None else None
    drawn = [plot.winch_depth(trajectory, folder / "winch_depth.png"),
             plot.winch_power(trajectory, folder / "winch_power.png"),
             plot.compensation(trajectory, window, folder / "compensation.png")]
    return [path for path in drawn if path]


def _check_fmus(scenario: CoupledScenario, fmus: Mapping[str, Path]) -> dict[str, str]:
    """Units of the run's signals (:func:`time_series`); ScenarioError for a parameter the
    FMU does not have. ``fmus``: the FMU files by side, "vessel", "tether" (and "winch")."""
    found = {side: FmuSession(fmu, inputs=()).variables for side, fmu in fmus.items()}
    keys = {"vessel": scenario.vessel_key, "tether": lambda name: name,
            "winch": WINCH_KEYS.get}
    sides = {"vessel": scenario.vessel_parameters, "tether": scenario.tether_parameters,
             "winch": scenario.winch_parameters}
    for side in fmus:
        for name in sides[side]:
            if getattr(found[side].get(name), "causality", None) != "parameter":
                raise ScenarioError(scenario.label, keys[side](name), f"not a parameter of {fmus[side]}")
    variables = {**found.get("winch", {}), **found["tether"], **found["vessel"]}
    names = SIGNALS + (WINCH_SIGNALS if "winch" in fmus else ())
    missing = [name for name in names[len(SIGNALS):] if name not in variables]
    if missing:
        raise ScenarioError(scenario.label, "winch.mode", f"{missing[0]} is not a variable of the FMUs "
                                                          f"{', '.join(map(str, fmus.values()))}")
    return {name: variables[name].unit or "" for name in names}


def run_coupled(scenario: CoupledScenario | str | Path | None = None,
                overrides: Mapping[str, object] | None = None,
                output: str | Path | None = None, *, vessel_fmu: str | Path = DEFAULT_VESSEL_FMU,
                tether_fmu: str | Path = DEFAULT_FMU, winch_fmu: str | Path = DEFAULT_WINCH_FMU,
                plots: bool = True, write: bool = True, progress: bool | None = None) -> CoupledResult:
    """Run a coupled scenario with its master (harness.runs.coupling.MASTERS) and write its
    results folder (module docstring).

    scenario: a :class:`CoupledScenario`, a TOML file or None (the coupled default case);
    overrides: typed values by dotted key, e.g. ``{"coupling.master": "jacobi"}``;
    output: the results folder (default ``run.output/run.name``), replaced atomically, and
    only if it is empty or a results folder tethersim wrote (checked before the run:
    harness.runs.results.check_output);
    winch_fmu: Winch.fmu, used when the scenario has a ``[winch]`` section;
    plots: write the PNG figures; write: False for no files at all; progress: the progress
    and the analysis phase on stderr (harness.runs.progress; None: once the run has taken
    a few seconds).  Raises ScenarioError for a bad scenario,
    OutputError for a results folder that cannot or must not be written, FmuError when an
    FMI call fails, FileNotFoundError for a missing FMU.  A run that stops early — a step
    an FMU fails (RunFailed), Ctrl-C (RunInterrupted; harness.runs.stops) — writes the
    folder of the steps done, marked in summary.json, then raises that exception with
    ``result`` (this CoupledResult) and ``folder`` set.
    """
    started = clock.perf_counter()
    if not isinstance(scenario, CoupledScenario):
        scenario = load_coupled_scenario(scenario, values=overrides)
    elif overrides:
        scenario = scenario.with_values(overrides)
    folder = Path(output) if output is not None else scenario.output_folder
    if write:
        check_output(folder)
    fmus = {"vessel": Path(vessel_fmu).resolve(), "tether": Path(tether_fmu).resolve()}
    if scenario.has_winch:
        fmus["winch"] = Path(winch_fmu).resolve()
    units = _check_fmus(scenario, fmus)
    winch = (coupling.WinchSetup(fmus["winch"], scenario.winch_parameters, scenario.winch_programme)
             if scenario.has_winch else None)
    master = coupling.MASTERS[scenario.master]
    began = clock.perf_counter()
    stop = None
    try:
        run = master(fmus["vessel"], fmus["tether"], scenario.duration, scenario.step, scenario.vessel_parameters,
                     scenario.tether_parameters, **scenario.master_options, progress=progress, winch=winch)
    except RunStopped as stopped:
        stop, run = stopped, stopped.partial
    simulation_wall_time = clock.perf_counter() - began
    phase(f"{scenario.name}: analysing" + (" and plotting" if write and plots else ""), progress,
          simulation_wall_time)
    signals = time_series(run)
    trajectory = winch_trajectory(run, signals, units, fmus) if winch is not None else None
    section = winch_summary(run, trajectory, scenario.tether_parameters) if winch is not None else None

    def content(files: list[str]) -> dict:
        return summary(scenario, run, signals, simulation_wall_time, clock.perf_counter() - started, fmus,
                       files, section, stop)

    if write:
        result = CoupledResult(scenario, run, signals, units, write_run_folder(
            folder, run.time, signals, units, scenario.to_toml(),
            lambda staging: figures(run, signals, staging, trajectory) if plots else [], content, "coupled"),
            folder)
    else:
        result = CoupledResult(scenario, run, signals, units, content([]), None)
    if stop is not None:
        stop.result, stop.folder = result, result.folder
        raise stop
    return result
