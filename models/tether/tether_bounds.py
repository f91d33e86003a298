"""The input bounds of TetherCage: sheave and pay-out inputs far outside what the model
can represent are refused (``InputError`` naming the input; fmi2Error in the FMU) rather
than integrated into numbers that are finite and absurd, or NaN.

The model is a linear-elastic, small-strain tether (tension ``EA·ε``, positions measured
along the unstretched tether, mass per unstretched length) hanging in water below a
sheave near the surface. Each bound is the input at which that picture would break down
on its own, a strain of 1 (the elements doubled in length, where no tether exists and the
linear law and the stretch factor of the drag mean nothing), or the cage leaving the
water. So they lie orders of magnitude beyond any operation (real tethers part at a few
per cent of strain; ships heave metres), and refuse only unit errors, a diverged partner
FMU, a host feeding garbage. For ROPOS at the defaults (1730 m):

* ``ship.heave``, |h| ≤ ``heave`` = the deployed length at the start (1730 m): a sheave
  moved by more than the tether is long would take the cage out of the water.
* ``ship.heave_velocity``, ``winch.payout_rate`` and the pay-out's rate with its position
  re-synchronised (a jump of ``winch.payout`` within one step, or the step before if
  that was longer: ``tether_payout.prepare``), |V| ≤ ``speed`` = the
  speed whose steady drag, cage (the larger of its up and down coefficients) and tether
  (tangential, the whole length at the start), strains the tether by 1:
  √(EA/(C_cage + ½ρ·D·C_DT·L)) = 72.4 m/s; and never above the strain-wave speed
  c = √(EA/m) (3888 m/s), at which a velocity change of the sheave alone strains it by 1
  (ΔT = EA·ΔV/c); a derived velocity (``ship.derive_velocity``) is held to it too.
* ``ship.heave_acceleration`` (or the acceleration estimated from velocity samples),
  |A| ≤ ``acceleration`` = EA/M, M the mass moved with the sheave (tether, cage with its
  larger added mass, point masses, at the start): the inertial load M·A strains the tether
  by 1 (3511 m/s²; 358 g).
* per step, the pay-out may lengthen or shorten the tether by at most one nominal element
  (|R_eff|·H ≤ l_nom, 34.6 m): the split/merge bookkeeping acts between steps, so the top
  element stays below 2.5 l_nom and the strain wave stays resolved as the model's
  discretisation promises (``tether_payout``).

EA is the least axial stiffness of the layout, the lengths those of the start (a pay-out
to a longer tether lowers the true bounds a little; they stay far outside operation).

These bound the inputs only. An input well inside them can still drive a solution the
model does not represent when the integration goes wrong: an abrupt pay-out of 1 m/s at
100 m in 50 elements (1 m/s against 74.6 m/s, 1 cm a step against 2 m) reached 7.5e7 N
(a strain of 1.6) with the cage above the sheave, from the slack/taut switches of
elements far shorter than the step resolves (``tether_kernel.SWITCH_TRANSITS``, now
refined). So the step's solution is held to the same picture (``tether_model._step_core``,
``tether_kernel.incredible``): an element strained beyond 1, or the cage at or above the
sheave, fails the step naming the input that drove it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.tether.tether_layout import TetherLayout
from models.tether.tether_params import TetherCageParameters


@dataclass(frozen=True)
class InputBounds:
    """The largest magnitudes accepted (SI; module docstring)."""

    heave: float            # sheave heave, m
    speed: float            # sheave velocity, pay-out rate, m/s
    acceleration: float     # sheave acceleration, m/s²


def input_bounds(params: TetherCageParameters, layout: TetherLayout) -> InputBounds:
    """The ``InputBounds`` of the tether ``layout`` with the cage of ``params`` (module docstring)."""
    ea = float(np.min(layout.axial_stiffness))
    c = float(np.min(np.sqrt(layout.axial_stiffness / layout.mass_per_length)))
    cage_drag = params.cage_drag * max(params.wake_drag_factor_down, params.wake_drag_factor_up)
    tether_drag = float(np.sum(0.5 * params.water_density * layout.diameter * layout.drag_coefficient
                               * layout.length))
    drag = cage_drag + tether_drag
    speed = min(c, math.sqrt(ea / drag)) if drag > 0.0 else c
    mass = (float(np.sum(layout.mass_per_length * layout.length)) + float(np.sum(layout.point_mass))
            + params.cage_mass + params.rov_mass + max(0.0, params.wake_added_mass_down, params.wake_added_mass_up))
    return InputBounds(heave=layout.total_length, speed=speed, acceleration=ea / mass)

