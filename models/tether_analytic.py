"""Closed-form results for a uniform vertical tether with a cage at its end.

Independent of the finite-element model (no shared code), so tests can check the model
against them and the harness can mark them on plots. Units SI; z positive down.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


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


def rod_tip_mass_frequencies(length: float, mass_per_length: float, axial_stiffness: float,
                             tip_mass: float, count: int = 4) -> np.ndarray:
    """First ``count`` axial natural frequencies (Hz) of a rod fixed at the top with a tip mass.

    Roots of β·tan β = m·L/M with β = ωL/c, c = √(EA/m); the k-th root lies in
    (kπ, kπ + π/2).
    """
    ratio = mass_per_length * length / tip_mass
    c = wave_speed(axial_stiffness, mass_per_length)
    eps = 1e-12
    betas = [brentq(lambda b: b * math.tan(b) - ratio, k * math.pi + eps, k * math.pi + math.pi / 2 - eps)
             for k in range(count)]
    return np.asarray(betas) * c / (2.0 * math.pi * length)
