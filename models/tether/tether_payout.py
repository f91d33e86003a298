"""Pay-out and recovery: the deployed length of the tether changing at the sheave.

Inputs per step (values at the START of the step, like the sheave's): ``winch.payout``
P (m, unstretched tether paid out since the start, + lengthens the deployed tether) and
``winch.payout_rate`` R (m/s, + pays out). The deployed (unstretched) length is
``tether.length + P``.

Within-step semantics. Over the step ``[t, t+H]`` the tether's material at the sheave
leaves it with the sheave's velocity plus the constant rate ``R_eff = R + (P − P_model)/H``:
the rate input held over the step, plus the re-synchronisation of the position, where
``P_model`` is the pay-out the model has integrated so far. The model's pay-out at the end
of the step is so exactly ``P + R·H`` whatever it was before: the position input wins
and the rate gives the path inside the step. A step shorter than the one before divides
the mismatch by the step before instead (``prepare``: T = max(H, previous step)) and so
makes its share H/T of the correction, the next step the rest: a master's closing step
of picoseconds would otherwise turn a lag of 1e-4 m into a rate of 1e7 m/s. A host
whose position and rate agree (P integrated from R by the trapezoidal rule) gives
``R_eff`` = 1.5·R_n − 0.5·R_{n−1}, the rate at the middle of the step to second order. When they disagree by more than
``SYNC_TOLERANCE`` plus the step's rate change times H (e.g. only one of the two
connected) the step warns once (``winch.payout_rate``): with the position alone the
length follows it one step late; with the rate alone the deployed length cannot change.

Physics (z down, the frame of ``tether_kernel``: node 0 is the sheave, the unknowns are
displacements from the unstretched positions, measured along the deployed tether from
the sheave). The frame moves with the material at the sheave, so paid-out material
enters with the sheave's velocity plus the pay-out rate and its own mass per length
(mass is conserved: the tether's mass is m·(deployed length) to rounding). Pay-out
lengthens the top element (element 0) continuously, within each substep
(``tether_kernel.set_top_length``). When ``R_eff`` changes from one step to the next,
the material below the sheave keeps its velocity (the frame's velocity jump is taken
out of the relative velocities ``v``): the change reaches it as a strain wave, so the
tension carries the inertia of accelerating the tether and cage. Neglected: the
momentum of the material crossing the lumped nodes' shares inside the top element
(about m·R·v₁/4, with v₁ the top node's relative velocity: below 0.1 N for ROPOS at
1 m/s), and the strain-rate term −ε·R/l of a Kelvin–Voigt damper in the growing top
element. Paid-out elements have the top segment's Kelvin–Voigt coefficient η (N·s, a
property of the material), so ``tether.damping_ratio`` is the fundamental mode's at the
start and changes with the length.

Element lengths. The nominal element length ``l_nom`` is that of the top segment at the
start (tether.length / tether.elements for a uniform tether); every other element of
the top segment has it. The top element is kept between ``MERGE_FRACTION``·l_nom and
``SPLIT_FRACTION``·l_nom (it may exceed the upper bound by one step's pay-out): before a
step it is split (a new node at l_nom above node 1 with the velocity of the material
there, moved to where it is in equilibrium: ``split_top``, ``equilibrate_new_nodes``;
mass and momentum conserved) while it is longer, and merged with the element below when
the step would take it below the lower bound (the merged element's tension is then
exactly the one the static balance of the node below asks). So the element count
follows the deployed length (cost O(N) per step, N ≈ deployed length / l_nom) and the
strain wave is resolved as at the start at every length. The arrays are reallocated at
a split or merge (a few per l_nom of pay-out).

Limits. The deployed length may not go below ``PayoutGeometry.minimum_length``: the
segments below the top one plus two nominal elements (or the length at the start, if
shorter), and no shorter than the length at which ``solver.max_step`` would exceed its
first-mode bound (``tether_params.max_step_bounds``).
For ROPOS with the defaults (1730 m in 50 elements) that is 69.2 m; start at 50 m in 50
elements (l_nom = 1 m) and it is 5.57 m (the step bound). Pay-out acts on the top
segment only (multi-segment layouts: the elements paid out have its properties), whose
interior nodes must carry no point masses or weights.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math

import numpy as np

from models.errors import InputError
from models.jit import njit
from models.tether import tether_kernel as K
from models.tether.tether_analytic import bracketed_root, wave_speed
from models.tether.tether_layout import TetherLayout
from models.tether.tether_params import TetherCageParameters, max_step_bounds

SPLIT_FRACTION = 1.5
"""The top element is split when it is longer than this many nominal element lengths."""

MERGE_FRACTION = 0.25
"""The top element is merged with the next when a step would make it shorter than this
many nominal element lengths (hysteresis to the 0.5 left by a split)."""

SYNC_TOLERANCE = 1e-3
"""Mismatch (m) of ``winch.payout`` against the model's integrated pay-out tolerated on top
of the step's rate change times the step before the step warns."""

RATE_RESOLUTION = 1e-12
"""Changes of the step's pay-out rate below this (m/s) are rounding and not made."""

_EQUILIBRIUM_SWEEPS = 8
"""Most Gauss-Seidel sweeps ``equilibrate_new_nodes`` makes (two reach rounding: the forces
are linear in the positions but for the drag's stretch factor)."""

_PROPERTIES = ("length", "mass_per_length", "weight_per_length", "axial_stiffness", "diameter", "drag_coefficient")


@dataclass(frozen=True)
class PayoutGeometry:
    """What pay-out needs of the tether at the start (SI)."""

    initial_length: float       # deployed length at the start, m
    initial_elements: int       # elements at the start
    nominal: float              # nominal element length l_nom of the top segment, m
    top_elements: int           # elements of the top segment at the start
    minimum_length: float       # smallest accepted deployed length, m
    wave_speed: float           # strain-wave speed of the top segment, m/s
    round_trip: float           # strain-wave round trip at the start, s
    unsupported: str            # why pay-out cannot act on this layout ("" if it can)


def top_segment_elements(layout: TetherLayout) -> int:
    """Leading elements identical to element 0 in every property (the top segment)."""
    same = np.ones(layout.elements, dtype=bool)
    for name in _PROPERTIES:
        values = getattr(layout, name)
        same &= values == values[0]
    return int(np.argmin(same)) if not same.all() else layout.elements


def step_bound_length(params: TetherCageParameters) -> float:
    """Shortest deployed length (m) at which ``solver.max_step`` still meets its first-mode
    bound (``max_step_bounds``; 0 when it does at every length)."""
    def margin(length):
        return max_step_bounds(dataclasses.replace(params, length=length))[1] - params.max_step
    shortest = 1e-6 * params.length
    if margin(shortest) >= 0.0:
        return 0.0
    return bracketed_root(margin, shortest, params.length, xtol=1e-9 * params.length)


def payout_geometry(params: TetherCageParameters, layout: TetherLayout, round_trip: float) -> PayoutGeometry:
    """The ``PayoutGeometry`` of ``layout`` (the tether at the start; ``round_trip``: its
    strain-wave round trip, s), limits as in the module docstring."""
    top = top_segment_elements(layout)
    nominal = float(layout.length[0])
    below = float(layout.length[top:].sum())
    interior = slice(1, top)
    loaded = np.any(layout.point_mass[interior] != 0.0) or np.any(layout.point_weight[interior] != 0.0)
    return PayoutGeometry(
        initial_length=layout.total_length, initial_elements=layout.elements, nominal=nominal, top_elements=top,
        minimum_length=max(min(below + 2.0 * nominal, layout.total_length), step_bound_length(params)),
        wave_speed=wave_speed(float(layout.axial_stiffness[0]), float(layout.mass_per_length[0])),
        round_trip=round_trip,
        unsupported="pay-out needs a top segment without point masses or weights on its interior nodes"
        if loaded else "")


def top_parameters(layout: TetherLayout, eta: np.ndarray, water_density: float, consistent_mass: bool,
                   prm: np.ndarray) -> None:
    """Fill ``prm[P_TOP_*]`` with the top segment's per-length properties."""
    m = float(layout.mass_per_length[0])
    prm[K.P_TOP_EA] = layout.axial_stiffness[0]
    prm[K.P_TOP_ETA] = eta[0]
    prm[K.P_TOP_DRAG] = 0.5 * water_density * layout.diameter[0] * layout.drag_coefficient[0]
    prm[K.P_TOP_DIAG] = m / 3.0 if consistent_mass else m / 2.0
    prm[K.P_TOP_OFF] = m / 6.0 if consistent_mass else 0.0
    prm[K.P_TOP_HALF_W] = 0.5 * layout.weight_per_length[0]


def _column(prm, length: float) -> np.ndarray:
    """The ``el`` column of a top-segment element of unstretched ``length`` (m)."""
    return np.array([prm[K.P_TOP_EA] / length, prm[K.P_TOP_ETA] / length, prm[K.P_TOP_DRAG] * length,
                     1.0 / length])


def _reallocate(model, n: int) -> None:
    model.force = np.zeros(n + 1)
    model.allocate_work(n)


def split_top(model, nominal: float) -> None:
    """Split the top element (length l₀) into l₀ − l_nom over l_nom: a new node 1 at
    ξ = (l₀ − l_nom)/l₀ of the way down, with ξ times node 1's displacement and
    acceleration (linear along the element: its strain, hence tension, unchanged; the
    position is then corrected to equilibrium, ``equilibrate_new_nodes``) and the
    velocity of the material there, ``ξ·v₁ + (1 − ξ)·ε₀·R``.

    The velocity: the top element grows at the frame's pay-out rate R (``pay[PAY_RATE]``),
    so a material point in it has the relative velocity ``∂u/∂t + ε·R`` (its unstretched
    coordinate s moves at R through the displacement field u(s) = ε₀·s), ε₀R at the sheave
    and v₁ at node 1; ``∂u/∂t`` is linear along the element, hence the velocity too. In a
    steady lowering every node moves at ≈ ε₀R relative to the frame (the stretch rate),
    and ξ·v₁ alone would start the new top element's strain falling at (1 − ξ)·ε₀R/l_up
    (for ROPOS at 1 m/s a top-tension drop of 3 kN/s: 14 N in the first 10 ms step, then
    ringing). Momentum: with node 0's share of the top element counted at the velocity of
    the material leaving the sheave (ε₀R; the held node's relative velocity is 0 only by
    construction) the momentum below the sheave is unchanged, and with R = 0 that is the
    nodes' momentum (ξ·v₁ then)."""
    prm, pay = model.prm, model.pay
    top = pay[K.PAY_TOP]
    upper = top - nominal
    xi = upper / top
    diag, off, half_w = prm[K.P_TOP_DIAG], prm[K.P_TOP_OFF], prm[K.P_TOP_HALF_W]
    sheave_velocity = (model.u[1] - model.u[0]) / top * pay[K.PAY_RATE]
    for name in ("u", "v", "a"):
        arr = getattr(model, name)
        value = xi * arr[1] + ((1.0 - xi) * sheave_velocity if name == "v" else 0.0)
        setattr(model, name, np.insert(arr, 1, value))
    for name, share in (("mdiag", diag), ("fext", half_w)):
        arr = np.insert(getattr(model, name), 1, share * (upper + nominal))
        arr[0] += share * (upper - top)
        arr[2] += share * (nominal - top)
        setattr(model, name, arr)
    model.moff = np.insert(model.moff, 0, off * upper)
    model.moff[1] = off * nominal
    model.el = np.insert(model.el, 0, _column(prm, upper), axis=1)
    model.el[:, 1] = _column(prm, nominal)
    model.tens = np.insert(model.tens, 0, model.tens[0])
    pay[K.PAY_TOP] = upper
    _reallocate(model, model.n_elements + 1)


def merge_top(model, nominal: float) -> None:
    """Merge the top element (length l₀) with the next (l_nom): node 1 is dropped."""
    prm, pay = model.prm, model.pay
    top = pay[K.PAY_TOP]
    merged = top + nominal
    diag, off, half_w = prm[K.P_TOP_DIAG], prm[K.P_TOP_OFF], prm[K.P_TOP_HALF_W]
    for name in ("u", "v", "a"):
        setattr(model, name, np.delete(getattr(model, name), 1))
    for name, share in (("mdiag", diag), ("fext", half_w)):
        arr = getattr(model, name)
        arr[0] += share * (merged - top)
        arr[2] += share * (merged - nominal)
        setattr(model, name, np.delete(arr, 1))
    model.moff = np.delete(model.moff, 0)
    model.moff[0] = off * merged
    model.el = np.delete(model.el, 0, axis=1)
    model.el[:, 0] = _column(prm, merged)
    model.tens = np.delete(model.tens, 0)
    pay[K.PAY_TOP] = merged
    _reallocate(model, model.n_elements - 1)


# ``prepare``'s pay-out constants (``constants_array``, from ``PayoutGeometry``): l_nom (m),
# the deployed length at the start (m), its minimum (m), the elements of the top segment
# and of the whole tether at the start, the strain-wave round trip at the start (s), the
# strain-wave speed (m/s), 1.0 when pay-out cannot act on the layout
G_NOMINAL, G_INITIAL_LENGTH, G_MINIMUM_LENGTH, G_TOP_ELEMENTS, G_INITIAL_ELEMENTS, G_ROUND_TRIP, G_WAVE_SPEED, \
    G_UNSUPPORTED = range(8)
N_CONSTANTS = 8

# ``prepare``'s figures of the step (``report``, for the messages): the inputs winch.payout
# (m) and winch.payout_rate (m/s), the integrated pay-out before the step (m), its
# mismatch to winch.payout (m), the step's rate R_eff (m/s), the mismatch tolerance (m),
# the deployed lengths at the start and the end of the step (m), the time T the mismatch
# is re-synchronised over (s)
R_PAYOUT, R_RATE, R_OFFSET, R_MISMATCH, R_EFFECTIVE, R_TOLERANCE, R_START, R_END, R_RESYNC = range(9)
N_REPORT = 9

# ``prepare``'s status: made (0, or MISMATCH: the position/rate mismatch warning is due);
# RESIZE: the top element must be split or merged first, nothing changed; an input error
# (>= FIRST_ERROR: the input, why), nothing changed
MISMATCH, RESIZE = 1, 2
FIRST_ERROR = 4
PAYOUT_NOT_FINITE, RATE_NOT_FINITE, RATE_TOO_FAST, RATE_TOO_LONG, JUMP_NOT_FINITE, JUMP_TOO_FAST, JUMP_TOO_LONG, \
    UNSUPPORTED, TOO_SHORT = range(FIRST_ERROR, FIRST_ERROR + 9)


def constants_array(geometry: PayoutGeometry) -> np.ndarray:
    """``prepare``'s constants (``G_*``) of ``geometry``."""
    g = geometry
    return np.array([g.nominal, g.initial_length, g.minimum_length, g.top_elements, g.initial_elements,
                     g.round_trip, g.wave_speed, 1.0 if g.unsupported else 0.0])


@njit
def snap_window(constants, offset):
    """Strain-wave round trip (s) at the deployed length ``initial + offset`` (m; the snap
    counter's echo window)."""
    return constants[G_ROUND_TRIP] + 2.0 * offset / constants[G_WAVE_SPEED]


@njit
def merge_due(top, effective, step_size, n, constants):
    """The top element (``top`` m long now, of ``n``) must merge with the next before a step
    of ``step_size`` s at the rate ``effective`` (m/s): it would get shorter than
    ``MERGE_FRACTION``·l_nom, and the top segment has two elements or more to merge."""
    return (min(top, top + effective * step_size) < MERGE_FRACTION * constants[G_NOMINAL]
            and constants[G_TOP_ELEMENTS] + n - constants[G_INITIAL_ELEMENTS] >= 2.0)


@njit
def split_due(top, constants):
    """The top element (``top`` m long now) must be split before the step: it is longer
    than ``SPLIT_FRACTION``·l_nom."""
    return top > SPLIT_FRACTION * constants[G_NOMINAL]


@njit
def _rate_check(value, speed, step_size, nominal, first):
    """0 when the rate ``value`` (m/s) is within ``speed`` and pays out at most one element
    ``nominal`` (m) in the step, else ``first`` (not finite), ``first`` + 1 (too fast) or
    ``first`` + 2 (more than an element)."""
    if abs(value) <= speed and abs(value) * step_size <= nominal:
        return 0
    if not math.isfinite(value):
        return first
    return first + 1 if abs(value) > speed else first + 2


@njit
def prepare(step_size, payout, rate, speed, resized, sheave_velocity, sheave_acceleration, previous_step, constants,
            report, u, v, el, fext, mdiag, moff, prm, st, force, tens, wk, pay):
    """The compiled preparation of a step with pay-out (module docstring; the step of the
    Python path, ``prepare_step``, and of the FMU's native step): ``step_size`` s,
    ``payout`` m and ``rate`` m/s the inputs, ``speed`` the speed bound (m/s,
    ``tether_bounds``), ``sheave_velocity`` and ``sheave_acceleration`` the sheave's at
    the end of the last step (up, m/s, m/s²), ``previous_step`` the last step's size (s;
    0 before the first step).

    Re-synchronisation over ``T = max(step_size, previous_step)``: ``R_eff = R + (P −
    P_model)/T``. A step no shorter than the one before (every step of a fixed-step host)
    ends at exactly ``P + R·H``; a shorter one makes its share H/T of the correction and
    leaves the rest to the next step. So a master's closing step of picoseconds
    (OMSimulator's 6.7e-12 s) with the winch's pay-out 1e-4 m ahead asks 1e-2 m/s, not
    1.5e7 m/s; a jump of the pay-out no step could make is refused as before (its rate
    over T beyond the speed bound).

    Checks first, changing nothing when one fails (status >= ``FIRST_ERROR``, figures in
    ``report``, ``R_*``): ``winch.payout`` not finite; ``winch.payout_rate`` and then
    ``R_eff`` beyond ``speed`` or paying out more than one nominal element in the step
    (``_rate_check``); pay-out unsupported by the layout or the deployed length below its
    minimum at the start or the end of the step. Then, unless ``resized``, returns
    ``RESIZE`` (nothing changed) when the top element must be split or merged first
    (``merge_due``, ``split_due``: the caller makes them, ``prepare_step``, and calls
    again with ``resized`` true). Else makes the step's preparation: the mismatch
    warning's flag (``MISMATCH`` returned when it is due: ``|P − P_model|`` beyond
    ``SYNC_TOLERANCE`` plus the rate change times H, once), the frame's velocity change
    taken out of ``v`` (changes below ``RATE_RESOLUTION`` not made), ``pay``'s rates,
    the forces the step starts from when anything changed (``resized`` or the rate) and
    the snap counter's echo window at the deployed length (``snap_window``)."""
    offset = pay[K.PAY_OFFSET]
    mismatch = payout - offset
    nominal = constants[G_NOMINAL]
    report[R_PAYOUT], report[R_RATE], report[R_OFFSET], report[R_MISMATCH] = payout, rate, offset, mismatch
    if not math.isfinite(payout):
        return PAYOUT_NOT_FINITE
    resync = max(step_size, previous_step)
    effective = rate + mismatch / resync
    report[R_EFFECTIVE], report[R_RESYNC] = effective, resync
    status = _rate_check(rate, speed, step_size, nominal, RATE_NOT_FINITE)
    if status == 0:
        status = _rate_check(effective, speed, step_size, nominal, JUMP_NOT_FINITE)
    if status != 0:
        return status
    if constants[G_UNSUPPORTED] != 0.0:
        return UNSUPPORTED
    start = constants[G_INITIAL_LENGTH] + payout
    end = start + rate * step_size
    report[R_START], report[R_END] = start, end
    if min(start, end) < constants[G_MINIMUM_LENGTH]:
        return TOO_SHORT
    top, frame_rate, input_rate = pay[K.PAY_TOP], pay[K.PAY_RATE], pay[K.PAY_INPUT_RATE]
    tolerance = SYNC_TOLERANCE + abs(rate - input_rate) * step_size
    report[R_TOLERANCE] = tolerance
    jump = effective - frame_rate
    if abs(jump) <= RATE_RESOLUTION:
        effective, jump = frame_rate, 0.0
    report[R_EFFECTIVE] = effective
    if not resized and (merge_due(top, effective, step_size, tens.shape[0], constants) or split_due(top, constants)):
        return RESIZE
    status = 0
    if abs(mismatch) > tolerance and pay[K.PAY_WARNED] == 0.0:
        pay[K.PAY_WARNED] = 1.0
        status = MISMATCH
    if jump != 0.0:
        for i in range(1, u.shape[0]):
            v[i] -= jump
    pay[K.PAY_RATE] = effective
    pay[K.PAY_INPUT_RATE] = rate
    pay[K.PAY_ACTIVE] = 1.0
    if resized or jump != 0.0:
        K.refresh_forces(effective - sheave_velocity, -sheave_acceleration, u, v, el, fext, mdiag, moff, prm, st,
                         force, tens, wk)
    prm[K.P_SNAP_MERGE] = snap_window(constants, offset)
    return status


def prepare_step(model, geometry: PayoutGeometry, step_size: float, payout: float, rate: float) -> int:
    """Before a step of the Python path with pay-out: ``prepare`` (``model.prepare_payout``),
    the top element split or merged to stay within its bounds over the step when it asks
    (then ``prepare`` again, and the nodes a split made moved to equilibrium,
    ``equilibrate_new_nodes``). Returns ``prepare``'s status (0 or ``MISMATCH``: the
    warning ``mismatch_warning`` is due). Inputs it cannot use raise ``InputError``
    (``payout_error``) before anything changed."""
    status = model.prepare_payout(step_size, payout, rate, False)
    if status >= FIRST_ERROR:
        raise payout_error(status, model.payout_report, geometry, model.bounds.speed, step_size)
    if status != RESIZE:
        return status
    constants, pay = model.payout_constants, model.pay
    effective = model.payout_report.item(R_EFFECTIVE)
    while merge_due(pay.item(K.PAY_TOP), effective, step_size, model.n_elements, constants):
        merge_top(model, geometry.nominal)
    splits = 0
    while split_due(pay.item(K.PAY_TOP), constants):
        split_top(model, geometry.nominal)
        splits += 1
    status = model.prepare_payout(step_size, payout, rate, True)
    if splits:
        equilibrate_new_nodes(model, splits)
    return status


def payout_error(status: int, report: np.ndarray, geometry: PayoutGeometry, speed: float,
                 step_size: float) -> InputError:
    """The ``InputError`` naming the pay-out input of ``prepare``'s error ``status`` (its
    ``report``; ``speed``: the speed bound, m/s; ``step_size``, s)."""
    payout, rate, offset, mismatch, effective, _, start, end, resync = report.tolist()
    if status == PAYOUT_NOT_FINITE:
        return InputError("winch.payout", f"must be finite, got {payout!r}")
    if status == UNSUPPORTED:
        return InputError("winch.payout", geometry.unsupported)
    if status == TOO_SHORT:
        shortest = min(start, end)
        via = "" if start < geometry.minimum_length else f" with winch.payout_rate = {rate:g} m/s by the step's end"
        return InputError("winch.payout", (
            f"{payout:g} m takes the deployed length to {shortest:.6g} m{via}, below the minimum "
            f"{geometry.minimum_length:.6g} m (the segments below the top one plus two elements of "
            f"{geometry.nominal:.6g} m or tether.length if shorter, and no shorter than solver.max_step "
            "allows)"))
    of_rate = status < JUMP_NOT_FINITE
    name, value = ("winch.payout_rate", rate) if of_rate else ("winch.payout", effective)
    why = status - (RATE_NOT_FINITE if of_rate else JUMP_NOT_FINITE)
    if why == 0:
        return InputError(name, f"must be finite, got {value!r}")
    over = (f"the step of {step_size:g} s" if resync == step_size else
            f"{resync:g} s, the step before (this step: {step_size:g} s)")
    subject = (f"{rate:g} m/s" if of_rate else
               f"{payout:g} m is {mismatch:.6g} m from the pay-out integrated so far, a rate of "
               f"{effective:g} m/s over {over}")
    if why == 1:
        return InputError(name, (
            f"{subject}, beyond the ±{speed:.4g} m/s the model can represent (the speed whose drag alone "
            "strains the tether by 1, or the strain-wave speed); check its units and where it comes from"))
    return InputError(name, (
        f"{subject}, which pays out {abs(value) * step_size:.4g} m in the step of {step_size:g} s, more "
        f"than one element of {geometry.nominal:.4g} m (the top element is split and merged between steps): "
        "make the communication step shorter"))


def mismatch_warning(report: np.ndarray) -> str:
    """The text of the position/rate mismatch warning (``prepare``'s ``MISMATCH``; its
    ``report``), logged under ``winch.payout_rate``."""
    payout, _, offset, mismatch, _, tolerance, _, _, _ = report.tolist()
    return (f"winch.payout ({payout:g} m) differs by {mismatch:.3g} m (tolerance {tolerance:.3g} m) from the "
            f"pay-out integrated from winch.payout_rate ({offset:g} m); the deployed length follows "
            "winch.payout, the rate only shapes the path within a step. Connect both, winch.payout_rate "
            "(m/s) being the time derivative of winch.payout (m). (Warned once.)")


def equilibrate_new_nodes(model, count: int) -> None:
    """Move the ``count`` nodes a split just made (nodes 1..count) along the tether to
    where each is in equilibrium, ``M·a = F`` at the node with its (interpolated)
    acceleration and velocity, and recompute the forces.

    Interpolated, the new node has the tension of the old top element on both sides, but
    its share of the weight (½W·l₀, 659 N for ROPOS), drag and inertia is new and nothing
    balances it: it rang the tether (top tension 196 N within one step, 11 N rms over a
    lowering at 1730 m; tests/test_tether_payout.py). The move is what the element's strain gradient asks:
    statically ``W·l_up·l_nom/(2·EA)`` (0.17 mm for ROPOS), with which the two new
    elements carry exactly the static tensions of the finer discretisation and the
    nodes below are in the balance they were in. Only positions change: the masses
    and the velocities (hence the momentum, conserved by the interpolation) stay. A
    Newton iteration per node on the elastic tangent (EA/l of its taut elements;
    slack on both sides: the node stays where it is), Gauss-Seidel over the new nodes,
    until every residual is below the solver's tolerance ``prm[P_TOL]``."""
    u, el, tens, prm = model.u, model.el, model.tens, model.prm
    for _ in range(_EQUILIBRIUM_SWEEPS):
        worst = 0.0
        for j in range(count, 0, -1):
            mdiag, moff, a, force = model.mdiag, model.moff, model.a, model.force
            inertia = mdiag[j] * a[j] + moff[j - 1] * a[j - 1] + (moff[j] * a[j + 1] if j < model.n_elements else 0.0)
            residual = force[j] - inertia
            stiffness = (el[0, j - 1] if tens[j - 1] > 0.0 else 0.0) + (el[0, j] if tens[j] > 0.0 else 0.0)
            worst = max(worst, abs(residual))
            if stiffness > 0.0:
                u[j] += residual / stiffness
                model.refresh_forces()
        if worst < prm[K.P_TOL]:
            return


def hold(model) -> None:
    """Stop the pay-out (rate 0 from now on), the material keeping its velocity."""
    pay = model.pay
    if pay[K.PAY_RATE] != 0.0:
        model.v[1:] += pay[K.PAY_RATE]
        pay[K.PAY_RATE] = 0.0
        model.refresh_forces()
