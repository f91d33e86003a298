"""TetherCageModel: the vertically tethered cage driven by the ship's sheave motion.

Interface conventions (what the FMU and the harness see):

* inputs per step: sheave heave ``h`` (m, **up**), heave velocity (m/s, up) and,
  optionally, heave acceleration (m/s², up). Internally z is positive down (docs/model.md),
  so ``Z = −h``. When no acceleration is given it is estimated from successive velocity
  samples, ``A_n = (V_n − V_{n−1})/h_{n−1}`` (a half-step lag; A = 0 on the first step).
  When no velocity is given either (``step(…, heave_velocity=None)``, the FMU's
  ``ship.derive_velocity``) it is derived from successive heave samples
  (``sheave_inputs.heave_rate``, second order; V = 0 on the first step, first order on the second).
* the velocity input is checked against the heave input (``step`` only; ``sheave_inputs``): over windows of
  ``VELOCITY_CHECK_WINDOW`` s, the trapezoidal time integral of the velocity samples
  must follow the heave samples within ``VELOCITY_CHECK_RELATIVE`` of the window's heave
  range plus ``VELOCITY_CHECK_ABSOLUTE``. A host that connects the heave only (velocity
  left at 0) otherwise moves the tether rigidly with the ship: static tension, silently
  wrong. The first failed window, and the first Newton failure of the solver, are
  returned by ``step`` as warnings (once per run).
* Within a communication step ``[t, t+H]`` the sheave follows the consistent path
  ``V(τ) = V_n + A_n·τ`` with ``A_n`` held. The tether is solved in the frame moving with
  the sheave, so the sheave's *position* never enters the dynamics — only its velocity
  (drag) and acceleration (inertia). A host holding inputs piecewise constant therefore
  injects no displacement jumps (no ringing); the heave input only offsets the outputs.
  Order in the internal step h (communication step = h, smooth motion, 8 → 1 ms,
  tests/test_tether_order.py): second order when ``A_n`` is the step's mean acceleration
  ``(V_{n+1} − V_n)/H`` (the path through the velocity samples; top tension 1.7e-4 →
  2.8e-6 of max|T − T₀|); first order when it is the value at the start of the step (a
  forcing lagging by H/2: 3.3e-3 → 4.0e-4) or the estimate above (lagging by H: 6.5e-3
  → 8.1e-4), inherent in those inputs. The top tension's inertia share m₀·A_n of the
  held top node is first order too (m₀·jerk·H/2; ROPOS' 52 kg in 2 m 8 s heave: 0.2 N at
  8 ms, 0.025 N at 1 ms).
* outputs (after a step, at t + H): ``top_tension`` (N, force of the tether on the
  sheave, + pulling it down: the reaction of the held top node, including that node's
  share of the tether's weight, drag and inertia), ``cage_tension`` (T(L) of eq. 11, N,
  from the cage's equation of motion; 0 while the last element is slack), ``cage_depth``
  (m below the sheave), ``cage_heave``/``_velocity``/``_acceleration`` (up, from the
  static equilibrium position at the start: a lowering by ΔL makes the heave about
  −ΔL), ``deployed_length`` (m, unstretched: ``tether.length`` plus the pay-out),
  ``slack`` (some element slack now), ``snap_count``
  (snap loads so far, :mod:`models.tether.snap_load`: the cage tension, after falling below
  1 % of its static value, back at 25 % of it within a rise of at least 5 static tensions
  per second, taken at the end of each step; a snap load within one strain-wave round trip
  2L/c of the previous one is its echo, not a new one; L the deployed length each step or
  ``run`` starts from, as the state holds it).

* pay-out (launch and recovery, ``tether_payout``): per step, ``payout`` (m, unstretched
  tether paid out since the start, + lengthens the deployed tether; the FMU's
  ``winch.payout``) and ``payout_rate`` (m/s, + pays out; ``winch.payout_rate``), values
  at the start of the step: the rate is held over the step and the position
  re-synchronises (the pay-out at the end of the step is ``payout + payout_rate·H``; a
  step shorter than the one before makes its share of the correction, ``tether_payout``).
  The frame then moves with the material at the sheave (sheave velocity + pay-out
  rate), the top element lengthens, and is split or merged to keep the element lengths
  within bounds (the element count, ``n_elements``, follows the deployed length). Both
  0 from the start on: the fixed length, bit for bit. ``run`` holds the deployed length.

The model starts in the exact static equilibrium of the discrete model (stretched
positions from the static tension profile), so zero input gives a stationary solution.
"""
from __future__ import annotations

import functools
import io
import math

import numba
import numpy as np

from models.tether import tether_kernel as K
from models.tether.cage_wake import RELEASES_PER_DECAY_TIME, new_parcels
from models.errors import InputError, ModelInputError, StepError
from models.state_check import STATE, checked_arrays
from models.jit import njit
from models.tether import tether_payout
from models.tether.tether_bounds import input_bounds
from models.tether.tether_layout import TetherLayout
from models.tether.tether_params import MIN_MAX_STEP, TetherCageParameters
from models.tether.sheave_inputs import (N_REPORT, N_SHEAVE, R_ELAPSED, R_TOLERANCE, check_velocity,
                                         derived_velocity, remember, restart_check)

NEWTON_TOLERANCE = 1e-7
"""Newton stops when every nodal force residual is below this fraction of the static top
tension (the in-water weight of tether and cage: 8.7e-3 N for ROPOS at 1730 m).

A force, not a displacement: a residual r left at a node acts on it as a spurious load r
for the step, whatever the step. A displacement tolerance δu allows r ≈ δu·m/(β·h²),
which grows as 1/h² (1e-9 m at the 7.8 t cage node: 0.49 N at 8 ms, 31 N at 1 ms; driven
by a smooth sheave motion the top tension then stopped converging below 2 ms, at 6.6e-5 of
its dynamic range at 1 ms and 3.4e-4 at 0.5 ms; with this tolerance 2.0e-5 and 5.8e-6)."""

NEWTON_MAX_ITER = 30

MAX_SUBSTEPS = 100_000
"""Most internal steps (of ``solver.max_step``) one ``step`` or ``run`` step takes: the
largest step is ``MAX_SUBSTEPS·solver.max_step`` (1000 s at the default 10 ms; a
fraction of a second of CPU at ROPOS's 50 elements), a longer one is refused. Without
the bound a 1e6 s step ran for minutes and could not be stopped."""

WAKE_MIN_SPEED = 1e-3
"""No wake parcels are released while the cage moves slower than this (m/s)."""

_STATE_ARRAYS = ("u", "v", "a", "force", "tens", "parcels", "st", "host", "sheave", "el", "fext", "mdiag", "moff",
                 "pay")
_NODE_ARRAYS = ("u", "v", "a", "force", "fext", "mdiag")     # N + 1 values; (N,): tens, moff; (4, N): el
# host scalars: time, previous input velocity (up), its step, previous-input flag,
# heave/velocity/acceleration of the sheave at the end of the last step (up)
_H_TIME, _H_PREV_V, _H_PREV_STEP, _H_HAS_PREV, _H_HEAVE, _H_VEL, _H_ACC = range(7)

# bound once for the per-step path (``TetherCageModel.step``, ``integer_outputs``)
_isfinite = math.isfinite
_NAN = math.nan
_S_NEWTON_FAIL, _S_SNAPS = K.S_NEWTON_FAIL, K.S_SNAPS
_PAY_OFFSET, _PAY_RATE, _PAY_ACTIVE = K.PAY_OFFSET, K.PAY_RATE, K.PAY_ACTIVE


REAL_OUTPUT_NAMES = ("tension.top", "tension.cage", "cage.depth", "cage.heave", "cage.heave_velocity",
                     "cage.heave_acceleration")
"""The FMU names of ``TetherCageModel.real_outputs``, in its order (the step's errors name them)."""


def _beyond(value: float, bound: float, unit: str, why: str = "") -> str:
    """The text of an input ``value`` outside ±``bound`` (``unit``), for the reason ``why``."""
    if not _isfinite(value):
        return f"must be finite, got {value!r}"
    because = f" ({why})" if why else ""
    return (f"{value:g} {unit} is beyond the ±{bound:.4g} {unit} the model can represent{because}; "
            "check its units and where it comes from")


def sheave_acceleration(velocity, previous_velocity, previous_step):
    """Backward-difference estimate of the sheave acceleration (m/s²) from velocity samples."""
    return (velocity - previous_velocity) / previous_step


# prm entries after the kernel's: the input bounds (tether_bounds), read by _step_core
_P_HEAVE_MAX, _P_SPEED_MAX, _P_ACCELERATION_MAX = K.N_PRM, K.N_PRM + 1, K.N_PRM + 2
_N_PRM = K.N_PRM + 3

# _step_core's status: 0 fine; the first Newton failure (a warning); an input out of its
# bounds (nothing changed); a solution outside the model (an element strained beyond 1,
# the cage above the sheave: _OUTSIDE + tether_kernel.incredible's value), a slack/taut
# switch no substep of MIN_MAX_STEP resolves, an output or (from _SOLVE_FAILED +
# substep) the solve not finite (the state restored to the one before the step)
_FIRST_NEWTON_FAILURE, _BAD_HEAVE, _BAD_VELOCITY, _BAD_ACCELERATION, _UNRESOLVED = range(1, 6)
_OUTSIDE = 5
_OVERSTRAINED, _CAGE_ABOVE_SHEAVE = _OUTSIDE + K.OVERSTRAINED, _OUTSIDE + K.CAGE_ABOVE_SHEAVE
_BAD_OUTPUT = 10
_SOLVE_FAILED = 100


def _backup_size(n: int) -> int:
    """Length of ``K.keep``'s backup array for N = ``n`` elements."""
    return 4 * (n + 1) + n + K.N_ST + 7 + K.N_PAY + new_parcels().size + 10


@njit
def _step_core(step_size, step_size_squared, max_step, heave, velocity, acceleration, length, bottom,
               u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels, st, wk, host, pay, out, backup):
    """The compiled part of ``TetherCageModel.step``: the sheave acceleration (given, or,
    ``acceleration`` NaN, the backward difference of the velocity samples,
    :func:`sheave_acceleration`, 0 on the first step), the substeps (``_substeps``), the
    kernel's ``advance`` (the frame moving with the sheave plus the pay-out rate
    ``pay[PAY_RATE]``, held over the step), the host scalars, and the six Real outputs
    after the step into ``out`` (as ``TetherCageModel.real_outputs``; ``length``,
    ``bottom``: its constants). Without pay-out (rate and offset 0) the arithmetic of
    the fixed length, bit for bit.
    The same arithmetic in the same order as the Python it replaced (``step_size_squared``
    is the caller's ``step_size ** 2``), so bit for bit its results; compiled because
    NumPy scalar access from Python (``host``, ``st``, the outputs) costs ~0.1 µs an
    element, and there were ten a step.

    Checks, here so that they stay with the step wherever it runs: the heave, the
    velocity and the acceleration against their bounds (``prm[_P_*_MAX]``,
    ``tether_bounds``; NaN and inf fail them too): status ``_BAD_*``, nothing changed.
    A solve that is not finite (``K.advance``'s substep) or an output that is not
    (``_BAD_OUTPUT`` + its index in ``out``) puts everything back as it was before the
    step (``K.keep`` into ``backup``, ``_backup_size``), and so does a solution the model
    cannot represent (``K.incredible``: an element strained beyond 1, the cage at or
    above the sheave; status ``_OUTSIDE`` + its value), finite but garbage. Otherwise
    returns ``_FIRST_NEWTON_FAILURE`` when the solver's first Newton failure happened in
    this step, else 0.

    The substeps are refined where a slack/taut switch asks (``K.advance_resolved``); a
    step that would need substeps below ``MIN_MAX_STEP`` fails (``_UNRESOLVED``, the
    state restored). A step that needs none takes the arithmetic it took before, bit for
    bit."""
    if not abs(heave) <= prm[_P_HEAVE_MAX]:
        return _BAD_HEAVE
    if not abs(velocity) <= prm[_P_SPEED_MAX]:
        return _BAD_VELOCITY
    if acceleration == acceleration:
        acc = acceleration
    elif host[_H_HAS_PREV] == 0.0:
        acc = 0.0
    else:
        acc = (velocity - host[_H_PREV_V]) / host[_H_PREV_STEP]
    if not abs(acc) <= prm[_P_ACCELERATION_MAX]:
        return _BAD_ACCELERATION
    K.keep(False, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
    n_sub = math.ceil(step_size / max_step - 1e-9)
    if n_sub < 1:
        n_sub = 1
    dt = step_size / n_sub
    failures = st[K.S_NEWTON_FAIL]
    rate = pay[_PAY_RATE]
    failed = K.advance_resolved(n_sub, dt, -velocity if rate == 0.0 else rate - velocity, -acc, rate, u, v, a,
                                force, tens, el, fext, mdiag, moff, prm, parcels, st, wk, pay, host, backup)
    if failed < 0:
        return _UNRESOLVED
    if failed:
        K.keep(True, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
        return _SOLVE_FAILED + failed
    host[_H_TIME] += step_size
    host[_H_PREV_V] = velocity
    host[_H_PREV_STEP] = step_size
    host[_H_HAS_PREV] = 1.0
    host[_H_HEAVE] = heave + velocity * step_size + 0.5 * acc * step_size_squared
    host[_H_VEL] = velocity + acc * step_size
    host[_H_ACC] = acc
    n = tens.shape[0]
    out[0] = st[K.S_TOP]
    out[1] = st[K.S_CAGE_T]
    out[2] = length + pay[_PAY_OFFSET] + u[n]
    out[3] = host[_H_HEAVE] - ((u[n] - bottom) + pay[_PAY_OFFSET])
    out[4] = host[_H_VEL] - (v[n] + rate)
    out[5] = host[_H_ACC] - a[n]
    for i in range(6):
        if out[i] - out[i] != 0.0:
            K.keep(True, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
            return _BAD_OUTPUT + i
    outside = K.incredible(u, el, length + pay[_PAY_OFFSET])
    if outside:
        K.keep(True, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
        return _OUTSIDE + outside
    return _FIRST_NEWTON_FAILURE if failures == 0.0 and st[K.S_NEWTON_FAIL] > 0.0 else 0


VELOCITY_MISMATCH = 1 << 24
"""Bit of ``full_step``'s status: the velocity check's window failed (the first time)."""


@njit
def full_step(step_size, max_step, heave, velocity, acceleration, derive, length, bottom, u, v, a, force, tens, el,
              fext, mdiag, moff, prm, parcels, st, wk, host, pay, out, backup, sheave, report):
    """The compiled step of ``TetherCageModel.step`` after the pay-out's preparation (run
    by ``step`` and by the FMU's native step, ``native_step``, so both give the same
    bits): the sheave velocity derived from the heave samples (``derive`` ≠ 0;
    ``velocity`` is then ignored, ``sheave_inputs.derived_velocity``), ``_step_core``,
    then the check of the velocity input against the heave input
    (``sheave_inputs.check_velocity``; a new window when derived) and the sample pushed
    into the history. Returns ``_step_core``'s status; a status other than 0 and
    ``_FIRST_NEWTON_FAILURE`` changed nothing; ``VELOCITY_MISMATCH`` added when the
    check's window failed (its figures in ``report``)."""
    if derive != 0.0:
        velocity = derived_velocity(sheave, heave)
    status = _step_core(step_size, step_size * step_size, max_step, heave, velocity, acceleration, length, bottom,
                        u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels, st, wk, host, pay, out, backup)
    if status != 0 and status != _FIRST_NEWTON_FAILURE:
        return status
    if derive != 0.0:
        restart_check(sheave, heave)
    elif check_velocity(sheave, heave, velocity, report):
        status |= VELOCITY_MISMATCH
    remember(sheave, heave, velocity, step_size)
    return status


PAYOUT_MISMATCH = 1 << 23
"""Bit of a step's warning status (``step_warnings``): the pay-out inputs' position/rate
mismatch warning is due (``tether_payout.prepare``'s ``MISMATCH``)."""


@njit
def payout_preparation(step_size, payout, rate, resized, prm, host, constants, report, u, v, el, fext, mdiag, moff,
                       st, force, tens, wk, pay):
    """``tether_payout.prepare`` with the model's speed bound and the sheave's motion at the
    end of the last step (``host``): the pay-out's preparation of a step, run by
    ``TetherCageModel.prepare_payout`` (the Python path) and by the FMU's native step, so
    both give the same bits; the last step's size for the re-synchronisation (0 before
    the first step)."""
    previous_step = host[_H_PREV_STEP] if host[_H_HAS_PREV] != 0.0 else 0.0
    return tether_payout.prepare(step_size, payout, rate, prm[_P_SPEED_MAX], resized, host[_H_VEL], host[_H_ACC],
                                 previous_step, constants, report, u, v, el, fext, mdiag, moff, prm, st, force, tens,
                                 wk, pay)


_full_step_entry = None
"""``full_step``'s compiled entry point for float64 scalars and the model's arrays (see
``_full_step_compiled``)."""


def _full_step_compiled(model) -> object:
    """The compiled entry point of ``full_step`` for eight float64 scalars and ``model``'s
    arrays (``Dispatcher.compile``: the cached code). numba's dispatcher works out the
    types of all 27 arguments on every call, 0.45 µs here; the model's arrays are
    C-contiguous float64 from construction on (a split or merge of the top element and
    ``set_state`` replace them by arrays of the same type), and the entry point takes any
    real scalar as a float64, as the code does with it."""
    global _full_step_entry
    _full_step_entry = full_step.compile(tuple(numba.typeof(x) for x in (0.0,) * 8 + model.step_arrays()))
    return _full_step_entry


class TetherCageModel:
    """Lumped-mass tether + cage (+ wake), HHT-α integration; see the module docstring."""

    def __init__(self, params: TetherCageParameters | None = None, layout: TetherLayout | None = None):
        self.params = params if params is not None else TetherCageParameters()
        self.params.validate()
        self.largest_step = MAX_SUBSTEPS * self.params.max_step
        """The largest step (s) ``step`` and ``run`` take (``MAX_SUBSTEPS``)."""
        self.layout = layout if layout is not None else TetherLayout.uniform(self.params)
        p, lay = self.params, self.layout
        n = lay.elements
        self.n_elements = n
        self.cage_mass = p.cage_mass + p.rov_mass
        self.bottom_weight = p.cage_weight + p.rov_weight
        self._eta = self._kelvin_voigt_eta()
        self.prm = np.zeros(_N_PRM)
        self.prm[K.P_W_CAGE] = self.bottom_weight
        self.prm[K.P_C_DOWN] = p.cage_drag * p.wake_drag_factor_down
        self.prm[K.P_C_UP] = p.cage_drag * p.wake_drag_factor_up
        self.prm[K.P_M_CAGE] = self.cage_mass
        self.prm[K.P_DM_DOWN] = p.wake_added_mass_down
        self.prm[K.P_DM_UP] = p.wake_added_mass_up
        self.prm[K.P_ALPHA] = p.hht_alpha
        self.prm[K.P_TOL] = NEWTON_TOLERANCE * (self.bottom_weight + float(np.sum(lay.point_weight))
                                                 + float(np.sum(lay.weight_per_length * lay.length)))
        self.prm[K.P_MAX_ITER] = NEWTON_MAX_ITER
        self.prm[K.P_WAKE_ON] = 1.0 if p.wake_enabled else 0.0
        self.prm[K.P_TAU] = p.wake_decay_time
        self.prm[K.P_CONTACT] = p.wake_contact_length
        self.prm[K.P_RELEASE] = p.wake_decay_time / RELEASES_PER_DECAY_TIME
        self.prm[K.P_V_MIN] = WAKE_MIN_SPEED
        self.prm[K.P_WAKE_MODEL] = p.wake_model
        self.prm[K.P_WAKE_GAIN] = p.wake_lee_force_coefficient
        self.prm[K.P_SNAP_MERGE] = self.round_trip_time()
        self.prm[K.P_WAVE_SPEED] = float(np.max(np.sqrt(lay.axial_stiffness / lay.mass_per_length)))
        tether_payout.top_parameters(lay, self._eta, p.water_density, p.consistent_mass, self.prm)
        self.payout_geometry = tether_payout.payout_geometry(p, lay, self.prm[K.P_SNAP_MERGE])
        self.payout_constants = tether_payout.constants_array(self.payout_geometry)
        self.payout_report = np.zeros(tether_payout.N_REPORT)
        """The figures of the last pay-out preparation (``tether_payout.R_*``), for its messages."""
        self.bounds = input_bounds(p, lay)
        self.prm[[_P_HEAVE_MAX, _P_SPEED_MAX, _P_ACCELERATION_MAX]] = (self.bounds.heave, self.bounds.speed,
                                                                      self.bounds.acceleration)
        self.static_displacement = lay.static_displacements(self.bottom_weight)
        self.reset()

    # ------------------------------------------------------------------ set-up
    def _discretise(self) -> None:
        """The element and nodal arrays of the layout (the deployed length at the start)."""
        p, lay = self.params, self.layout
        n = self.n_elements = lay.elements
        self.el = np.empty((4, n))
        self.el[0] = lay.axial_stiffness / lay.length
        self.el[2] = 0.5 * p.water_density * lay.diameter * lay.drag_coefficient * lay.length
        self.el[3] = 1.0 / lay.length
        self.mdiag, self.moff = self._mass_matrix()
        self.el[1] = self._eta / lay.length
        self.fext = lay.point_weight.copy()
        half_w = 0.5 * lay.weight_per_length * lay.length
        self.fext[:-1] += half_w
        self.fext[1:] += half_w
        self.fext[-1] += self.bottom_weight
        self.allocate_work(n)

    def _mass_matrix(self):
        lay = self.layout
        ml = lay.mass_per_length * lay.length
        mdiag = lay.point_mass.copy()
        moff = np.zeros(lay.elements)
        if self.params.consistent_mass:
            mdiag[:-1] += ml / 3.0
            mdiag[1:] += ml / 3.0
            moff[:] = ml / 6.0
        else:
            mdiag[:-1] += ml / 2.0
            mdiag[1:] += ml / 2.0
        mdiag[-1] += self.cage_mass
        return mdiag, moff

    def fundamental_frequency(self) -> float:
        """Lowest axial natural frequency (rad/s) of the discrete tether + cage at the deployed
        length of the start (the layout's), top held (lumped mass)."""
        lay = self.layout
        k = lay.axial_stiffness / lay.length
        ml = lay.mass_per_length * lay.length
        m = lay.point_mass[1:].copy()
        m[:-1] += 0.5 * (ml[:-1] + ml[1:])
        m[-1] += 0.5 * ml[-1] + self.cage_mass
        diag = np.append(k[:-1] + k[1:], k[-1]) / m
        off = -k[1:] / np.sqrt(m[:-1] * m[1:])
        # NumPy's dense symmetric solver (N is at most a few hundred here, once per
        # construction): scipy.linalg's tridiagonal one would cost ~0.2 s of import at every load.
        return math.sqrt(np.linalg.eigvalsh(np.diag(diag) + np.diag(off, 1) + np.diag(off, -1))[0])

    def round_trip_time(self) -> float:
        """Strain-wave round trip sheave → cage → sheave, 2·Σ l_i/c_i (s), c = √(EA/m), at the
        deployed length of the start (the layout's)."""
        lay = self.layout
        return float(2.0 * np.sum(lay.length / np.sqrt(lay.axial_stiffness / lay.mass_per_length)))

    def _kelvin_voigt_eta(self) -> np.ndarray:
        """η_i (N·s) so that the fundamental mode has ``tether.damping_ratio`` (η = 2ζ·EA/ω₁)."""
        zeta = self.params.damping_ratio
        if zeta == 0.0:
            return np.zeros(self.n_elements)
        return 2.0 * zeta * self.layout.axial_stiffness / self.fundamental_frequency()

    def reset(self, heave: float = 0.0) -> None:
        """Put the model at rest in static equilibrium with the sheave at ``heave`` (m, up), the
        deployed length that of the start (``tether.length``, the layout's)."""
        self._discretise()
        n = self.n_elements
        self.pay = np.zeros(K.N_PAY)
        self.pay[K.PAY_TOP] = self.layout.length[0]
        self._set_snap_window()
        self.u = self.static_displacement.copy()
        self.v = np.zeros(n + 1)
        self.a = np.zeros(n + 1)
        self.force = np.zeros(n + 1)
        self.tens = np.zeros(n)
        self.parcels = new_parcels()
        self.st = np.zeros(K.N_ST)
        self.st[K.S_SINCE_SNAP] = np.inf
        self.host = np.zeros(7)
        self.host[_H_HEAVE] = heave
        self.sheave = np.zeros(N_SHEAVE)
        self.report = np.zeros(N_REPORT)
        K.settle_forces(self.u, self.v, self.el, self.fext, self.mdiag, self.moff, self.prm,
                        self.force, self.tens, self.wk)
        K.advance(0, 0.0, 0.0, 0.0, 0.0, self.u, self.v, self.a, self.force, self.tens, self.el, self.fext,
                  self.mdiag, self.moff, self.prm, self.parcels, self.st, self.wk, self.pay, 1)

    def allocate_work(self, n: int) -> None:
        """The work arrays for ``n`` elements (the kernel's ``wk``, the step's ``backup``,
        ``K.keep``); ``n_elements`` becomes ``n``."""
        self.n_elements = n
        self.wk = np.zeros((K.N_WK, n + 1))
        self.backup = np.empty(_backup_size(n))

    def _series_arrays(self) -> tuple:
        """The model's arrays in the order ``tether_kernel.advance_series`` takes them."""
        return (self.u, self.v, self.a, self.force, self.tens, self.el, self.fext, self.mdiag, self.moff, self.prm,
                self.parcels, self.st, self.wk, self.pay)

    def refresh_forces(self) -> None:
        """Forces and tensions of the current state, the frame moving as at the end of the
        last step plus the pay-out rate (the forces a step starts from, after a split,
        merge or rate change; ``tether_payout``)."""
        host = self.host
        K.refresh_forces(self.pay[K.PAY_RATE] - host[_H_VEL], -host[_H_ACC], self.u, self.v, self.el, self.fext,
                         self.mdiag, self.moff, self.prm, self.st, self.force, self.tens, self.wk)

    # ---------------------------------------------------------------- stepping
    def _step_size_error(self, step_size: float) -> InputError:
        return InputError("step_size", f"must be > 0 and at most {self.largest_step:g} s ({MAX_SUBSTEPS} internal "
                                       f"steps of solver.max_step = {self.params.max_step:g} s), got {step_size!r}")

    def _substeps(self, step_size: float) -> tuple[int, float]:
        n_sub = max(1, math.ceil(step_size / self.params.max_step - 1e-9))
        return n_sub, step_size / n_sub

    def _velocity_warning(self) -> str:
        """The text of the velocity check's failed window (``sheave_inputs.check_velocity``)."""
        elapsed, heave_range, path_range, mismatch, tolerance = self.report[R_ELAPSED:R_TOLERANCE + 1].tolist()
        return (f"the velocity input disagrees with the heave input: over the last {elapsed:.3g} s "
                f"ship.heave moved over {heave_range:.3g} m, the time integral of ship.heave_velocity "
                f"over {path_range:.3g} m (largest difference {mismatch:.3g} m, tolerance {tolerance:.3g} m). "
                "The tether is driven by the sheave's velocity (and acceleration) only, so with "
                "ship.heave_velocity unconnected it moves rigidly with the ship and the tension stays "
                "static. Connect ship.heave_velocity to the sheave's heave velocity (m/s, up) and "
                "ship.heave to its heave (m, up), or set ship.derive_velocity = true to derive the "
                "velocity from ship.heave. (Warned once.)")

    def step(self, step_size: float, heave: float, heave_velocity: float | None,
             heave_acceleration: float | None = None, payout: float = 0.0,
             payout_rate: float = 0.0) -> list[tuple[str, str]]:
        """Advance by ``step_size`` (s) from the sheave state at the start of the step (up, SI).

        ``heave_velocity`` None: derive it from the heave samples (module docstring).
        ``payout`` (m, unstretched tether paid out since the start, + lengthens) and
        ``payout_rate`` (m/s, + pays out) at the start of the step change the deployed
        length (``tether_payout``: the rate held over the step, the position
        re-synchronising; both 0 from the start on: the fixed length, bit for bit).
        Returns the warnings the step raised, as (variable name, text) pairs: the velocity
        input failing its check against the heave input (``ship.heave_velocity``), the
        first Newton failure of the solver (``solver.newton_failures``) and pay-out inputs
        that disagree (``winch.payout_rate``), each once.

        The FMU's per-step path: the sheave velocity (derived), acceleration, the
        substeps, the kernel, the host scalars and the velocity check are one compiled call
        (``full_step``, by its entry point; the FMU's native step runs the same code), which
        also leaves ``real_outputs()`` as of the end of the step in ``last_step_outputs``
        (six floats, rewritten by every step and by nothing else: ``reset``, ``set_state``
        and ``run`` leave it as it was).

        Raises ``InputError`` naming the input for an input outside its bounds
        (``tether_bounds``; NaN and inf included) and naming the input that drove it for
        a step whose solution the model cannot represent (``_step_core``: an element
        strained beyond 1, the cage at or above the sheave), and ``StepError`` naming the
        output for a step whose solution is not finite; the model is then as before the step (after a pay-out's
        split or merge of the top element and its change of the frame's rate, which
        change no physical quantity), so a host can terminate, restore a saved state or
        retry.
        """
        if heave_acceleration is not None and not _isfinite(heave_acceleration):
            raise InputError("ship.heave_acceleration", f"must be finite, got {heave_acceleration!r}")
        if not 0.0 < step_size <= self.largest_step:
            raise self._step_size_error(step_size)
        payout_status = 0
        if payout != 0.0 or payout_rate != 0.0 or self.pay[_PAY_ACTIVE]:
            if tether_payout.prepare_step(self, self.payout_geometry, step_size, payout, payout_rate):
                payout_status = PAYOUT_MISMATCH
        derived = heave_velocity is None
        length, bottom = self.output_constants
        status = (_full_step_entry or _full_step_compiled(self))(
            step_size, self.params.max_step, heave, 0.0 if derived else heave_velocity,
            _NAN if heave_acceleration is None else heave_acceleration, 1.0 if derived else 0.0, length, bottom,
            *self.step_arrays())
        core = status & ~VELOCITY_MISMATCH
        if core and core != _FIRST_NEWTON_FAILURE:
            velocity = derived_velocity(self.sheave, heave) if derived else heave_velocity
            self._step_error(core, step_size, heave, velocity, derived, heave_acceleration)
        return self.step_warnings(status | payout_status, step_size)

    def step_warnings(self, status: int, step_size: float) -> list[tuple[str, str]]:
        """The warnings of ``full_step``'s status of a step of ``step_size`` s just taken
        (by ``step`` or the FMU's native step): the pay-out inputs' mismatch
        (``winch.payout_rate``, ``PAYOUT_MISMATCH``), the solver's first Newton failure
        (``solver.newton_failures``), the velocity check's failed window
        (``ship.heave_velocity``), as (variable name, text) pairs."""
        warnings = []
        if status & PAYOUT_MISMATCH:
            warnings.append(("winch.payout_rate", tether_payout.mismatch_warning(self.payout_report)))
        if status & ~(VELOCITY_MISMATCH | PAYOUT_MISMATCH) == _FIRST_NEWTON_FAILURE:
            n_sub, dt = self._substeps(step_size)
            warnings.append(("solver.newton_failures", (
                f"the tether solver's Newton iteration reached its limit of {NEWTON_MAX_ITER} iterations "
                f"in {self.newton_failures} of {n_sub} substeps of {dt:g} s (counted in "
                "solver.newton_failures); the results may be inaccurate from here: make solver.max_step "
                f"(now {self.params.max_step:g} s) smaller. (Warned once.)")))
        if status & VELOCITY_MISMATCH:
            warnings.append(("ship.heave_velocity", self._velocity_warning()))
        return warnings

    def prepare_payout(self, step_size: float, payout: float, rate: float, resized: bool) -> int:
        """``payout_preparation`` (``tether_payout.prepare``) over this model's arrays: the
        step's inputs (s, m, m/s), ``resized`` after the split or merge it asked for.
        Returns its status."""
        return payout_preparation(step_size, payout, rate, resized, self.prm, self.host, self.payout_constants,
                                  self.payout_report, self.u, self.v, self.el, self.fext, self.mdiag, self.moff,
                                  self.st, self.force, self.tens, self.wk, self.pay)

    def step_arrays(self) -> tuple:
        """The model's arrays in the order of ``full_step``'s arguments (its shapes:
        ``native_step.array_shapes``)."""
        return (self.u, self.v, self.a, self.force, self.tens, self.el, self.fext, self.mdiag, self.moff, self.prm,
                self.parcels, self.st, self.wk, self.host, self.pay, self.last_step_outputs, self.backup,
                self.sheave, self.report)

    def _step_error(self, status: int, step_size: float, heave: float, velocity: float, derived: bool,
                    acceleration: float | None) -> None:
        """Raise the ``InputError`` or ``StepError`` of ``_step_core``'s failure ``status``
        (the step's inputs as given to it)."""
        n_sub, _ = self._substeps(step_size)
        b = self.bounds
        if status == _BAD_HEAVE:
            raise InputError("ship.heave", _beyond(heave, b.heave, "m", "the deployed length at the start: a sheave "
                                                   "moved by more than the tether is long takes the cage out of "
                                                   "the water"))
        if status == _BAD_VELOCITY:
            name, what = ("ship.heave", "the velocity derived from it ") if derived else ("ship.heave_velocity", "")
            raise InputError(name, what + _beyond(velocity, b.speed, "m/s", "the speed whose drag alone strains "
                                                  "the tether by 1, or the strain-wave speed"))
        if status == _BAD_ACCELERATION:
            if acceleration is None:
                name, what = "ship.heave_velocity", "the acceleration estimated from its samples "
                acceleration = sheave_acceleration(velocity, self.host[_H_PREV_V], self.host[_H_PREV_STEP])
            else:
                name, what = "ship.heave_acceleration", ""
            raise InputError(name, what + _beyond(acceleration, b.acceleration, "m/s²", "the acceleration whose "
                                                  "inertial load on tether and cage strains the tether by 1"))
        if _UNRESOLVED <= status < _BAD_OUTPUT:
            raise self._outside_error(status, step_size, heave_velocity=velocity, derived=derived,
                                      acceleration=acceleration)
        if status >= _SOLVE_FAILED:
            name, how = "tension.top", (f"the tether's equations gave a non-finite residual in substep "
                                        f"{status - _SOLVE_FAILED} of {n_sub}")
        else:
            name, how = REAL_OUTPUT_NAMES[status - _BAD_OUTPUT], "the step's solution was not finite"
        raise StepError(name, (
            f"would not be finite after the step ({how}; every output with it): the model is left as before "
            "the step (fmi2GetFMUstate/fmi2SetFMUstate or terminate), which started"))

    def _driver(self, heave_velocity: float, derived: bool, acceleration: float | None) -> tuple[str, str]:
        """(name, value text) of the input that drives a step (its inputs as given to it):
        ``winch.payout_rate`` when the step pays out or in, else the sheave's acceleration
        input when given, else its velocity (``ship.heave`` when derived)."""
        rate = self.pay.item(_PAY_RATE)
        if rate != 0.0:
            return "winch.payout_rate", f"the step's pay-out rate {rate:g} m/s"
        if acceleration is not None:
            return "ship.heave_acceleration", f"{acceleration:g} m/s²"
        if derived:
            return "ship.heave", f"the velocity derived from it, {heave_velocity:g} m/s,"
        return "ship.heave_velocity", f"{heave_velocity:g} m/s"

    def _outside_error(self, status: int, step_size: float, heave_velocity: float, derived: bool,
                       acceleration: float | None, sample: str = "") -> InputError:
        """The ``InputError`` of a step whose solution the model cannot represent or resolve
        (``status`` ``_UNRESOLVED``, ``_OVERSTRAINED``, ``_CAGE_ABOVE_SHEAVE``; the step's
        inputs as given to it, ``sample`` the run's sample it happened at), naming the input
        that drove it (``_driver``)."""
        name, value = self._driver(heave_velocity, derived, acceleration)
        if status == _UNRESOLVED:
            what = (f"turned an element slack or taut faster than substeps of {MIN_MAX_STEP:g} s (the shortest "
                    "the solver takes) resolve")
        elif status == _OVERSTRAINED:
            what = ("strained the tether beyond 1, where the linear small-strain tether means nothing "
                    "(models/tether/tether_bounds.py)")
        else:
            what = "took the cage up to or above the sheave"
        return InputError(name, (
            f"{sample}{value} {what} in the step of {step_size:g} s: the solution is not credible, so the model is "
            "left as before the step (fmi2GetFMUstate/fmi2SetFMUstate or terminate); check the input and the "
            "solver.max_step"))

    def run(self, step_size: float, heave: np.ndarray, heave_velocity: np.ndarray,
            heave_acceleration: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Drive the model with sampled sheave motion (one sample per step, up, SI).

        Equivalent to calling ``step`` once per sample, but the loop runs compiled, and
        without the velocity check (a later ``step`` starts a new check window) and
        without pay-out: the deployed length stays as it is (a pay-out under way stops,
        ``tether_payout.hold``). Returns
        the outputs after each step (arrays named like the properties of this class, and
        ``time`` at the end of each step). The inputs are held to the bounds of ``step``
        (``InputError`` naming the input and the sample), and a run whose solution stops
        being finite raises ``StepError`` naming the sample, the model then as before the
        run, and a sample whose solution is outside the model raises ``InputError`` naming
        the sheave's input (``step``'s checks). The substeps are refined as ``step``'s
        where a slack/taut switch asks (``tether_kernel.advance_resolved``): the run then
        goes on from that sample in another compiled call.
        """
        heave = np.asarray(heave, dtype=float)
        vel = np.asarray(heave_velocity, dtype=float)
        b = self.bounds
        for name, arr, bound, unit in (("ship.heave", heave, b.heave, "m"),
                                       ("ship.heave_velocity", vel, b.speed, "m/s"),
                                       ("ship.heave_acceleration", heave_acceleration, b.acceleration, "m/s²")):
            if arr is not None:
                arr = np.asarray(arr, dtype=float)
                bad = np.flatnonzero(~(np.abs(arr) <= bound))
                if bad.size:
                    raise InputError(name, f"sample {bad[0]}: {_beyond(float(arr[bad[0]]), bound, unit)}")
        if heave_acceleration is None:
            prev_v = np.concatenate([[self.host[_H_PREV_V]], vel[:-1]])
            prev_step = np.full(vel.size, step_size)
            prev_step[0] = self.host[_H_PREV_STEP] if self.host[_H_HAS_PREV] else 1.0
            acc = sheave_acceleration(vel, prev_v, prev_step)
            if not self.host[_H_HAS_PREV]:
                acc[0] = 0.0
        else:
            acc = np.asarray(heave_acceleration, dtype=float)
        if not 0.0 < step_size <= self.largest_step:
            raise self._step_size_error(step_size)
        n_sub, dt = self._substeps(step_size)
        tether_payout.hold(self)
        self._set_snap_window()
        record = np.empty((heave.size, K.N_RECORD))
        before = self.get_state()
        offset = self.pay[_PAY_OFFSET]
        deployed = self.layout.total_length + offset
        zd, zdd = -vel, -acc
        start = 0
        while True:     # chunks between the samples whose slack/taut switches ask for shorter substeps
            chunk = self.get_state() if start else before
            sample, failed, outside = K.advance_series(n_sub, dt, zd[start:], zdd[start:], *self._series_arrays(),
                                                       deployed, record[start:])
            if sample >= 0 and failed < 0:      # the chunk again up to that sample, the sample refined
                self.set_state(chunk)
                K.advance_series(n_sub, dt, zd[start:start + sample], zdd[start:start + sample],
                                 *self._series_arrays(), deployed, record[start:start + sample])
                sample += start
                failed, outside = K.resolved_sample(n_sub, dt, zd[sample], zdd[sample], *self._series_arrays(),
                                                    self.host, self.backup, deployed, record[sample])
                if failed == 0 and outside == 0:
                    start = sample + 1
                    continue
            elif sample >= 0:
                sample += start
            break
        if sample >= 0:
            self.set_state(before)
            velocity, acceleration = float(vel[sample]), None if heave_acceleration is None else float(acc[sample])
            if failed > 0:
                raise StepError("tension.top", f"would not be finite after sample {sample} (the tether's equations "
                                               "gave a non-finite residual; every output with it): the model is "
                                               "left as before the run")
            raise self._outside_error(_OUTSIDE + outside if outside else _UNRESOLVED, step_size, velocity, False,
                                      acceleration, f"sample {sample}: ")
        h = self.host
        t0 = h[_H_TIME]
        h[_H_TIME] += step_size * heave.size
        h[_H_PREV_V], h[_H_PREV_STEP], h[_H_HAS_PREV] = vel[-1], step_size, 1.0
        heave_end = heave + vel * step_size + 0.5 * acc * step_size ** 2
        vel_end = vel + acc * step_size
        h[_H_HEAVE], h[_H_VEL], h[_H_ACC] = heave_end[-1], vel_end[-1], acc[-1]
        for k in range(max(0, heave.size - 2), heave.size):
            remember(self.sheave, float(heave[k]), float(vel[k]), step_size)
        restart_check(self.sheave, float(heave[-1]))
        u_end = record[:, K.R_U_END]
        return dict(time=t0 + step_size * np.arange(1, heave.size + 1),
                    top_tension=record[:, K.R_TOP], cage_tension=record[:, K.R_CAGE_T],
                    cage_depth=self.layout.total_length + offset + u_end,
                    cage_heave=heave_end - ((u_end - self.static_displacement[-1]) + offset),
                    cage_heave_velocity=vel_end - record[:, K.R_V_END],
                    cage_heave_acceleration=acc - record[:, K.R_A_END],
                    slack=record[:, K.R_SLACK] > 0.0, snap_count=record[:, K.R_SNAPS].astype(int))

    # ----------------------------------------------------------------- outputs

    @property
    def top_tension(self) -> float:
        """Force of the tether on the sheave (N, + pulls it down)."""
        return float(self.st[K.S_TOP])

    @property
    def cage_tension(self) -> float:
        """Tension at the cage termination T(L) (N)."""
        return float(self.st[K.S_CAGE_T])

    @property
    def cage_depth(self) -> float:
        """Depth of the cage below the sheave (m, + down)."""
        length, _ = self.output_constants
        return float(length + self.pay[_PAY_OFFSET] + self.u[self.n_elements])

    @property
    def cage_heave(self) -> float:
        """Cage heave from its static position at the start (m, up; a lowering makes it negative)."""
        _, bottom = self.output_constants
        return float(self.host[_H_HEAVE] - ((self.u[self.n_elements] - bottom) + self.pay[_PAY_OFFSET]))

    @property
    def cage_heave_velocity(self) -> float:
        """Cage heave velocity (m/s, up)."""
        return float(self.host[_H_VEL] - (self.v[self.n_elements] + self.pay[_PAY_RATE]))

    @property
    def deployed_length(self) -> float:
        """Unstretched tether deployed now (m): ``tether.length`` plus the pay-out since the start."""
        length, _ = self.output_constants
        return float(length + self.pay[_PAY_OFFSET])

    @property
    def cage_heave_acceleration(self) -> float:
        """Cage heave acceleration (m/s², up)."""
        return float(self.host[_H_ACC] - self.a[self.n_elements])

    def real_outputs(self) -> list[float]:
        """``[top_tension, cage_tension, cage_depth, cage_heave, cage_heave_velocity,
        cage_heave_acceleration]``, the properties' values in one list (the FMU's
        fmi2GetReal of its Real outputs while no step has left them in ``last_step_outputs``)."""
        return [getattr(self, name) for name in self.OUTPUTS[:6]]

    @functools.cached_property
    def last_step_outputs(self) -> np.ndarray:
        """The six Real outputs (``real_outputs`` order) as the last ``step`` left them."""
        return np.zeros(6)

    @functools.cached_property
    def output_constants(self) -> tuple[float, float]:
        """(unstretched length at the start, static displacement of the cage node then), summed and read once
        (``layout.total_length`` is a sum, ``item(-1)`` 0.35 µs): the outputs are read every
        step."""
        return self.layout.total_length, self.static_displacement.item(-1)

    @property
    def slack(self) -> bool:
        """Some element is slack now."""
        return bool(self.st[K.S_SLACK] > 0.0)

    @property
    def snap_count(self) -> int:
        """Snap loads so far (see the module docstring)."""
        return int(self.st[K.S_SNAPS])

    def integer_outputs(self) -> list[int]:
        """``[snap_count, newton_failures]`` in one call, as the properties give them (the
        FMU's fmi2GetInteger of its Integer outputs)."""
        st = self.st
        return [int(st.item(_S_SNAPS)), int(st.item(_S_NEWTON_FAIL))]

    OUTPUTS = ("top_tension", "cage_tension", "cage_depth", "cage_heave", "cage_heave_velocity",
               "cage_heave_acceleration", "slack", "snap_count")

    def outputs(self) -> dict:
        """Current outputs by name (see the module docstring), SI units."""
        return {name: getattr(self, name) for name in self.OUTPUTS}

    @property
    def newton_failures(self) -> int:
        """Steps whose Newton iteration reached its limit (should stay 0)."""
        return int(self.st[K.S_NEWTON_FAIL])

    @property
    def element_tensions(self) -> np.ndarray:
        """Tension of each element now (N)."""
        return self.tens.copy()

    # ------------------------------------------------------------------- state
    def get_state(self) -> dict[str, np.ndarray]:
        """A deep copy of everything that evolves; ``set_state`` restores it bit for bit."""
        return {name: np.array(getattr(self, name)) for name in _STATE_ARRAYS}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a ``get_state`` of this model, bit for bit, whatever its element count
        (one or more). Every array is checked first
        (``models.state_check``: present, of its shape, no NaN; no infinity but the time
        since the last snap's): ``ModelInputError`` naming ``fmu_state`` otherwise, and
        the model is as it was."""
        tens = state.get("tens") if isinstance(state, dict) else None
        n = np.shape(tens)[0] if np.ndim(tens) == 1 else -1
        if n < 1:
            raise ModelInputError(STATE, f"tens has shape {np.shape(tens)}, expected (N,), N >= 1 elements")
        shapes = {name: np.shape(getattr(self, name)) for name in _STATE_ARRAYS}
        shapes.update({name: (n + 1,) for name in _NODE_ARRAYS}, tens=(n,), moff=(n,), el=(4, n))
        arrays = checked_arrays(state, shapes, infinite=("st",))
        if not np.isfinite(np.delete(arrays["st"], K.S_SINCE_SNAP)).all():
            raise ModelInputError(STATE, "st holds infinite values")
        if n != self.n_elements:
            self.allocate_work(n)
            for name in _NODE_ARRAYS + ("tens", "moff", "el"):
                setattr(self, name, np.empty(shapes[name]))
        for name in _STATE_ARRAYS:
            np.copyto(getattr(self, name), arrays[name])
        self._set_snap_window()

    def _set_snap_window(self) -> None:
        """The snap counter's echo window ``prm[P_SNAP_MERGE]`` (s): the strain-wave round
        trip at the deployed length the state holds now (``pay[PAY_OFFSET]``), the length a
        ``step`` or ``run`` starts from. One definition for ``reset``, ``set_state``, ``step``
        and ``run``, so a restored state continues bit for bit."""
        self.prm[K.P_SNAP_MERGE] = tether_payout.snap_window(self.payout_constants, self.pay.item(_PAY_OFFSET))

    @staticmethod
    def state_to_bytes(state: dict[str, np.ndarray]) -> bytes:
        buf = io.BytesIO()
        np.savez(buf, **state)
        return buf.getvalue()

    @staticmethod
    def state_from_bytes(data: bytes) -> dict[str, np.ndarray]:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            return {name: z[name] for name in z.files}
