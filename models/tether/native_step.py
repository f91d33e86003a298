"""TetherCage.fmu's native step: ``TetherCageModel.step`` as a C function over the model's
arrays, for the FMU's entry library (``fmu_src/native_path.c``), which calls it without
entering Python (``fmu_src/native_path.py`` registers it).

``native_step(arrays, ints, t, h)`` (C: ``int32_t (double **, int64_t *, double, double)``)
takes one communication step of ``h`` s from ``t`` with the inputs in ``arrays[0]`` and
returns 0 when it declines (nothing changed; the FMU's Python ``do_step`` then takes the
step and raises or warns as it always does), else ``DONE`` plus the step's warning
status shifted left by one (the pay-out inputs' mismatch, the first Newton failure, the
velocity check's failed window: the warnings the slave then logs,
``TetherCageModel.step_warnings``). It runs the code ``TetherCageModel.step`` runs: with
a pay-out input non-zero or a pay-out under way (``pay[PAY_ACTIVE]``) the pay-out's
preparation ``tether_model.payout_preparation``, then ``tether_model.full_step``, so the
two paths give the same bits. It declines:

* a step size that is not > 0 and at most ``largest_step``, a non-finite input the model does not use
  (``ship.heave_velocity`` when derived, ``ship.heave_acceleration`` when estimated) or
  uses (the acceleration), an input beyond its bounds, a solve that is not finite;
* a pay-out input the preparation refuses, and a step before which the top element must
  be split or merged (``tether_payout.RESIZE``: the element count and the arrays change,
  Python's ``tether_payout.prepare_step`` does it). Both are found before anything
  changed. A step whose solve fails after its pay-out's preparation declines with the
  preparation made but for the last rate input (``pay[PAY_INPUT_RATE]``, put back):
  Python's preparation of the same step then finds the same figures and changes
  nothing more (the frame's rate is already the step's), so the same error.

``arrays``: ``inputs`` (``IN_*``: ship.heave m, ship.heave_velocity m/s,
ship.heave_acceleration m/s², winch.payout m, winch.payout_rate m/s; up, SI), ``outputs``
(after a step: the six ``real_outputs``, ``deployed_length``, ``snap_count``,
``newton_failures``, ``slack`` as 1.0/0.0), ``constants`` (``C_*``: solver.max_step s, the largest step s
(``TetherCageModel.largest_step``), the deployed length at the start m, the cage node's static displacement then m), then
``TetherCageModel.step_arrays()``, then the pay-out's constants and report
(``TetherCageModel.payout_constants``, ``payout_report``: ``tether_payout.G_*``, ``R_*``). ``ints`` (``INT_*``): the element count N, derive the
velocity (0/1), take the acceleration input (0/1), the length of ``backup``.
"""
from __future__ import annotations

import functools
import math

import numpy as np
from numba import carray

from models.jit import native_step_cfunc
from models.tether import tether_kernel as K
from models.tether.cage_wake import RING_LENGTH
from models.tether.sheave_inputs import N_REPORT, N_SHEAVE
from models.tether import tether_payout
from models.tether.tether_model import (_FIRST_NEWTON_FAILURE, _N_PRM, PAYOUT_MISMATCH, VELOCITY_MISMATCH, full_step,
                                        payout_preparation)

IN_HEAVE, IN_VELOCITY, IN_ACCELERATION, IN_PAYOUT, IN_PAYOUT_RATE = range(5)
N_INPUTS = 5
N_REAL_OUTPUTS, N_OUTPUTS = 7, 10
C_MAX_STEP, C_LARGEST_STEP, C_LENGTH, C_BOTTOM = range(4)
N_CONSTANTS = 4
INT_N, INT_DERIVE, INT_MEASURED, INT_BACKUP = range(4)
N_INTS = 4
DONE = 1


def _native_step(arrays, ints, t, h):
    n = ints[INT_N]
    inputs = carray(arrays[0], N_INPUTS)
    outputs = carray(arrays[1], N_OUTPUTS)
    constants = carray(arrays[2], N_CONSTANTS)
    u, v, a, force = (carray(arrays[3], n + 1), carray(arrays[4], n + 1), carray(arrays[5], n + 1),
                      carray(arrays[6], n + 1))
    tens, el = carray(arrays[7], n), carray(arrays[8], (4, n))
    fext, mdiag, moff = carray(arrays[9], n + 1), carray(arrays[10], n + 1), carray(arrays[11], n)
    prm, parcels, st = carray(arrays[12], _N_PRM), carray(arrays[13], (4, RING_LENGTH)), carray(arrays[14], K.N_ST)
    wk, host, pay = carray(arrays[15], (K.N_WK, n + 1)), carray(arrays[16], 7), carray(arrays[17], K.N_PAY)
    last, backup = carray(arrays[18], 6), carray(arrays[19], ints[INT_BACKUP])
    sheave, report = carray(arrays[20], N_SHEAVE), carray(arrays[21], N_REPORT)
    heave, velocity, acceleration = inputs[IN_HEAVE], inputs[IN_VELOCITY], inputs[IN_ACCELERATION]
    derive, measured = ints[INT_DERIVE] != 0, ints[INT_MEASURED] != 0
    if not 0.0 < h <= constants[C_LARGEST_STEP] or not math.isfinite(acceleration) or (derive and not math.isfinite(velocity)):
        return 0
    payout, rate = inputs[IN_PAYOUT], inputs[IN_PAYOUT_RATE]
    input_rate = pay[K.PAY_INPUT_RATE]
    prepared = 0
    if payout != 0.0 or rate != 0.0 or pay[K.PAY_ACTIVE] != 0.0:
        prepared = payout_preparation(h, payout, rate, False, prm, host, carray(arrays[22], tether_payout.N_CONSTANTS),
                                      carray(arrays[23], tether_payout.N_REPORT), u, v, el, fext, mdiag, moff, st,
                                      force, tens, wk, pay)
        if prepared != 0 and prepared != tether_payout.MISMATCH:
            return 0
    status = full_step(h, constants[C_MAX_STEP], heave, 0.0 if derive else velocity,
                       acceleration if measured else math.nan, 1.0 if derive else 0.0, constants[C_LENGTH],
                       constants[C_BOTTOM], u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels, st, wk, host,
                       pay, last, backup, sheave, report)
    core = status & ~VELOCITY_MISMATCH
    if core != 0 and core != _FIRST_NEWTON_FAILURE:
        pay[K.PAY_INPUT_RATE] = input_rate
        return 0
    for i in range(6):
        outputs[i] = last[i]
    outputs[6] = constants[C_LENGTH] + pay[K.PAY_OFFSET]
    outputs[7] = st[K.S_SNAPS]
    outputs[8] = st[K.S_NEWTON_FAIL]
    outputs[9] = 1.0 if st[K.S_SLACK] > 0.0 else 0.0
    if prepared == tether_payout.MISMATCH:
        status |= PAYOUT_MISMATCH
    return DONE | (status << 1)


@functools.lru_cache(maxsize=None)
def native_step():
    """The compiled C function (``models.jit.native_step_cfunc``), compiled at the first
    call (its ``.address`` is what the entry library calls)."""
    return native_step_cfunc(_native_step)


def warnings_status(code: int) -> int:
    """``full_step``'s status of a native step's ``code`` (the warnings it returned)."""
    return code >> 1


def arguments(model, inputs: np.ndarray, outputs: np.ndarray, derive: bool, measured: bool) -> tuple:
    """``native_step``'s arrays and ints for ``model`` (see the module docstring)."""
    constants = np.array([model.params.max_step, model.largest_step, *model.output_constants])
    ints = np.array([model.n_elements, derive, measured, model.backup.size], dtype=np.int64)
    return (inputs, outputs, constants) + model.step_arrays() + (model.payout_constants, model.payout_report), ints
