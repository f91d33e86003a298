"""Calibration of the tether/cage coefficients from records (the paper's Section 4).

Every estimate comes with a confidence interval (default 95 %).  Linear least squares
``y = X β + e`` gives β̂, the residual variance s² = |y - Xβ̂|²/(n - p) and the parameter
covariance s²(XᵀX)⁻¹; the interval of β_j is β̂_j ± t_{(1+c)/2, n-p}·sqrt(cov_jj), t
the Student-t quantile with the residual degrees of freedom n - p.  This assumes independent
residuals of constant variance: samples of a record taken faster than the residual's
correlation time give intervals that are too narrow (the paper found 1 % statistical
error but 2 % between two records, and quoted the latter).

Sign convention: the cage equations use the tether frame, **z positive DOWN** (the
paper's), so ż_c > 0 when the cage sinks.  Records in the seakeeping frame (heave up)
are converted by negating velocity and acceleration (``positive="up"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats


@dataclass(frozen=True)
class Estimate:
    """A value with its confidence interval [low, high] at ``confidence``."""

    value: float
    low: float
    high: float
    confidence: float

    @property
    def half_width(self) -> float:
        """Half the interval width, in the unit of the value."""
        return 0.5 * (self.high - self.low)

    def contains(self, x: float) -> bool:
        """Whether x lies in the interval."""
        return self.low <= x <= self.high


def least_squares(design: np.ndarray, y: np.ndarray,
                  confidence: float = 0.95) -> list[Estimate]:
    """Ordinary least squares ``y = design · β`` with t-intervals, one Estimate per column.

    Solved by QR; covariance s²(XᵀX)⁻¹ = s² R⁻¹R⁻ᵀ.  Needs more rows than columns and
    independent columns (``ValueError`` otherwise).
    """
    design = np.asarray(design, dtype=float)
    y = np.asarray(y, dtype=float)
    n, p = design.shape
    if n <= p or y.shape != (n,):
        raise ValueError(f"need more than {p} samples matching the design, got {y.shape}")
    if not (np.all(np.isfinite(design)) and np.all(np.isfinite(y))):
        raise ValueError("least squares inputs must be finite")
    q, r = np.linalg.qr(design)
    diagonal = np.abs(np.diag(r))
    if diagonal.min() <= 1.0e-10 * diagonal.max():
        raise ValueError("the regressors are (nearly) collinear: the fit is not determined")
    beta = np.linalg.solve(r, q.T @ y)
    dof = n - p
    s2 = float(np.sum((y - design @ beta) ** 2)) / dof
    r_inverse = np.linalg.inv(r)
    standard_error = np.sqrt(s2 * np.sum(r_inverse**2, axis=1))
    t = stats.t.ppf(0.5 * (1.0 + confidence), dof)
    return [Estimate(float(b), float(b - t * se), float(b + t * se), confidence)
            for b, se in zip(beta, standard_error)]


@dataclass(frozen=True)
class StaticWeights:
    """W: tether in-water weight per unit length [N/m]; W_CG: cage in-water weight [N]."""

    weight_per_length: Estimate
    cage_weight: Estimate


def fit_static_weights(lengths: np.ndarray, tensions: np.ndarray, *,
                       confidence: float = 0.95) -> StaticWeights:
    """W and W_CG from static top tension T [N] at deployed lengths L [m]: T = W_CG + W·L.

    One (L, T) pair per halt of the winch, the tether hanging still (the paper used
    218-1730 m).  Needs at least 3 distinct lengths.
    """
    lengths = np.asarray(lengths, dtype=float)
    design = np.column_stack([np.ones_like(lengths), lengths])
    cage, weight = least_squares(design, tensions, confidence)
    return StaticWeights(weight, cage)


@dataclass(frozen=True)
class CageCoefficients:
    """M_CG: cage virtual mass [kg]; CV_CG = ½ ρ_w A_C C_D: quadratic drag [kg/m]."""

    virtual_mass: Estimate
    drag: Estimate


def fit_cage_coefficients(tension: np.ndarray, acceleration: np.ndarray,
                          velocity: np.ndarray, cage_weight: float, *,
                          positive: str = "down",
                          confidence: float = 0.95) -> CageCoefficients:
    """M_CG and CV_CG by linear least squares of the cage equation (paper eq. 19):

        W_CG - T = M_CG z̈_c + CV_CG |ż_c| ż_c

    tension T [N] in the tether at the cage (on shallow records, L ≤ 50 m, the top
    tension stands in for it), cage acceleration z̈_c [m/s²] and velocity ż_c [m/s] on
    the same samples, cage in-water weight W_CG [N] (from :func:`fit_static_weights`;
    its own uncertainty is not propagated — with zero-mean motion an error in W_CG goes
    mostly into the residual mean).  ``positive``: ``"down"`` if z̈_c, ż_c are positive
    downward (the paper's frame), ``"up"`` for heave-up records (they are negated).
    The noise is assumed to be in T; noise in z̈_c or ż_c biases the estimates low.
    """
    if positive not in ("up", "down"):
        raise ValueError(f"positive must be 'up' or 'down', got {positive!r}")
    sign = 1.0 if positive == "down" else -1.0
    acceleration = sign * np.asarray(acceleration, dtype=float)
    velocity = sign * np.asarray(velocity, dtype=float)
    design = np.column_stack([acceleration, np.abs(velocity) * velocity])
    mass, drag = least_squares(design, cage_weight - np.asarray(tension, dtype=float),
                               confidence)
    return CageCoefficients(mass, drag)


def _spacing(values: np.ndarray, orders: np.ndarray | None,
             confidence: float) -> Estimate:
    """Slope of values against their orders (default 0, 1, 2, …): the mean spacing."""
    values = np.asarray(values, dtype=float)
    if len(values) < 3:
        raise ValueError(f"need at least 3 values for a spacing with an interval, "
                         f"got {len(values)}")
    orders = np.arange(len(values)) if orders is None else np.asarray(orders, dtype=float)
    _, slope = least_squares(np.column_stack([np.ones(len(values)), orders]), values,
                             confidence)
    if slope.low <= 0.0:
        raise ValueError("the spacing is not significantly positive: check the orders")
    return slope


def wave_speed_from_echoes(times: np.ndarray, length: float, *,
                           orders: np.ndarray | None = None,
                           confidence: float = 0.95) -> Estimate:
    """Strain-wave speed c [m/s] from the times [s] of successive snap-load echoes.

    Echo k arrives at t_k = t_0 + k·Δt, Δt = 2L/c the round trip along the deployed
    length L [m]; Δt by least squares of t_k on k (``orders``: the echo numbers if some
    are missing), c = 2L/Δt, interval [2L/Δt_high, 2L/Δt_low] (the map is monotone).
    """
    spacing = _spacing(times, orders, confidence)
    return Estimate(2.0 * length / spacing.value, 2.0 * length / spacing.high,
                    2.0 * length / spacing.low, confidence)


def wave_speed_from_harmonics(frequencies: np.ndarray, length: float, *,
                              orders: np.ndarray | None = None,
                              confidence: float = 0.95) -> Estimate:
    """Strain-wave speed c [m/s] from successive natural frequencies [Hz].

    A rod fixed at the ship with the cage's mass at its tip has natural frequencies
    f_n → n·c/(2L) at high order (ωL/c · tan(ωL/c) = mL/M_CG), so the spacing is
    Δf = c/(2L) (the paper's 0.5 c/L); Δf by least squares of f on the mode number
    (``orders``, default consecutive), c = 2LΔf with the interval scaled alike.  At low
    orders the spacing is a little below c/(2L): by about mL/(M_CG π² n(n+1)) between
    the modes at kL ≈ nπ and (n+1)π — 2 % for the paper's 2nd-4th modes at 1730 m
    (mL/M_CG = 0.67), so c from low orders is biased low by that much.
    """
    spacing = _spacing(frequencies, orders, confidence)
    return Estimate(2.0 * length * spacing.value, 2.0 * length * spacing.low,
                    2.0 * length * spacing.high, confidence)


def axial_stiffness(wave_speed: Estimate, mass_per_length: float,
                    mass_half_width: float = 0.0) -> Estimate:
    """EA = m c² [N] (paper eq. 20) from c [m/s] and m ± half-width [kg/m].

    First-order propagation of independent errors: relative half-width
    sqrt((δm/m)² + (2 δc/c)²), δc the half-width of the c interval; the confidence is
    that of c (give m's half-width at the same confidence).
    """
    value = mass_per_length * wave_speed.value**2
    relative = math.hypot(mass_half_width / mass_per_length,
                          2.0 * wave_speed.half_width / wave_speed.value)
    return Estimate(value, value * (1.0 - relative), value * (1.0 + relative),
                    wave_speed.confidence)
