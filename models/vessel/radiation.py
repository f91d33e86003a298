"""Radiation memory: retardation function K(t) from B(ω), and its checks.

Cummins' equation keeps A∞ with the mass and the fluid memory in

    ∫₀ᵗ K(t − τ) ẋ(τ) dτ,      K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω,

and Ogilvie's relations tie K back to the frequency domain:

    B(ω) = ∫₀^∞ K(t) cos(ωt) dt,     A(ω) = A∞ − (1/ω) ∫₀^∞ K(t) sin(ωt) dt.

B(ω) is known on the database frequencies [ω₁, ω_N]. It is taken as
piecewise linear there, linear from B(0) = 0 to B(ω₁) (radiation damping
vanishes at zero frequency), and beyond ω_N as the power-law tail
B(ω) = B(ω_N)·(ω_N/ω)³. Why ω⁻³: at high frequency the waves are radiated
by the hull's wall-sided waterline region, and a vertical wall oscillating
horizontally in deep water (the piston wavemaker, wave amplitude → stroke)
radiates the power ½ρg a² c_g with c_g = g/2ω, i.e. B = ρg²/(2ω³) per unit
length; modes that move no waterline (heave of a deep body) decay faster, so
the tail is then negligible anyway. The capytaine databases of the cylinder
and the Wigley hull show this slope (sway/roll B falls as ω^-2.9 to ω^-3.1
over the last resolved octave). ∫ ω⁻³ cos ωt dω has a closed form with the
cosine integral Ci. All the
Fourier integrals are evaluated exactly for the piecewise-linear functions
(Filon-type weights), so the only approximations are the interpolation of B
and the truncation of K at t_max. Units: those of B (N·s/m ...) per second.
"""

from __future__ import annotations

import numpy as np
from scipy.special import sici


def fourier_weights(x: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(len(s), len(x)) complex W with W @ f = ∫_{x₀}^{x_end} f(x) e^{isx} dx
    exactly for f piecewise linear on the knots x (increasing)."""
    x = np.asarray(x, float)
    s = np.asarray(s, float)
    h = np.diff(x)
    theta = s[:, None] * h[None, :]
    small = np.abs(theta) < 1e-2
    th = np.where(small, 1.0, theta)
    e = np.exp(1j * th)
    full = (e - 1) / (1j * th)
    first = e / (1j * th) + (e - 1) / th ** 2
    it = 1j * theta
    full = np.where(small, 1 + it / 2 + it ** 2 / 6 + it ** 3 / 24 + it ** 4 / 120, full)
    first = np.where(small, 0.5 + it / 3 + it ** 2 / 8 + it ** 3 / 30 + it ** 4 / 144, first)
    phase = h[None, :] * np.exp(1j * s[:, None] * x[None, :-1])
    w = np.zeros((len(s), len(x)), complex)
    w[:, :-1] += phase * (full - first)
    w[:, 1:] += phase * first
    return w


def retardation_function(omega: np.ndarray, damping: np.ndarray, t: np.ndarray) -> np.ndarray:
    """K(t), shape (len(t), 6, 6) (or the trailing shape of ``damping``),
    from B(ω) (len(omega), ...) with the zero-frequency and ω⁻³ tail
    treatment of the module doc."""
    omega = np.asarray(omega, float)
    b = np.asarray(damping, float)
    t = np.asarray(t, float)
    knots = np.concatenate([[0.0], omega])
    values = np.concatenate([np.zeros((1,) + b.shape[1:]), b]).reshape(len(knots), -1)
    k = (2 / np.pi) * (fourier_weights(knots, t).real @ values)
    w = omega[-1]
    wt = w * t
    ci = sici(np.where(wt > 0, wt, 1.0))[1]
    # ∫_W^∞ cos(ωt)/ω³ dω = cos(Wt)/(2W²) − t sin(Wt)/(2W) + ½t² Ci(Wt)   (→ 1/(2W²) at t = 0)
    tail = np.cos(wt) / (2 * w ** 2) - t * np.sin(wt) / (2 * w) + np.where(wt > 0, 0.5 * t ** 2 * ci, 0.0)
    k += (2 / np.pi) * (w ** 3 * tail)[:, None] * values[-1][None, :]
    return k.reshape((len(t),) + b.shape[1:])


def damping_from_kernel(t: np.ndarray, kernel: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """B(ω) = ∫₀^{t_max} K(t) cos(ωt) dt, shape (len(omega), ...)."""
    flat = kernel.reshape(len(t), -1)
    return (fourier_weights(t, omega).real @ flat).reshape((len(omega),) + kernel.shape[1:])


def ogilvie_added_mass_inf(t: np.ndarray, kernel: np.ndarray, omega: np.ndarray, added_mass: np.ndarray) -> np.ndarray:
    """A∞ estimated at each ω by Ogilvie: A(ω) + (1/ω)∫₀^{t_max} K(t) sin(ωt) dt,
    shape (len(omega), ...)."""
    flat = kernel.reshape(len(t), -1)
    sine = (fourier_weights(t, omega).imag @ flat).reshape((len(omega),) + kernel.shape[1:])
    return added_mass + sine / np.reshape(omega, (-1,) + (1,) * (kernel.ndim - 1))


def added_mass_inf_from_kernel(t: np.ndarray, kernel: np.ndarray, omega: np.ndarray,
                               added_mass: np.ndarray) -> np.ndarray:
    """A∞ from K by Ogilvie's relation: the median over the database
    frequencies of the per-frequency estimates (:func:`ogilvie_added_mass_inf`).
    The median, because an estimate (1/ω)∫K sin ωt dt amplifies the truncation
    of K at small ω and the BEM's least resolved frequencies sit at the top."""
    return np.median(ogilvie_added_mass_inf(t, kernel, omega, added_mass), axis=0)
