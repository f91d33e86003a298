"""Compiled time stepping of the lumped-mass tether with the cage on its bottom node.

Frame: z positive DOWN, moving with the sheave (docs/model.md): node ``j`` is at
``z_j = Z(t) + s_j + u_j`` with ``u_0 = 0`` (node 0 is held by the sheave; ``s_j`` the
unstretched distance from the sheave along the deployed tether). With pay-out
(``tether_payout``) the frame moves with the tether's material at the sheave, the
sheave's velocity plus the pay-out rate R, and the top element's unstretched length
grows by R·dt a substep, so ``s_j`` (j ≥ 1) moves with the material. The unknowns
are the elastic displacements ``u_1..u_N`` (m), their rates ``v`` (m/s) and accelerations
``a`` (m/s²). The frame's acceleration ``Z̈`` appears as the inertial load ``−M·1·Z̈``;
drag acts on the absolute velocity ``Ż + u̇``.

Integrator: HHT-α (Hilber–Hughes–Taylor) with a full Newton iteration on the
acceleration and a tridiagonal (Thomas) solve — implicit, so the step is *not* bound by
the strain-wave CFL limit ``dt < l/c`` (≈ 9 ms for N = 50 at 1730 m, 1 ms at N = 400).
The work per step is O(N) and the step is chosen for the wave band and the modes of
interest, not for the element size, so the cost of a run grows linearly with N; an
explicit scheme would need ``dt ∝ 1/N`` and cost O(N²). It is second order; with
``α = 0`` it is the trapezoidal rule (no numerical damping), ``α < 0`` (down to −1/3)
damps the unresolved high-frequency element modes (dissipation ∝ (ω·dt)³ at low
frequency), which matters after snap loads. Newton handles the tension-only rule
(semi-smooth: the tangent of a slack element is zero) and the quadratic drag; it stops
on the nodal force residuals (``P_TOL``, N). A residual that is not finite (NaN or inf:
inputs the model cannot represent, or a blown-up state) is no convergence: the substep
stops at once and ``advance`` reports it (its return value), so a caller never takes a
NaN state for a converged one (before, a NaN residual passed ``abs(res) >= tol`` as
converged and every later output was NaN with no Newton failure counted).

The frame's acceleration is held over each ``advance`` (a communication step) and jumps
between them; the absolute accelerations do not, so the relative accelerations ``a`` and
the forces the next step starts from are shifted by the jump (``reframe``). Without
that the trapezoidal rule took half of every step's velocity increment
``h/2·(a_n + a_{n+1})`` with the previous step's frame acceleration: first order (top
tension on a smooth sheave motion 3.2e-3 → 3.6e-4 of its dynamic range from 8 to 1 ms,
now 1.7e-4 → 2.8e-6, tests/test_tether_order.py).

Tension-only elements with optional Kelvin–Voigt damping: element ``i`` carries
``T_i = max(0, EA_i·ε_i + r(ε_i)·η_i·ε̇_i)`` while ``ε_i > 0``, else 0. The damper's
onset ``r(ε) = min(1, ε/ε_on)``, ``ε_on = KV_ONSET_STRAIN = 1e-5`` (1 % of the static
strain at the cage end, 0.35 mm over a 35 m element), keeps T continuous when a slack
element snaps taut with ``ε̇ > 0``; with the damper switched on in a jump the implicit
equations of that step have no solution and Newton cycles between slack and taut.

Consistent nodal drag loads (paper eq. 9): the Galerkin integral of ``v|v|`` with ``v``
linear over the element is evaluated *exactly* (``galerkin_vabsv``). When both end
velocities have the same sign ``s`` it equals
``s·[⅓v1² + ⅙v2² − (1/12)(v1 − v2)²]`` (upper node), i.e. the paper's form with a
**minus** sign on the last term; when the velocity changes sign inside the element the
integral is split at the zero crossing.

Arrays (all float64), N elements, N + 1 nodes:

``el`` (4, N): EA/l (N/m), η/l (N·s/m), ½ρ·D·CDT·l (kg/m), 1/l (1/m).
``fext`` (N+1): constant nodal loads (N, + down): element weights ½W·l to each end,
point weights, the cage weight. ``mdiag`` (N+1), ``moff`` (N): the tridiagonal mass
matrix (kg; ``moff = 0`` for lumped mass), cage mass included in ``mdiag[N]``.
``prm``: scalar parameters, indices ``P_*`` (``P_TOP_*``: the top segment's properties
per length, for the growing top element). ``st``: scalar state/outputs, ``S_*``.
``pay`` (N_PAY): the deployed length's state, ``PAY_*``. ``wk`` (N_WK, N+1): work space.
"""
from __future__ import annotations

import math

from models.tether.cage_wake import wake_advance, wake_force, wake_release
from models.jit import njit
from models.tether.snap_load import MIN_RISE_RATE, RETENSION_FRACTION, SLACK_FRACTION
from models.tether.tether_params import MIN_MAX_STEP

# prm indices
P_W_CAGE = 0        # in-water weight of cage + ROV, N
P_C_DOWN = 1        # cage quadratic drag moving down, kg/m
P_C_UP = 2          # cage quadratic drag moving up, kg/m
P_M_CAGE = 3        # cage (+ROV) virtual mass, kg
P_DM_DOWN = 4       # extra added mass moving down, kg
P_DM_UP = 5         # extra added mass moving up, kg
P_ALPHA = 6         # HHT alpha, [-1/3, 0]
P_TOL = 7           # Newton tolerance on the nodal force residuals, N
P_MAX_ITER = 8      # Newton iteration limit
P_WAKE_ON = 9       # 1.0 wake model on
P_TAU = 10          # wake decay time, s
P_CONTACT = 11      # wake contact length, m
P_RELEASE = 12      # wake parcel release interval, s
P_V_MIN = 13        # no parcels below this cage speed, m/s
P_SNAP_MERGE = 14   # snap loads closer than this to the last one are its echoes (snap_load), s
P_TOP_EA = 15       # top segment (the one pay-out lengthens): axial stiffness EA, N
P_TOP_ETA = 16      # its Kelvin-Voigt coefficient eta of an element, N·s
P_TOP_DRAG = 17     # its tangential drag per length ½ρ·D·CDT, kg/m²
P_TOP_DIAG = 18     # its share of mass per length on each diagonal entry (m/2 lumped, m/3 consistent), kg/m
P_TOP_OFF = 19      # its mass per length on the off-diagonal (0 lumped, m/6 consistent), kg/m
P_TOP_HALF_W = 20   # half its in-water weight per length, N/m
P_WAKE_MODEL = 21   # wake.model (cage_wake.LEE_FORCE, cage_wake.RELATIVE_DRAG)
P_WAKE_GAIN = 22    # wake.lee_force_coefficient, N·s/m
P_WAVE_SPEED = 23   # the largest strain-wave speed sqrt(EA/m) of the layout, m/s (SWITCH_TRANSITS)
N_PRM = 24

# pay indices: the deployed length's state (``pay``, float64 array of N_PAY)
PAY_TOP = 0         # unstretched length of the top element (element 0) now, m
PAY_OFFSET = 1      # unstretched length paid out since the start (deployed − initial), m
PAY_RATE = 2        # pay-out rate the frame moves with now (held over the step), m/s
PAY_INPUT_RATE = 3  # the winch.payout_rate input of the last step, m/s
PAY_ACTIVE = 4      # 1.0 once a pay-out input was non-zero
PAY_WARNED = 5      # 1.0 once the position/rate mismatch was warned
N_PAY = 6

# st indices
S_SLACK = 0         # 1.0 while some element is slack
S_SNAPS = 1         # snap loads so far (snap_load)
S_HEAD = 2          # next wake ring slot
S_SINCE_RELEASE = 3 # steps since the last parcel release
S_NEWTON_FAIL = 4   # steps whose Newton iteration hit the limit
S_TOP = 5           # force on the sheave, N (+ pulls the sheave down)
S_CAGE_T = 6        # tension at the cage termination T(L), N
S_WAKE_U = 7        # wake acting on the cage: its velocity term u (cage_wake.wake_advance), m/s (+ down)
S_WAKE_N = 8        # its weight b (wake.model 2: the count of parcels in contact)
S_MAX_ITER = 9      # largest Newton iteration count used
S_SINCE_SNAP = 10   # time since the last snap load or echo, s
S_ZDD = 11          # frame acceleration Z̈ the state's a and force are consistent with, m/s² (down)
S_SNAP_ARMED = 12   # 1.0 while a slack cage tension waits for its re-tension
S_BELOW_T = 13      # cage tension at the last slack sample, N
S_SINCE_BELOW = 14  # time since that sample, s
N_ST = 15

# wk rows
_UH, _VH, _UT, _VT, _FN, _KD, _KO, _CD, _CO, _R, _JD, _JO, _CP, _DP, _FB, _AOLD, _DX = range(17)
N_WK = 17

KV_ONSET_STRAIN = 1e-5
"""Strain over which the Kelvin-Voigt damper engages after an element turns taut (see module doc)."""

SWITCH_TRANSITS = 1.5
"""Most strain-wave transits l/c of an element a substep may span in which that element
turns slack or taut (its elongation changes sign); a longer substep asks ``advance``'s
caller to refine the step (``hht_substep``, ``advance``).

Why: the implicit step averages the element forces of its two ends (the trapezoidal rule
for HHT's α = 0, exactly: ΔE_kinetic = ½(F₀ + F₁)·Δu), which is exact for the linear
taut element but not across its kink at zero elongation. An element going from
elongation d₀ > 0 to d₁ ≤ 0 in one substep releases ½k·d₀·(d₀ − d₁) of work for the
½k·d₀² it stored, so the step creates ½k·d₀·|d₁| of energy (k = EA/l); going taut it
destroys ½k·|d₀|·d₁. Relative to the element's strain energy the error is of the order
of (c·dt/l)², the square of the substep in transits. Where the substep spans few
transits HHT-α's dissipation (α = −0.05) takes it out; at c·dt/l ≈ 20 (2 m elements,
10 ms: ROPOS's 100 m in 50 elements) the element modes the step cannot resolve gain
energy at every slack/taut switch until the tension reaches 1e8 N, behind converged
Newton iterations (an abrupt pay-out of 1 m/s, whose strain wave slackens the tether
and snaps it taut again; the same with the pay-out replaced by a sheave moving down at
1 m/s over a tether at rest). Measured on that tether under a 2 m, 4 s sheave heave
(slack and snap every cycle): bounded up to 1.8 transits, 9e6 N at 1.94; 1.5 leaves a
margin and keeps the default tether (1730 m in 50 elements: 8.9 ms a transit, 1.12 at
``solver.max_step`` = 10 ms) through its slack and snap unrefined, bit for bit as
before."""

_MIN_LINE_STEP = 1.0 / 256.0
"""Smallest fraction of a Newton step the line search tries before accepting it anyway."""

_SIXTH = 1.0 / 6.0
_TWELFTH = 1.0 / 12.0


@njit(inline="always")
def galerkin_vabsv(v1, v2):
    """Exact ∫₀¹ N_k(ξ)·v|v| dξ for v linear from v1 (ξ=0) to v2 (ξ=1); N_1 = 1−ξ, N_2 = ξ.

    Returns (g1, g2) in (m/s)²; the element's nodal drag loads are −½ρ·D·CDT·l·(g1, g2).
    """
    if v1 * v2 >= 0.0:
        s = 1.0 if v1 + v2 >= 0.0 else -1.0
        q1 = v1 * v1
        q2 = v2 * v2
        c = _SIXTH * v1 * v2
        return s * (0.25 * q1 + c + _TWELFTH * q2), s * (_TWELFTH * q1 + c + 0.25 * q2)
    # Sign change inside the element: ∫ v|v| dv = |v|³/3, ∫ v·v|v| dv = v³|v|/4.
    d = v2 - v1
    dp = (abs(v2) ** 3 - abs(v1) ** 3) / 3.0
    dq = (v2 ** 3 * abs(v2) - v1 ** 3 * abs(v1)) / 4.0
    return (v2 * dp - dq) / (d * d), (dq - v1 * dp) / (d * d)


@njit(inline="always")
def inertial_loads(zdd, fext, mdiag, moff, fbase):
    """fbase ← fext − M·1·Z̈: constant loads plus the inertial load of the moving frame (N)."""
    n = moff.shape[0]
    for j in range(n + 1):
        row = mdiag[j]
        if j > 0:
            row += moff[j - 1]
        if j < n:
            row += moff[j]
        fbase[j] = fext[j] - row * zdd


@njit(inline="always")
def assemble(ut, vt, zd, fbase, el, c_down, c_up, wake, force, kd, ko, cd, co, tens):
    """Nodal forces (N, + down) and their tangents for the state (ut, vt), sheave velocity zd.

    ``fbase`` holds the loads that do not depend on the state (``inertial_loads``).
    ``kd``/``ko`` and ``cd``/``co`` receive the diagonal/off-diagonal of −∂F/∂u and
    −∂F/∂v (tridiagonal); ``tens`` the element tensions (N, ≥ 0). Returns the number of
    slack elements (tension 0).
    """
    n = tens.shape[0]
    n_slack = 0
    for j in range(n + 1):
        force[j] = fbase[j]
        kd[j] = 0.0
        cd[j] = 0.0
    for i in range(n):
        ko[i] = 0.0
        co[i] = 0.0
        d = ut[i + 1] - ut[i]
        t = 0.0
        if d > 0.0:
            k = el[0, i]
            t = k * d
            c = el[1, i]
            if c > 0.0:
                damping = c * (vt[i + 1] - vt[i])
                eps = d * el[3, i]
                if eps < KV_ONSET_STRAIN:
                    # Damper engages over the first KV_ONSET_STRAIN of strain (continuity).
                    ramp = eps / KV_ONSET_STRAIN
                    if damping > 0.0:
                        k += damping * el[3, i] / KV_ONSET_STRAIN
                    damping *= ramp
                    c *= ramp
                t += damping
            if t > 0.0:
                kd[i] += k
                kd[i + 1] += k
                ko[i] -= k
                cd[i] += c
                cd[i + 1] += c
                co[i] -= c
            else:
                t = 0.0
        if t == 0.0:
            n_slack += 1
        tens[i] = t
        stretch = 1.0 + d * el[3, i]
        f = el[2, i] * (stretch if stretch > 0.0 else 0.0)
        v1 = zd + vt[i]
        v2 = zd + vt[i + 1]
        g1, g2 = galerkin_vabsv(v1, v2)
        force[i] += t - f * g1
        force[i + 1] -= t + f * g2
        a1 = abs(v1) * f
        a2 = abs(v2) * f
        cd[i] += 0.5 * a1 + _SIXTH * a2
        cd[i + 1] += _SIXTH * a1 + 0.5 * a2
        co[i] += _SIXTH * (a1 + a2)
    vc = zd + vt[n]
    c = c_down if vc > 0.0 else c_up
    force[n] -= c * vc * abs(vc)
    cd[n] += 2.0 * c * abs(vc)
    fw, dfw = wake_force(wake, vc, c_down, c_up)
    force[n] += fw
    cd[n] -= dfw
    return n_slack


@njit(inline="always")
def _solve_tridiagonal(jd, jo, rhs, cp, dp, x, n):
    """Thomas algorithm on rows 1..n of the symmetric tridiagonal (jd, jo); x[1..n] ← J⁻¹·rhs."""
    inv = 1.0 / jd[1]
    cp[1] = jo[1] * inv if n > 1 else 0.0
    dp[1] = rhs[1] * inv
    for j in range(2, n + 1):
        inv = 1.0 / (jd[j] - jo[j - 1] * cp[j - 1])
        cp[j] = jo[j] * inv if j < n else 0.0
        dp[j] = (rhs[j] - jo[j - 1] * dp[j - 1]) * inv
    x[n] = dp[n]
    for j in range(n - 1, 0, -1):
        x[j] = dp[j] - cp[j] * x[j + 1]


@njit(inline="always")
def hht_substep(dt, zd1, zdd, u, v, a, force, tens, el, fext, mdiag, moff, prm,
                wake, wk, slack_at_start):
    """Advance (u, v, a, force, tens) by one HHT-α step to a time where Ż = zd1.

    Returns (Newton solves used, slack elements at the end of the step, transits):
    Newton solves −1 when a residual was not finite (the substep stopped there; ``u``,
    ``v``, ``a``, ``force`` and ``tens`` are then garbage); transits the largest
    ``dt·c/l`` over the elements whose elongation changed sign in the step, divided by
    ``SWITCH_TRANSITS`` (c = ``prm[P_WAVE_SPEED]``; 0 when none did): above 1 the step
    was too long for that slack/taut switch (``SWITCH_TRANSITS``). ``slack_at_start``:
    some element is slack at the start (``st[S_SLACK]``, set after every substep); with
    none slack at either end no elongation changed sign and the transits are not looked
    for.

    ``force`` holds F at the start of the step on entry and F at its end on exit (``tens``
    the element tensions there). Newton stops when every nodal force residual is below
    ``prm[P_TOL]`` (N), or after ``prm[P_MAX_ITER]`` solves.
    A backtracking line search on the largest nodal force residual keeps the semi-smooth
    iteration from cycling when elements switch between slack and taut.
    """
    n = tens.shape[0]
    alpha = prm[P_ALPHA]
    beta = 0.25 * (1.0 - alpha) ** 2
    gamma = 0.5 - alpha
    bdt2 = beta * dt * dt
    gdt = gamma * dt
    w1 = 1.0 + alpha
    uh = wk[_UH]
    vh = wk[_VH]
    ut = wk[_UT]
    vt = wk[_VT]
    fn = wk[_FN]
    c_u = dt * dt * (0.5 - beta)
    c_v = dt * (1.0 - gamma)
    for j in range(n + 1):
        uh[j] = u[j] + dt * v[j] + c_u * a[j]
        vh[j] = v[j] + c_v * a[j]
        fn[j] = force[j]
    fbase = wk[_FB]
    inertial_loads(zdd, fext, mdiag, moff, fbase)
    max_iter = int(prm[P_MAX_ITER])
    tol = prm[P_TOL]
    r = wk[_R]
    jd = wk[_JD]
    jo = wk[_JO]
    a_old = wk[_AOLD]
    dx = wk[_DX]
    iters = 0
    norm_prev = math.inf
    step = 1.0
    while True:
        for j in range(n + 1):
            ut[j] = uh[j] + bdt2 * a[j]
            vt[j] = vh[j] + gdt * a[j]
        n_slack = assemble(ut, vt, zd1, fbase, el, prm[P_C_DOWN], prm[P_C_UP],
                           wake, force, wk[_KD], wk[_KO], wk[_CD], wk[_CO], tens)
        # Residual (N); converged when every node's is below the tolerance.
        converged = True
        norm = 0.0
        total = 0.0
        for j in range(1, n + 1):
            res = mdiag[j] * a[j] - w1 * force[j] + alpha * fn[j]
            if j > 1:
                res += moff[j - 1] * a[j - 1]
            if j < n:
                res += moff[j] * a[j + 1]
            r[j] = -res
            jd[j] = mdiag[j] + w1 * (bdt2 * wk[_KD, j] + gdt * wk[_CD, j])
            if not abs(res) < tol:      # a NaN residual is not below the tolerance either
                converged = False
            if abs(res) > norm:
                norm = abs(res)
            total += res
        if total - total != 0.0:        # some residual is NaN or inf: nothing to converge to
            return -1, n_slack, 0.0
        if converged or iters == max_iter:
            break
        if norm > (1.0 - 1e-4 * step) * norm_prev and step > _MIN_LINE_STEP:
            # Not enough decrease (a slack/taut switch or the drag kink overshot):
            # backtrack along the last Newton direction.
            step *= 0.5
            for j in range(1, n + 1):
                a[j] = a_old[j] + step * dx[j]
            continue
        for j in range(1, n):
            jo[j] = moff[j] + w1 * (bdt2 * wk[_KO, j] + gdt * wk[_CO, j])
        _solve_tridiagonal(jd, jo, r, wk[_CP], wk[_DP], r, n)
        for j in range(1, n + 1):
            a_old[j] = a[j]
            dx[j] = r[j]
            a[j] += r[j]
        norm_prev = norm
        step = 1.0
        iters += 1
    transits = 0.0
    if slack_at_start or n_slack > 0:       # else every element is taut at both ends of the step
        per_length = dt * prm[P_WAVE_SPEED] / SWITCH_TRANSITS
        for i in range(n):
            if (u[i + 1] - u[i] > 0.0) != (ut[i + 1] - ut[i] > 0.0) and per_length * el[3, i] > transits:
                transits = per_length * el[3, i]
    u[:] = ut
    v[:] = vt
    return iters, n_slack, transits


@njit
def set_top_length(length, el, fext, mdiag, moff, prm, pay):
    """Give the top element (element 0, top-segment properties ``prm[P_TOP_*]``) the
    unstretched ``length`` (m): its ``el`` column, and its shares of the mass matrix and
    of the nodal weights on nodes 0 and 1 changed by the length change. Returns the
    change of node 1's diagonal mass (kg; ``advance`` needs it when node 1 is the cage's)."""
    dl = length - pay[PAY_TOP]
    el[0, 0] = prm[P_TOP_EA] / length
    el[1, 0] = prm[P_TOP_ETA] / length
    el[2, 0] = prm[P_TOP_DRAG] * length
    el[3, 0] = 1.0 / length
    dmass = prm[P_TOP_DIAG] * dl
    mdiag[0] += dmass
    mdiag[1] += dmass
    moff[0] += prm[P_TOP_OFF] * dl
    dw = prm[P_TOP_HALF_W] * dl
    fext[0] += dw
    fext[1] += dw
    pay[PAY_TOP] = length
    return dmass


@njit(inline="always")
def wake_acting(prm, st):
    """The wake acting on the cage over the coming step, as ``cage_wake.wake_force`` takes
    it: (``wake.model``, its coefficient, the mean velocity of the parcels acting, their count)."""
    return prm[P_WAKE_MODEL], prm[P_WAKE_GAIN], st[S_WAKE_U], st[S_WAKE_N]


@njit
def refresh_forces(zd, zdd, u, v, el, fext, mdiag, moff, prm, st, force, tens, wk):
    """Nodal forces and tensions of the state (u, v) with the frame at velocity ``zd`` and
    acceleration ``zdd`` (m/s, m/s², down) and the wake in contact now (``st``): the
    forces a step starts from, after the discretisation changed between steps."""
    inertial_loads(zdd, fext, mdiag, moff, wk[_FB])
    return assemble(u, v, zd, wk[_FB], el, prm[P_C_DOWN], prm[P_C_UP], wake_acting(prm, st),
                    force, wk[_KD], wk[_KO], wk[_CD], wk[_CO], tens)


@njit
def settle_forces(u, v, el, fext, mdiag, moff, prm, force, tens, wk):
    """Forces and tensions of the state (u, v) with the sheave at rest and no wake; returns slack count."""
    inertial_loads(0.0, fext, mdiag, moff, wk[_FB])
    return assemble(u, v, 0.0, wk[_FB], el, prm[P_C_DOWN], prm[P_C_UP], (0.0, 0.0, 0.0, 0.0),
                    force, wk[_KD], wk[_KO], wk[_CD], wk[_CO], tens)


@njit(inline="always")
def reframe(zdd, a, force, mdiag, moff, st):
    """Make (a, force) those of the frame accelerating at ``zdd`` (m/s², down) instead of
    ``st[S_ZDD]``: M·(a + 1·Z̈) and F + M·1·Z̈ do not depend on the frame, so a change ΔZ̈
    of the held frame acceleration at a step boundary shifts the relative accelerations
    a_1..a_N by −ΔZ̈ and the nodal forces by −M·1·ΔZ̈."""
    dzdd = zdd - st[S_ZDD]
    if dzdd == 0.0:
        return
    n = moff.shape[0]
    for j in range(n + 1):
        row = mdiag[j]
        if j > 0:
            row += moff[j - 1]
            a[j] -= dzdd
        if j < n:
            row += moff[j]
        force[j] -= row * dzdd
    st[S_ZDD] = zdd


@njit
def advance(n_sub, dt, zd0, zdd, rate, u, v, a, force, tens, el, fext, mdiag, moff, prm,
            parcels, st, wk, pay, refinement):
    """Advance ``n_sub`` steps of ``dt`` (s) with the frame at Ż(τ) = zd0 + zdd·τ (z down).

    The frame moves with the tether's material at the sheave: the sheave's velocity plus
    the pay-out ``rate`` (m/s, + pays out; ``zd0`` includes it), which also lengthens the
    top element by ``rate·dt`` a substep (``set_top_length``, to its length at the end of
    the substep; ``pay[PAY_TOP]``, ``pay[PAY_OFFSET]`` follow). With ``rate`` 0 the
    element lengths stay.

    Updates the wake parcels, the slack flag (some element slack at the end of the last
    substep), the outputs in ``st`` and the snap counter (``count_snap``, on the cage
    tension at the end of the ``n_sub`` steps). Returns 0, or the substep k (1-based)
    whose equations gave a non-finite residual (``hht_substep``), or −f when a substep
    switched an element between slack and taut over more than ``SWITCH_TRANSITS`` of its
    strain-wave transits (f > 1: the substep divided by f would not); in both cases the
    advance stopped there and the state is garbage (the caller restores it; for −f it
    takes the step again in substeps divided by a power of two ≥ f).

    ``refinement`` (1, or the power of two the caller divided its substeps by): the wake
    releases its parcels every ``round(interval/(dt·refinement))`` substeps of
    ``dt·refinement``, counted ``1/refinement`` a substep (exact in binary), so a
    refined step releases at the times the unrefined one would.
    """
    n = tens.shape[0]
    reframe(zdd, a, force, mdiag, moff, st)
    wake_on = prm[P_WAKE_ON] > 0.0
    m_node = mdiag[n]
    wake = wake_acting(prm, st)     # wake acting over the coming step
    wake_step = wake                # wake that acted over the last step taken
    dm = 0.0
    grow = rate * dt
    for k in range(n_sub):
        zd_start = zd0 + zdd * k * dt
        zd_end = zd_start + zdd * dt
        if grow != 0.0:
            dmass = set_top_length(pay[PAY_TOP] + grow, el, fext, mdiag, moff, prm, pay)
            pay[PAY_OFFSET] += grow
            if n == 1:
                m_node += dmass
        dm = prm[P_DM_DOWN] if zd_start + v[n] > 0.0 else prm[P_DM_UP]
        mdiag[n] = m_node + dm
        u_end_old = u[n]
        wake_step = wake
        iters, n_slack, transits = hht_substep(dt, zd_end, zdd, u, v, a, force, tens, el, fext, mdiag,
                                               moff, prm, wake, wk, st[S_SLACK] > 0.0)
        if iters < 0:
            return k + 1
        if transits > 1.0:
            return -math.ceil(transits)
        if iters >= int(prm[P_MAX_ITER]):
            st[S_NEWTON_FAIL] += 1.0
        if iters > st[S_MAX_ITER]:
            st[S_MAX_ITER] = iters
        if wake_on:
            dz_cage = 0.5 * (zd_start + zd_end) * dt + (u[n] - u_end_old)
            u_w, b_w = wake_advance(parcels, dt, prm[P_TAU], dz_cage, prm[P_CONTACT], zd_end + v[n], wake[0])
            wake = (wake[0], wake[1], u_w, b_w)
            # Release every round(interval/dt) steps: a whole number of steps, so hosts
            # whose step sizes jitter in the last bit (libcosim) release at the same steps.
            st[S_SINCE_RELEASE] += 1.0 / refinement
            if st[S_SINCE_RELEASE] >= max(1.0, math.floor(prm[P_RELEASE] / (dt * refinement) + 0.5)):
                st[S_HEAD] = wake_release(parcels, int(st[S_HEAD]), zd_end + v[n], prm[P_V_MIN])
                st[S_SINCE_RELEASE] = 0.0
        st[S_SLACK] = 1.0 if n_slack > 0 else 0.0
    mdiag[n] = m_node
    zd = zd0 + zdd * n_sub * dt
    st[S_TOP] = force[0] - moff[0] * a[1]
    vc = zd + v[n]
    c = prm[P_C_DOWN] if vc > 0.0 else prm[P_C_UP]
    fw, _ = wake_force(wake_step, vc, prm[P_C_DOWN], prm[P_C_UP])
    t_cage = prm[P_W_CAGE] - c * vc * abs(vc) + fw - (prm[P_M_CAGE] + dm) * (zdd + a[n])
    st[S_CAGE_T] = t_cage if (t_cage > 0.0 and tens[n - 1] > 0.0) else 0.0
    count_snap(st, prm, n_sub * dt)
    st[S_WAKE_U] = wake[2]
    st[S_WAKE_N] = wake[3]
    return 0


@njit(inline="always")
def count_snap(st, prm, step):
    """Take the cage tension ``st[S_CAGE_T]`` (N), a sample ``step`` (s) after the previous,
    into the snap counter ``st[S_SNAPS]`` (the definition: ``snap_load``; static tension
    ``prm[P_W_CAGE]``, echo window ``prm[P_SNAP_MERGE]``)."""
    tension = st[S_CAGE_T]
    static = prm[P_W_CAGE]
    st[S_SINCE_BELOW] += step
    st[S_SINCE_SNAP] += step
    if tension < SLACK_FRACTION * static:
        st[S_SNAP_ARMED] = 1.0
        st[S_BELOW_T] = tension
        st[S_SINCE_BELOW] = 0.0
    elif st[S_SNAP_ARMED] > 0.0 and tension >= RETENSION_FRACTION * static:
        st[S_SNAP_ARMED] = 0.0
        if (tension - st[S_BELOW_T]) / st[S_SINCE_BELOW] >= MIN_RISE_RATE * static:
            if st[S_SINCE_SNAP] > prm[P_SNAP_MERGE]:
                st[S_SNAPS] += 1.0
            st[S_SINCE_SNAP] = 0.0


@njit(inline="always")
def copy_into(source, target, k, save):
    """``target[k:k+m] = source`` (``save``) or ``source = target[k:k+m]``, m = len(source); returns k + m."""
    m = source.shape[0]
    if save:
        for j in range(m):
            target[k + j] = source[j]
    else:
        for j in range(m):
            source[j] = target[k + j]
    return k + m


@njit(inline="always")
def keep(restore, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay):
    """Copy everything a step changes into ``backup`` (``restore`` False) or back from it
    (True): the nodal and element state, the parts of the mass, load and element arrays the
    pay-out and the cage's added mass change (nodes 0, 1 and N of ``mdiag``, 0 and 1 of
    ``fext``, element 0 of ``moff`` and ``el``), ``st``, ``host``, ``pay`` and the wake
    parcels: ~0.45 µs a step at N = 50 (470 floats, 0.25 µs of them the parcels; the model
    step at rest takes ~6 µs, one through fmpy ~25 µs of CPU)."""
    save = not restore
    k = copy_into(u, backup, 0, save)
    k = copy_into(v, backup, k, save)
    k = copy_into(a, backup, k, save)
    k = copy_into(force, backup, k, save)
    k = copy_into(tens, backup, k, save)
    k = copy_into(st, backup, k, save)
    k = copy_into(host, backup, k, save)
    k = copy_into(pay, backup, k, save)
    k = copy_into(parcels.reshape(parcels.size), backup, k, save)
    n = tens.shape[0]
    if restore:
        el[0, 0], el[1, 0], el[2, 0], el[3, 0] = backup[k], backup[k + 1], backup[k + 2], backup[k + 3]
        fext[0], fext[1], moff[0] = backup[k + 4], backup[k + 5], backup[k + 6]
        mdiag[0], mdiag[1], mdiag[n] = backup[k + 7], backup[k + 8], backup[k + 9]
    else:
        backup[k], backup[k + 1], backup[k + 2], backup[k + 3] = el[0, 0], el[1, 0], el[2, 0], el[3, 0]
        backup[k + 4], backup[k + 5], backup[k + 6] = fext[0], fext[1], moff[0]
        backup[k + 7], backup[k + 8], backup[k + 9] = mdiag[0], mdiag[1], mdiag[n]


@njit(inline="always")
def advance_resolved(n_sub, dt, zd0, zdd, rate, u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels, st, wk,
                     pay, host, backup):
    """``advance`` (arguments alike) with its substeps refined where a slack/taut switch
    asks: when a substep turns an element slack or taut over more than
    ``SWITCH_TRANSITS`` of its strain-wave transits (``advance`` returns −f), the state
    is put back from ``backup`` (``keep``'s of the state before, ``host`` with it: the
    caller saved it) and the advance taken again in substeps divided by the smallest
    power of two ≥ f, and again should a shorter element switch then. Returns
    ``advance``'s 0 or failed substep, or −1 when the substeps would be shorter than
    ``MIN_MAX_STEP`` (the state put back). An advance no switch asks to refine is
    ``advance``'s arithmetic, bit for bit."""
    refinement = 1
    while True:
        failed = advance(n_sub * refinement, dt / refinement, zd0, zdd, rate, u, v, a, force, tens, el, fext, mdiag,
                         moff, prm, parcels, st, wk, pay, refinement)
        if failed >= 0:
            return failed
        keep(True, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
        needed = refinement * -failed
        while refinement < needed:
            refinement *= 2
        if dt / refinement < MIN_MAX_STEP:
            return -1


OVERSTRAINED, CAGE_ABOVE_SHEAVE = 1, 2


@njit(inline="always")
def incredible(u, el, deployed):
    """Whether the state ``u`` (m) is outside what the model represents
    (``tether_bounds``): 0 when not, ``OVERSTRAINED`` when an element is strained beyond 1
    (elongation beyond its unstretched length 1/``el[3]``), ``CAGE_ABOVE_SHEAVE`` when the
    cage node is at or above the sheave (``deployed``: the deployed length, m, so the
    cage's depth below the sheave is ``deployed + u[N]``)."""
    n = el.shape[1]
    for i in range(n):
        if (u[i + 1] - u[i]) * el[3, i] > 1.0:
            return OVERSTRAINED
    return CAGE_ABOVE_SHEAVE if deployed + u[n] <= 0.0 else 0


# Columns of the per-sample record written by advance_series.
R_TOP, R_CAGE_T, R_U_END, R_V_END, R_A_END, R_SLACK, R_SNAPS = range(7)
N_RECORD = 7


@njit
def advance_series(n_sub, dt, zd, zdd, u, v, a, force, tens, el, fext, mdiag, moff, prm,
                   parcels, st, wk, pay, deployed, record):
    """Run ``advance`` once per input sample k (sheave Ż = zd[k], Z̈ = zdd[k], z down).

    Each sample spans ``n_sub`` steps of ``dt``; the state at the end of sample k goes to
    ``record[k]`` (columns ``R_*``). This is the FMU's do_step loop without the host,
    and without pay-out (the deployed length stays; ``deployed``, m). Returns (−1, 0, 0),
    or the first sample whose ``advance`` failed, its return value (a non-finite residual
    or a slack/taut switch its substeps are too long for) and ``incredible``'s of the
    state after it (0 when the advance failed): the loop stopped there, the state is
    garbage and ``record`` filled up to the sample before.
    """
    for k in range(zd.shape[0]):
        failed = advance(n_sub, dt, zd[k], zdd[k], 0.0, u, v, a, force, tens, el, fext, mdiag, moff, prm,
                         parcels, st, wk, pay, 1)
        outside = 0 if failed else incredible(u, el, deployed)
        if failed or outside:
            return k, failed, outside
        record_sample(record[k], u, v, a, st)
    return -1, 0, 0


@njit(inline="always")
def record_sample(row, u, v, a, st):
    """``row`` (N_RECORD) ← the state's columns ``R_*``."""
    n = u.shape[0] - 1
    row[R_TOP] = st[S_TOP]
    row[R_CAGE_T] = st[S_CAGE_T]
    row[R_U_END] = u[n]
    row[R_V_END] = v[n]
    row[R_A_END] = a[n]
    row[R_SLACK] = st[S_SLACK]
    row[R_SNAPS] = st[S_SNAPS]


@njit
def resolved_sample(n_sub, dt, zd, zdd, u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels, st, wk, pay,
                    host, backup, deployed, row):
    """One sample of ``advance_series`` (arguments alike; ``zd``, ``zdd`` its sheave
    velocity and acceleration) with the substeps ``advance_resolved`` refines: the state
    saved into ``backup`` first (``keep``, ``host`` with it), ``row`` the sample's record.
    Returns (``advance_resolved``'s value, ``incredible``'s of the state after it, 0 when
    it failed); the state is garbage unless both are 0."""
    keep(False, backup, u, v, a, force, tens, el, fext, mdiag, moff, parcels, st, host, pay)
    failed = advance_resolved(n_sub, dt, zd, zdd, 0.0, u, v, a, force, tens, el, fext, mdiag, moff, prm, parcels,
                              st, wk, pay, host, backup)
    outside = 0 if failed else incredible(u, el, deployed)
    if failed == 0 and outside == 0:
        record_sample(row, u, v, a, st)
    return failed, outside
