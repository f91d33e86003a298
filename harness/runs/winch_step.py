"""Winch.fmu stepped over a run's communication steps, as both hosts with a winch drive it
(:mod:`harness.runs.winch_runner`, TetherCage + Winch from a ship-motion record, and the
coupled masters of :mod:`harness.runs.coupling`).

Per communication step ``k`` (time ``t_k``, step ``dt``) the winch holds over the step the
sheave's heave state it is given (``aframe.heave`` [m, up], ``aframe.heave_velocity``
[m/s], ``aframe.heave_acceleration`` [m/s²]), the load on its drum (``tension.top`` [N])
and the programme's commands for step ``k`` (inputs of
:data:`fmu_src.interface.WINCH_COMMANDS`); every output is recorded at ``t_{k+1}``.
What the tether is given of the winch's pay-out follows the host's treatment of the
sheave (:meth:`WinchStepper.step`).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from fmu_src.interface import PAYOUT, SHEAVE, WINCH_TENSION_IN
from harness.runs.fmi_slave import OutputRecord, Slave

class WinchStepper:
    """Winch.fmu (``slave``, not yet instantiated) over ``n`` communication steps of ``dt``
    [s] from ``start_time`` [s]: initialised with ``parameters`` (by name), the sheave state
    ``sheave`` (3 values), the load ``tension`` [N] and the commands' first values.

    ``commands``: by Winch input name, the programme's value held over each step (at least
    ``n`` values; none: the inputs keep their start values). :attr:`record` holds every
    output at the communication points (row ``k + 1`` after step ``k``; a step taken again
    from the same ``k``, the iterative master's trial, overwrites it), :attr:`payout` and
    :attr:`rate` its pay-out [m, + pays out] and rope speed [m/s] columns."""

    def __init__(self, slave: Slave, parameters: Mapping[str, object], commands: Mapping[str, np.ndarray],
                 sheave, tension: float, n: int, dt: float, start_time: float = 0.0) -> None:
        self.fmu, self.dt = slave.fmu, dt
        self.names = list(commands)
        self.commands = np.column_stack([commands[name] for name in self.names]) if commands else np.empty((n, 0))
        first = {name: float(values[0]) for name, values in commands.items() if len(values)}
        slave.initialise(parameters, {**dict(zip(SHEAVE, sheave)), WINCH_TENSION_IN: tension, **first}, start_time)
        self.inputs = slave.vr([*SHEAVE, WINCH_TENSION_IN, *self.names])
        self.record = OutputRecord(slave, n + 1)
        self.record.read(0)
        self.payout, self.rate = (self.record.column(name) for name in PAYOUT)

    def step(self, k: int, t: float, sheave, tension: float, tether_sees: str) -> list[float]:
        """Step ``k`` from ``t`` [s] with the sheave state ``sheave`` and the load
        ``tension`` held over it; returns the pay-out and its rate for the tether
        (``tether_sees``): ``"start"`` the winch's at the start of the step (a Jacobi
        exchange), ``"end"`` at its end (one to one after the winch's step), ``"path"`` the
        pay-out at the start with the step's mean rate ``(p(t+dt) - p(t)) / dt``, so that
        the tether ends the step at the winch's end pay-out."""
        self.fmu.setReal(self.inputs, [*sheave, tension, *self.commands[k]])
        self.fmu.doStep(t, self.dt)
        self.record.read(k + 1)
        if tether_sees == "start":
            return [self.payout[k], self.rate[k]]
        if tether_sees == "end":
            return [self.payout[k + 1], self.rate[k + 1]]
        return [self.payout[k], (self.payout[k + 1] - self.payout[k]) / self.dt]
