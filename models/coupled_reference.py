"""Monolithic reference for the two-body system vessel + tether + cage (issue 5).

The same classes the FMUs wrap, :class:`~models.vessel.vessel_model.VesselModel` and
:class:`~models.tether.tether_model.TetherCageModel`, advanced together in one loop with one
time step ``h`` and **no splitting**: each step solves both subsystems' step equations
*simultaneously*, with the one interface unknown (the tension the tether puts on the
sheave) eliminated by a Schur-complement style scalar root solve. It measures what a
co-simulation master at a communication step ``dt`` loses to the coupling: run it at a
step where both models are converged (10 ms: TetherCage's own default internal step,
1/5 of Vessel's), and the difference of a co-simulation to it is the coupling error plus
the models' own step-size dependence at ``dt``.

One step ``t_k → t_k + h``, unknown ``T̄`` (N), the mean tether tension over the step:

1. the vessel steps with the tether pull ``T̄`` held over the step (the vessel's
   impulse ``T̄·h``); its sheave ends at heave ``h_{k+1}`` and velocity ``v_{k+1}``;
2. the tether's top node follows that sheave path: start heave ``h_k`` and velocity
   ``v_k``, constant acceleration ``(v_{k+1} − v_k)/h`` (so it ends the step at the
   vessel's sheave velocity), and returns its top tension ``T_{k+1}``;
3. the interface equation is the trapezoidal impulse balance
   ``r(T̄) = (T_k + T_{k+1}(T̄))/2 − T̄ = 0``, solved to
   ``tolerance`` (N) by a fixed-point step then secant steps, every trial from both
   models' states at ``t_k`` (restored bit for bit with their ``get_state``/``set_state``).

The converged step is an implicit trapezoidal treatment of the interface force: A-stable
and second order in ``h`` for the coupling; each model keeps its own integrator (the
exponential ETD2RK step for the vessel, HHT-α for the tether). The consistent start is the same as the masters':
the tether hangs in static equilibrium from the sheave and its static top tension is
the vessel's initial-equilibrium tension.

This is not an FMU and needs no FMI: it is the independent, in-process reference the
co-simulation masters of :mod:`harness.runs.coupling` are measured against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters
from models.vessel.hydrodb import HydroDatabase
from models.vessel.vessel_model import VesselModel
from models.vessel.vessel_params import VesselParameters

REFERENCE_STEP = 0.01
"""s, the default step of the reference (see the module docstring)."""

MAX_TRIALS = 30
"""Step evaluations per step at most before the step is declared not converged."""


@dataclass
class ReferenceRun:
    """Samples at ``time[0] = 0 … time[n]`` (s): sheave heave, velocity, acceleration
    (n+1, 3; m, m/s, m/s², up, from the sheave's equilibrium), top tension (N), cage
    heave (m, up, from its static position), vessel pose (n+1, 6; m, rad) and, per step,
    the mean tension the vessel was given (n,) and the root solver's evaluations (n,)."""
    step: float
    time: np.ndarray
    sheave: np.ndarray
    tension: np.ndarray
    cage_heave: np.ndarray
    pose: np.ndarray
    tension_input: np.ndarray
    evaluations: np.ndarray
    static_tension: float


class MonolithicReference:
    """Vessel + tether + cage in one loop (module doc).

    ``vessel_params``/``tether_params``: parameter dataclasses (defaults: the models');
    ``members``: the hull's slender members for Morison drag (VesselModel's);
    ``tolerance`` (N) of the interface residual, default 1e-9 of the static tension."""

    def __init__(self, database: HydroDatabase, vessel_params: VesselParameters | None = None,
                 tether_params: TetherCageParameters | None = None, members=(), tolerance: float | None = None):
        self.tether = TetherCageModel(tether_params)
        self.static_tension = self.tether.top_tension
        self.vessel = VesselModel(database, vessel_params, self.static_tension, members)
        self.tolerance = 1e-9 * abs(self.static_tension) if tolerance is None else float(tolerance)
        self._mean_tensions = [self.static_tension, self.static_tension]

    def _trial(self, mean_tension: float, h: float, start: tuple, states: tuple) -> float:
        """r(T̄) of the step from the saved ``states``; leaves both models at its end."""
        self.vessel.set_state(states[0])
        self.tether.set_state(states[1])
        heave0, velocity0, tension0 = start
        self.vessel.step(h, mean_tension)
        self.tether.step(h, heave0, velocity0, (self.vessel.aframe[1] - velocity0) / h)
        return 0.5 * (tension0 + self.tether.top_tension) - mean_tension

    def step(self, h: float) -> tuple[float, int]:
        """Advance both bodies by ``h`` (s); returns the converged mean tension T̄ (N) and
        the number of step evaluations. RuntimeError if the interface does not converge."""
        start = (self.vessel.aframe[0], self.vessel.aframe[1], self.tether.top_tension)
        states = (self.vessel.get_state(), self.tether.get_state())
        previous, last = self._mean_tensions
        mean_tension = 2.0 * last - previous          # linear predictor
        residual = self._trial(mean_tension, h, start, states)
        trials, last_point = 1, None
        while abs(residual) > self.tolerance:
            if trials == MAX_TRIALS or not math.isfinite(residual):
                raise RuntimeError(f"interface did not converge at t = {self.vessel.time:g} s: "
                                   f"residual {residual:g} N after {trials} trials")
            if last_point is None or residual == last_point[1]:
                step = residual                        # fixed-point step: r'(T̄) ≈ −1
            else:                                      # secant
                step = -residual * (mean_tension - last_point[0]) / (residual - last_point[1])
            last_point = (mean_tension, residual)
            mean_tension += step
            residual = self._trial(mean_tension, h, start, states)
            trials += 1
        self._mean_tensions = [last, mean_tension]
        return mean_tension, trials

    def run(self, duration: float, h: float = REFERENCE_STEP, every: int = 1) -> ReferenceRun:
        """Advance ``duration`` (s) in steps ``h``; record every ``every``-th step."""
        n = int(round(duration / h))
        count = n // every
        time = np.arange(count + 1) * h * every
        sheave, pose = np.empty((count + 1, 3)), np.empty((count + 1, 6))
        tension, cage = np.empty(count + 1), np.empty(count + 1)
        mean_tension, evaluations = np.empty(n), np.empty(n, dtype=int)

        def record(i):
            sheave[i], pose[i] = self.vessel.aframe, self.vessel.pose
            tension[i], cage[i] = self.tether.top_tension, self.tether.cage_heave

        record(0)
        for k in range(n):
            mean_tension[k], evaluations[k] = self.step(h)
            if (k + 1) % every == 0 and (k + 1) // every <= count:
                record((k + 1) // every)
        return ReferenceRun(h, time, sheave, tension, cage, pose, mean_tension, evaluations, self.static_tension)
