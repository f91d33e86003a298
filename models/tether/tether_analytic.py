"""Closed-form results for a uniform vertical tether with a cage at its end.

Independent of the finite-element model (no shared code), so tests can check the model
against them, the harness can mark them on plots and the parameters can bound
``solver.max_step`` by the first mode (bundled in TetherCage.fmu for that). Units SI; z positive down.
"""
from __future__ import annotations

import math

import numpy as np


def static_top_tension(length: float, weight_per_length: float, cage_weight: float) -> float:
    """Tension at the sheave of a tether hanging still: W_CG + W·L (N)."""
    return cage_weight + weight_per_length * length


def static_cage_depth(length: float, weight_per_length: float, cage_weight: float,
                      axial_stiffness: float) -> float:
    """Stretched depth of the cage below the sheave: L + (W_CG·L + W·L²/2)/EA (m)."""
    return length + (cage_weight * length + 0.5 * weight_per_length * length ** 2) / axial_stiffness


def wave_speed(axial_stiffness: float, mass_per_length: float) -> float:
    """Axial strain-wave speed c = √(EA/m) (m/s)."""
    return math.sqrt(axial_stiffness / mass_per_length)


def tip_mass_roots(mass_ratio: float, count: int) -> np.ndarray:
    """The first ``count`` roots β_n of β·tan β = mass_ratio (= m·L/M > 0), ascending.

    The root of mode n (n = 0, 1, …) lies in (nπ, nπ + π/2); β_n → nπ at high order, so
    the natural frequencies approach the harmonic spacing c/(2L).
    """
    if mass_ratio <= 0.0 or count < 1:
        raise ValueError(f"need mass_ratio > 0 and count >= 1, got {mass_ratio}, {count}")
    eps = 1e-12
    return np.array([bracketed_root(lambda b: b * math.tan(b) - mass_ratio, k * math.pi + eps,
                                    k * math.pi + math.pi / 2 - eps) for k in range(count)])


def bracketed_root(f, lo: float, hi: float, xtol: float = 0.0) -> float:
    """The root of ``f`` in [lo, hi], where ``f(lo)`` and ``f(hi)`` differ in sign, by
    bisection until the bracket is within ``xtol`` (0: until it is two adjacent floats).

    Bisection rather than scipy's brentq: these roots are taken when TetherCage.fmu is
    instantiated, and not importing scipy.optimize (and scipy.linalg with it) there saves
    ~0.3 s of every load; a few dozen evaluations of these cheap functions cost microseconds.
    """
    below = f(lo) < 0.0
    if below == (f(hi) < 0.0):
        raise ValueError(f"f({lo!r}) and f({hi!r}) have the same sign: no bracketed root")
    while True:
        mid = 0.5 * (lo + hi)
        if hi - lo <= xtol or not lo < mid < hi:
            return mid
        if (f(mid) < 0.0) == below:
            lo = mid
        else:
            hi = mid


def rod_tip_mass_frequencies(length: float, mass_per_length: float, axial_stiffness: float,
                             tip_mass: float, count: int = 4) -> np.ndarray:
    """First ``count`` axial natural frequencies (Hz) of a rod fixed at the top with a tip mass.

    Mode shapes u(s) = sin(k·s), k = ω/c; the tip condition EA·u'(L) = M·ω²·u(L) gives
    β·tan β = m·L/M with β = ωL/c, c = √(EA/m). ROPOS at 1730 m: 0.264, 1.19, 2.28,
    3.40 Hz (the paper observed the 2nd–4th at 1.17, 2.24, 3.36 Hz).
    """
    roots = tip_mass_roots(mass_per_length * length / tip_mass, count)
    return roots * wave_speed(axial_stiffness, mass_per_length) / (2.0 * math.pi * length)


def mass_reflection(frequency: np.ndarray, tip_mass: float, impedance: float) -> np.ndarray:
    """Reflection coefficient of a tension wave at a point mass M (kg) ending a tether of
    impedance Z = m·c (N·s/m), at ``frequency`` (Hz), time factor e^{iωt}:

        R(ω) = (iωM − Z)/(iωM + Z),   |R| = 1,   arg R = 2·arctan(Z/(ωM)).

    (A held end reflects tension with R = +1.) Well above Z/M (0.24 Hz for the ROPOS cage
    at 1730 m) R → 1 with a small phase *lead* 2Z/(ωM): the carrier of a reflected jerk,
    and so the peak of |dT/dt|, arrives early by the phase delay 2Z/(ω²M) (4.8 ms at
    4 Hz), while its envelope is late by the group delay 2(M/Z)/(1 + (ωM/Z)²).
    """
    omega_mass = 2.0j * math.pi * np.asarray(frequency, dtype=float) * tip_mass
    return (omega_mass - impedance) / (omega_mass + impedance)


def lowering_top_tension(length: float, speed: float, weight_per_length: float, cage_weight: float,
                         cage_drag: float, tangential_drag: float) -> float:
    """Quasi-static top tension (N) while the cage is lowered at a steady ``speed`` (m/s, +
    down: lowering; − recovery) on a deployed ``length`` (m): the static tension of
    :func:`static_top_tension` with the drag per length ``tangential_drag``·v|v| (paper eq. 9,
    ``tangential_drag`` = ½ρ·D·CDT, kg/m², the stretch factor 1 + ε neglected) taken off
    the tether's weight and the cage's ``cage_drag``·v|v| (CV_CG, kg/m) off the cage's.
    The cage tension is ``cage_weight − cage_drag·v|v|``.
    """
    drag = speed * abs(speed)
    return static_top_tension(length, weight_per_length - tangential_drag * drag, cage_weight - cage_drag * drag)
