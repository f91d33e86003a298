"""Co-simulation masters for the two-body system Vessel.fmu + TetherCage.fmu (issue 5).

The connections are one to one (no transformation), exactly those of
``build/fmu/OspSystemStructure.xml``::

    Vessel.aframe.heave              -> TetherCage.ship.heave
    Vessel.aframe.heave_velocity     -> TetherCage.ship.heave_velocity
    Vessel.aframe.heave_acceleration -> TetherCage.ship.heave_acceleration
    TetherCage.tension.top           -> Vessel.aframe.tether_tension

with TetherCage's ``ship.use_acceleration_input = true``.

Consistent start: TetherCage is initialised first (its top node at the sheave, the
tether hanging in static equilibrium), its static ``tension.top`` is read and set as
Vessel's ``aframe.tether_tension`` before Vessel leaves initialisation mode, so the
vessel starts floating in equilibrium under that tension (sheave at heave 0).

Both FMUs hold their inputs over a communication step: Vessel applies the tension it was
given as a constant force over the step; TetherCage takes the sheave state it was given
as the state at the START of its step and moves the top node with that velocity and a
constant acceleration (``ship.heave_acceleration``) over the step.

Masters (functions returning a :class:`CoupledRun`):

* :func:`run_jacobi` — both FMUs step from the values exchanged at the start of the step
  (what parallel hosts such as libcosim do with their fixed-step algorithm; the tests
  find libcosim on ``OspSystemStructure.xml`` equal to this master to ~1e-12 relative).
  What each side sees: the tether gets the sheave's state at the start of its step, which
  is what TetherCage expects, and extrapolates it with constant acceleration (path error
  O(dt³) in heave); the vessel gets the tension at the start of the step as a zero-order
  hold (force error O(dt), on average half a step late). An explicit, first-order
  splitting. Stability: one delayed force, the tether's effective stiffness at the sheave
  acting on the vessel a step late; expected to be harmless for the default 2 230 t ship
  (measured stable at 5 and 20 ms, 60 s in 2 m / 8 s waves) and to be the weak point for
  a light vessel (issue 5, case 2: not studied yet).
* :func:`run_gauss_seidel` — vessel first: the vessel steps with the tension from the
  start of the step (same zero-order hold as Jacobi), then the tether steps.
  ``tether_input="end"`` (default; what a sequential host that connects the variables one
  to one gives it): the sheave's state at the END of the vessel's step. TetherCage treats
  its inputs as the state at the START of its step, so the tether then sees the sheave
  path one step early (a lead of ``dt``: ~2 cm of heave at 1 m/s and 20 ms): with this
  FMU's input semantics the one-to-one Gauss–Seidel is not more accurate than Jacobi.
  ``tether_input="path"`` (a transformation the master makes, not a one-to-one
  connection): the start-of-step heave and velocity with the mean acceleration over the
  vessel's step, ``(v(t+dt) - v(t)) / dt``, so the tether's top node ends the step with
  the vessel's end velocity — the sheave's path over the step. Stability: same kind as
  Jacobi's (the tension is still held).
* :func:`run_iterative` — iterative with rollback. Each communication step both FMUs'
  states are saved (fmi2GetFMUstate); the vessel steps with a trial tension ``T`` held
  over the step, the tether then steps along the sheave's path over that step (as
  ``tether_input="path"``: start heave and velocity, mean acceleration); both are restored
  (fmi2SetFMUstate) and the step repeated with an updated ``T`` until the interface
  residual is below the tolerance. Interface residual, step-mean (impulse) form::

      r(T) = (T_k + T_{k+1}(T)) / 2 - T

  ``T_k`` the tether's (converged) tension at the start of the step, ``T_{k+1}(T)`` its
  tension at the end of the trial: the vessel's impulse ``T·dt`` equals the tether's
  trapezoidal impulse on the sheave, which makes the converged splitting a trapezoidal
  (second-order, A-stable) treatment of the interface force instead of Jacobi's
  first-order zero-order hold, and makes the two energy bookkeepings agree (the vessel's
  ``T·Δh`` and the tether's trapezoidal power, see below). The end-of-step form
  ``T_{k+1}(T) - T`` would be the implicit-Euler analogue: as stable, but first order and
  dissipative. Update: ``T ← T + ω r`` with Aitken's dynamic relaxation
  ``ω_i = -ω_{i-1} r_{i-1} / (r_i - r_{i-1})``; on a scalar interface this is the secant
  method, and IQN-ILS with its one secant pair reduces to the same update, so there is
  nothing to choose between them here. ``ω`` is carried from step to step (it converges to
  ``-1/r'(T)``, so the first correction of a step is already Newton-like; ``omega0 = 0.5``
  at the first step or when the secant is undefined). Predictor: ``T`` linearly
  extrapolated from the last two accepted values. Tolerance: 1e-6 of the static tension
  (0.087 N for the default tether) by default; cap ``max_iterations`` (20), after which
  the last trial is accepted and counted. The run records per step the number of step
  pairs (``CoupledRun.iterations``) and the accepted ``|r|`` (``CoupledRun.residual``);
  the summary gives their mean/max and ``steps_not_converged``. Measured: 2.0 step pairs
  per step on average, at most 3, every step converged (default ship at 20 ms; light
  vessel at 10 and 50 ms); wall time 2.5–3× Jacobi's in the tests (two step pairs plus the state copies).
  Stability: the interface force is implicit in the step, so the master is not limited by
  the delayed-force mechanism of Jacobi/Gauss–Seidel; what limits it is convergence of
  the secant iteration, which needs ``r`` smooth in ``T`` (it is: the FMUs' states are
  restored bit for bit). Accuracy: remaining errors are the FMUs' own step-size
  dependence and the tether's constant-acceleration path over the step.

Measured at 20 ms, 60 s, default ship + tether, regular waves 2 m / 8 s (tests): rms of
the point-wise tension difference, relative to the rms dynamic tension (28.8 kN): GS-end
vs Jacobi 2.2 %, GS-path vs Jacobi 1.2 %; each vs GS-path at 5 ms: Jacobi 1.95 %, GS-end
1.97 %, GS-path 1.7 % (that includes the FMUs' own step-size dependence). rms dynamic
tension within 0.4 % and sheave heave within 0.1 % between all three.

Energy through the interface (power bond tension × sheave velocity, positive from
vessel into tether), computed separately from what each FMU saw:

* vessel side: ``sum T_in_k · (h_{k+1} - h_k)`` — the tension the vessel was given
  (constant over the step) times its own sheave displacement: exact for the vessel;
* tether side: ``sum dt/2 · (T_k·v_k + T_{k+1}·(v_k + a_k·dt))`` — the tether's own
  tension output at both ends of the step times the top-node velocity it was given
  (``v_k`` at the start, ``v_k + a_k·dt`` at the end): trapezoidal.

Their difference, ``energy_residual``, is the coupling-error indicator (zero for an
exact, monolithic coupling up to quadrature error); :meth:`CoupledRun.summary` also
gives it relative to ``energy_throughput``, the positive part of the work of the dynamic
tension on the vessel. Measured (same case): Jacobi 1.8e-5, GS-end 6.4e-4, GS-path
7.5e-5 of the throughput. It reacts to the tether's wrong path (GS-end) but hardly to the
zero-order hold of the tension, which both sides account alike: it is a consistency
indicator, not a bound on the splitting error. Over 1 h of the default case (JONSWAP Hs
3 m, Tp 9 s, GS-path at 50 ms) it stays at −5.5e-4 of the throughput; it grows when the
tether nears slack and the tension jumps within a step (−0.3 in a run with parametric
roll, before the default ship had roll damping).

Against the monolithic reference (:mod:`models.coupled_reference`: the same models
advanced together at 10 ms with the interface solved within each step), default case,
60 s, at 50 ms (tests/test_coupling_reference.py): rms dynamic tension GS-path −0.28 %,
Jacobi +0.45 %, iterative −0.32 %; rms cage heave −0.25 %, −0.40 %, −0.22 %; point-wise
rms difference relative to the fluctuation, tension 0.85 %, 1.63 %, 0.84 %, cage heave
0.57 %, 0.86 %, 0.53 %. GS-path, as cheap as Jacobi, is the default master of
``tethersim coupled``.

Light vessel (12 × 5 m box, 1.25 m design draft, 76.9 t = ρV; the 87 kN tether sinks it a
further ~0.14 m; 1 m freeboard; same tether and cage; moorings 2e4 N/m surge and sway,
1e6 N·m/rad yaw), 60 s of 2 m / 8 s regular waves (tests): all four masters (Jacobi, GS-end,
GS-path, iterative) stay finite and bounded at 10 ms AND at 50 ms (tension within
0.54–1.35 of static, rms dynamic tension 14.4–14.7 kN, rms sheave heave 0.75 m). Against
the monolithic reference at 10 ms (rms difference relative to the fluctuation), at 50 ms:
tension iterative 1.06 %, GS-path 1.21 %, Jacobi 2.51 %, GS-end 4.30 %; cage heave 0.52 %,
0.62 %, 1.52 %, 3.70 %; the rms dynamic tension of the iterative master within 0.12 % of
the reference's. (The iterative master at 10 ms solves the reference's step equations
and equals it to 2e-8.) So with this 1730 m tether the vessel–tether coupling is not
strong enough to destabilise the explicit masters at 50 ms even for a 77 t boat: the
difference between the masters at 50 ms is accuracy, not stability. A 40 s probe (not a
test) at 100 and 200 ms found Jacobi, GS-path and the iterative master still bounded
(Jacobi's rms dynamic tension +5.7 % over the iterative's at 200 ms; the iterative
master converged every step, 2.5 step pairs on average).

Recorded besides the interface: every other output of the vessel (``motion.*`` and
their velocities, ``wave.elevation``) at each communication point,
``CoupledRun.vessel_outputs``. ``progress``: a tqdm bar on stderr (None: only when stderr
is a terminal, and only once the run has taken a few seconds).

FMUs: pythonfmu FMUs run in this interpreter and put their resources folder first on
``sys.path`` (:meth:`Slave.close` takes it off again); call the masters in a fresh
process, or in one that has already imported the project's own ``models``, ``fmu_src``
and ``pythonfmu`` packages.
"""
from __future__ import annotations

import shutil
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from harness.runs.fmu_runner import FmuError, FmuLog, forget_resources, progress_bar, release, set_by_name

SHEAVE = ("aframe.heave", "aframe.heave_velocity", "aframe.heave_acceleration")
TETHER_IN = ("ship.heave", "ship.heave_velocity", "ship.heave_acceleration")
TENSION_OUT, TENSION_IN = "tension.top", "aframe.tether_tension"
CONNECTIONS = (("Vessel", SHEAVE[0], "TetherCage", TETHER_IN[0]),
               ("Vessel", SHEAVE[1], "TetherCage", TETHER_IN[1]),
               ("Vessel", SHEAVE[2], "TetherCage", TETHER_IN[2]),
               ("TetherCage", TENSION_OUT, "Vessel", TENSION_IN))


class Slave:
    """One fmpy FMU2Slave with variables by name; parameters set in initialisation mode."""

    def __init__(self, fmu: str | Path, instance_name: str, unzip_dir: str | None = None):
        self.md = read_model_description(str(fmu))
        self._owns_dir = unzip_dir is None
        self.dir = unzip_dir or extract(str(fmu))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance_name)
        self.log = FmuLog()
        self.failed = False                 # an FMI call of the run failed

    def vr(self, names) -> list[int]:
        return [self.vars[n].valueReference for n in names]

    def start(self, params: dict, t0: float = 0.0) -> None:
        """instantiate, setupExperiment, enterInitializationMode, set ``params``."""
        self.fmu.instantiate(callbacks=self.log.callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.set(params)

    def set(self, values: dict) -> None:
        set_by_name(self.fmu, self.vars, values)

    def close(self) -> None:
        """Terminate and free the instance (unless a call failed: harness.runs.fmu_runner.release);
        remove the extraction folder if it is ours."""
        try:
            release(self.fmu, self.failed, terminate=True)
        finally:
            forget_resources(self.dir)
            if self._owns_dir:
                shutil.rmtree(self.dir, ignore_errors=True)


@dataclass
class CoupledRun:
    """Time series at the communication points ``time[0] = t0 … time[n]`` of the
    connected signals as each side produced and saw them, and the interface energies.

    ``sheave`` (n+1, 3): Vessel's outputs; ``tether_input`` (n, 3): what TetherCage was
    given for step k; ``tension`` (n+1,): TetherCage's output; ``tension_input`` (n,):
    what Vessel was given for step k; ``cage_heave`` (n+1,); ``vessel_outputs``: every
    other Vessel output by name (``motion.heave`` …, ``wave.elevation``), (n+1,) each, in
    the FMU's units."""
    master: str
    dt: float
    time: np.ndarray
    sheave: np.ndarray
    tether_input: np.ndarray
    tension: np.ndarray
    tension_input: np.ndarray
    cage_heave: np.ndarray
    static_tension: float
    energy_vessel: float = 0.0
    energy_tether: float = 0.0
    energy_throughput: float = 0.0
    iterations: np.ndarray | None = None   # (n,) iterative master: FMU step pairs per step
    residual: np.ndarray | None = None     # (n,) iterative master: |r| accepted at each step [N]
    tolerance: float | None = None         # iterative master: the |r| it had to reach [N]
    vessel_outputs: dict[str, np.ndarray] = field(default_factory=dict)
    setup_seconds: float = 0.0   # wall time of loading and initialising both FMUs [s]
    loop_seconds: float = 0.0    # wall time of the communication steps [s]

    @property
    def energy_residual(self) -> float:
        return self.energy_vessel - self.energy_tether

    def summary(self) -> dict:
        rel = self.energy_residual / self.energy_throughput if self.energy_throughput > 0 else 0.0
        return {"master": self.master, "dt": self.dt, "duration": float(self.time[-1] - self.time[0]),
                "static_tension": self.static_tension,
                "rms_sheave_heave": float(np.sqrt(np.mean(self.sheave[:, 0] ** 2))),
                "rms_tension_dynamic": float(np.sqrt(np.mean((self.tension - self.static_tension) ** 2))),
                "energy_vessel": self.energy_vessel, "energy_tether": self.energy_tether,
                "energy_residual": self.energy_residual, "energy_throughput": self.energy_throughput,
                "energy_residual_relative": rel, **self._iteration_summary()}

    def _iteration_summary(self) -> dict:
        if self.iterations is None:
            return {}
        return {"tolerance": self.tolerance, "iterations_mean": float(np.mean(self.iterations)),
                "iterations_max": int(np.max(self.iterations)),
                "steps_not_converged": int(np.sum(~(self.residual <= self.tolerance))),
                "residual_max": float(np.max(self.residual))}


def step_energies(run: CoupledRun) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per communication step k (n,) [J]: the work through the interface seen from the
    vessel and from the tether (module docstring; positive from vessel into tether), and
    the positive part of the dynamic tension's work on the sheave (the throughput).  Their
    sums are ``energy_vessel``, ``energy_tether`` and ``energy_throughput``."""
    dt = run.dt
    h = run.sheave[:, 0]
    vessel = run.tension_input * np.diff(h)
    v0 = run.tether_input[:, 1]
    v1 = v0 + run.tether_input[:, 2] * dt
    p0, p1 = run.tension[:-1] * v0, run.tension[1:] * v1
    tether = 0.5 * dt * (p0 + p1)
    # one-way throughput: work of the dynamic tension on the sheave, positive part
    dyn = (run.tension_input - run.static_tension) * np.diff(h)
    return vessel, tether, np.clip(dyn, 0.0, None)


def _energies(run: CoupledRun) -> None:
    vessel, tether, throughput = step_energies(run)
    run.energy_vessel, run.energy_tether = float(np.sum(vessel)), float(np.sum(tether))
    run.energy_throughput = float(np.sum(throughput))


@contextmanager
def _session(vessel_fmu, tether_fmu, vessel_params, tether_params):
    """(vessel, tether, static top tension) for one master run: the tether initialised
    first (with its sheave at rest), the vessel in equilibrium under its static tension;
    both closed at the end. A failed FMI call raises FmuError with the FMUs' own error
    messages (harness.runs.fmu_runner.FmuError)."""
    slaves = []
    try:
        tether = Slave(tether_fmu, "tether")
        slaves.append(tether)
        tether.start({**(tether_params or {}), "ship.use_acceleration_input": True})
        tether.set(dict(zip(TETHER_IN, (0.0, 0.0, 0.0))))
        tether.fmu.exitInitializationMode()
        static = float(tether.fmu.getReal(tether.vr([TENSION_OUT]))[0])
        vessel = Slave(vessel_fmu, "vessel")
        slaves.append(vessel)
        vessel.start({**(vessel_params or {}), TENSION_IN: static})
        vessel.fmu.exitInitializationMode()
        yield vessel, tether, static
    except FMICallException as err:
        for slave in slaves:
            slave.failed = True
        raise FmuError(str(err), [text for slave in slaves for text in slave.log.errors()]) from None
    finally:
        for slave in reversed(slaves):
            slave.close()


def _other_outputs(vessel) -> list[str]:
    """The vessel's Real outputs other than the sheave's, in model-description order."""
    return [v.name for v in vessel.md.modelVariables
            if v.causality == "output" and v.type == "Real" and v.name not in SHEAVE]


def _recording(vessel, tether, n: int):
    """Value references (vessel out, vessel in, tether out, tether in, vessel's other
    outputs), the arrays of an n-step run — sheave (n+1, 3), tension and cage heave
    (n+1), tether inputs (n, 3), vessel tension input (n) and the vessel's other outputs
    (n+1, m) — with the first samples read, and the names of those other outputs."""
    names = _other_outputs(vessel)
    refs = (vessel.vr(SHEAVE), vessel.vr([TENSION_IN]), tether.vr([TENSION_OUT, "cage.heave"]), tether.vr(TETHER_IN),
            vessel.vr(names))
    sheave, tension, cage = np.empty((n + 1, 3)), np.empty(n + 1), np.empty(n + 1)
    other = np.empty((n + 1, len(refs[4])))
    sheave[0], other[0] = vessel.fmu.getReal(refs[0]), vessel.fmu.getReal(refs[4])
    tension[0], cage[0] = tether.fmu.getReal(refs[2])
    return refs, sheave, tension, cage, np.empty((n, 3)), np.empty(n), other, names


def _progress(master: str, n: int, dt: float, progress: bool | None):
    return progress_bar(n, f"coupled {master} {n * dt:g} s", progress)


def _timing(started: float, loop_start: float) -> dict:
    """CoupledRun's setup and loop wall times from ``time.perf_counter`` marks."""
    return {"setup_seconds": loop_start - started, "loop_seconds": time.perf_counter() - loop_start}


def _run(master, vessel_fmu, tether_fmu, duration, dt, vessel_params, tether_params, tether_input="end",
         progress=None):
    if tether_input not in ("end", "path"):
        raise ValueError(f"tether_input must be 'end' or 'path', got {tether_input!r}")
    n = int(round(duration / dt))
    started = time.perf_counter()
    name = master if master == "jacobi" else f"gauss_seidel_{tether_input}"
    with _session(vessel_fmu, tether_fmu, vessel_params, tether_params) as (vessel, tether, static):
        (v_out, v_in, t_out, t_in, x_out), sheave, tension, cage, tin, tension_in, other, names = \
            _recording(vessel, tether, n)
        loop_start = time.perf_counter()
        v_all = v_out + x_out                   # the sheave, then the other outputs: one read a step
        vstep, tstep = vessel.fmu.doStep, tether.fmu.doStep
        vset, tset, vget, tget = vessel.fmu.setReal, tether.fmu.setReal, vessel.fmu.getReal, tether.fmu.getReal
        with _progress(name, n, dt, progress) as bar:
            for k in range(n):
                t = k * dt
                tension_in[k] = tension[k]
                vset(v_in, [tension[k]])
                if master == "jacobi":
                    tin[k] = sheave[k]
                    tset(t_in, list(tin[k]))
                    vstep(t, dt)
                    tstep(t, dt)
                    vessel_row = vget(v_all)
                    sheave[k + 1] = vessel_row[:3]
                else:
                    vstep(t, dt)
                    vessel_row = vget(v_all)
                    sheave[k + 1] = vessel_row[:3]
                    if tether_input == "end":
                        tin[k] = sheave[k + 1]
                    else:
                        tin[k] = (sheave[k, 0], sheave[k, 1], (sheave[k + 1, 1] - sheave[k, 1]) / dt)
                    tset(t_in, list(tin[k]))
                    tstep(t, dt)
                tension[k + 1], cage[k + 1] = tget(t_out)
                other[k + 1] = vessel_row[3:]
                bar.update()
        timing = _timing(started, loop_start)
    run = CoupledRun(name, dt, np.arange(n + 1) * dt, sheave, tin, tension, tension_in, cage, static,
                     vessel_outputs=dict(zip(names, other.T)), **timing)
    _energies(run)
    return run


def run_jacobi(vessel_fmu, tether_fmu, duration: float, dt: float, vessel_params: dict | None = None,
               tether_params: dict | None = None, progress: bool | None = None) -> CoupledRun:
    """Jacobi master (see the module docstring): both FMUs step from the values exchanged
    at the start of each step; same algorithm as libcosim's fixed-step algorithm."""
    return _run("jacobi", vessel_fmu, tether_fmu, duration, dt, vessel_params, tether_params, progress=progress)


def run_gauss_seidel(vessel_fmu, tether_fmu, duration: float, dt: float, vessel_params: dict | None = None,
                     tether_params: dict | None = None, tether_input: str = "end",
                     progress: bool | None = None) -> CoupledRun:
    """Gauss–Seidel master, vessel first (see the module docstring for ``tether_input``:
    ``"end"`` the sheave state at the end of the vessel's step, one to one; ``"path"``
    start-of-step heave and velocity with the step's mean acceleration)."""
    return _run("gauss_seidel", vessel_fmu, tether_fmu, duration, dt, vessel_params, tether_params, tether_input,
                progress)


def run_iterative(vessel_fmu, tether_fmu, duration: float, dt: float, vessel_params: dict | None = None,
                  tether_params: dict | None = None, tolerance: float | None = None, max_iterations: int = 20,
                  omega0: float = 0.5, progress: bool | None = None) -> CoupledRun:
    """Iterative master with rollback (see the module docstring): each step, save both
    FMUs' states, step the vessel with a trial tension ``T`` held over the step, step the
    tether along the sheave's path (``tether_input="path"``), restore and repeat until the
    step-mean residual ``r(T) = (T_k + T_{k+1}(T)) / 2 - T`` is below ``tolerance`` [N]
    (default 1e-6 of the static tension), updating ``T`` by the secant (scalar Aitken /
    IQN-ILS) step; at most ``max_iterations`` step pairs, after which the last trial is
    accepted and counted in ``steps_not_converged``."""
    n = int(round(duration / dt))
    started = time.perf_counter()
    with _session(vessel_fmu, tether_fmu, vessel_params, tether_params) as (vessel, tether, static):
        tol = 1e-6 * abs(static) if tolerance is None else float(tolerance)
        (v_out, v_in, t_out, t_in, x_out), sheave, tension, cage, tin, tension_in, other, names = \
            _recording(vessel, tether, n)
        iterations, residual = np.zeros(n, dtype=int), np.empty(n)
        loop_start = time.perf_counter()
        vf, tf = vessel.fmu, tether.fmu
        omega = omega0
        with _progress("iterative", n, dt, progress) as bar:
            for k in range(n):
                t = k * dt
                s_v, s_t = vf.getFMUstate(), tf.getFMUstate()
                # predictor: the step-mean tension extrapolated from the last two accepted steps
                T = tension[k] if k == 0 else (2 * tension_in[k - 1] - tension_in[k - 2] if k > 1 else tension_in[0])
                r_prev = None
                for i in range(max_iterations):
                    if i:
                        vf.setFMUstate(s_v)
                        tf.setFMUstate(s_t)
                    vf.setReal(v_in, [T])
                    vf.doStep(t, dt)
                    end = vf.getReal(v_out)
                    path = (sheave[k, 0], sheave[k, 1], (end[1] - sheave[k, 1]) / dt)
                    tf.setReal(t_in, list(path))
                    tf.doStep(t, dt)
                    T1, c1 = tf.getReal(t_out)
                    r = 0.5 * (tension[k] + T1) - T
                    iterations[k] = i + 1
                    if abs(r) <= tol or not np.isfinite(r) or i == max_iterations - 1:
                        break
                    if r_prev is not None and r != r_prev:
                        omega = -omega * r_prev / (r - r_prev)   # scalar Aitken = secant
                        if not np.isfinite(omega):
                            omega = omega0
                    r_prev = r
                    T = T + omega * r
                vf.freeFMUstate(s_v)
                tf.freeFMUstate(s_t)
                tension_in[k], residual[k], tin[k] = T, abs(r), path
                sheave[k + 1], tension[k + 1], cage[k + 1] = end, T1, c1
                other[k + 1] = vf.getReal(x_out)   # the vessel as the accepted (last) trial left it
                bar.update()
        timing = _timing(started, loop_start)
    run = CoupledRun("iterative", dt, np.arange(n + 1) * dt, sheave, tin, tension, tension_in, cage, static,
                     iterations=iterations, residual=residual, tolerance=tol, vessel_outputs=dict(zip(names, other.T)),
                     **timing)
    _energies(run)
    return run


MASTERS = {"jacobi": run_jacobi, "gauss_seidel": run_gauss_seidel, "iterative": run_iterative}
