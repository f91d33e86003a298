"""Undisturbed incident wave field: a long-crested sum of linear (Airy)
components in deep water, and the pressure it exerts.

Earth frame, z up, origin on the mean free surface; SI units. The waves
travel in the direction β (rad, from +x towards +y: β = π is head seas for a
ship heading +x); component j has amplitude a_j (m), circular frequency ω_j
(rad/s), wavenumber k_j = ω_j²/g (deep water) and phase ε_j (rad):

    ζ(x, y, t) = Σ a_j cos θ_j,   θ_j = k_j s − ω_j t + ε_j,   s = x cos β + y sin β

i.e. Re[a_j e^{iε_j} e^{i k_j s} e^{−iω_j t}], capytaine's
convention, so a frequency-domain coefficient X (per unit amplitude) gives
the force Re[a_j X e^{iε_j} e^{−iω_j t}].

Pressure (hydrostatic included), Wheeler-stretched:

    p = ρ g [ −z + Σ a_j cos θ_j · exp(k_j (z − ζ)) ]       for z ≤ ζ

Why this choice: (1) to first order in wave steepness it is the linear Airy
pressure −ρgz + ρg Σ a_j cos θ_j e^{k_j z}, so small-wave results match the
linear frequency-domain Froude-Krylov force; (2) it vanishes exactly on the
incident free surface z = ζ under crests and troughs alike, so clipping the
wetted surface at ζ leaves no pressure jump at the waterline (plain Airy
pressure extrapolated above z = 0 overshoots under crests, and evaluated
below z = 0 it is ρgk ζ² ≠ 0 at a trough's surface); (3) the exponential is
never above 1. Its second-order time-mean at a fixed depth is
−ρ g a I₁(ka) e^{kz} ≈ −½ ρ g k a² e^{kz}, a set-down of the same sign and
surface value as Bernoulli's −½ρ|∇φ|² = −½ ρ g k a² e^{2kz}: in steep waves
it gives a mean downward (sinkage) force on a submerged bottom.
"""

from __future__ import annotations

import numpy as np

from . import checks


_HORNER_MIN = 4   # components from which equally spaced wavenumbers are summed by Horner's rule


class WaveField:
    """Long-crested sum of deep-water Airy components (see module doc).

    amplitude, omega, phase: arrays of equal length (m, rad/s, rad);
    direction: β (rad). When the wavenumbers are equally spaced (as
    :meth:`jonswap` makes them) the sums Σ c_j e^{k_j u} are evaluated by
    Horner's rule in q = e^{Δk·u}: one complex multiply-add per component and
    point instead of a cosine and an exponential, ~9× faster for 100
    components."""

    def __init__(self, amplitude, omega, direction: float, phase=0.0, g: float = 9.81):
        a = np.atleast_1d(checks.finite("wave amplitude", amplitude))
        w = np.atleast_1d(checks.finite("wave omega", omega))
        a, w, e = np.broadcast_arrays(a, w, np.atleast_1d(checks.finite("wave phase", phase)))
        if a.ndim != 1 or np.any(a < 0) or np.any(w <= 0):
            raise ValueError("wave amplitudes must be a 1-D array >= 0 and frequencies > 0")
        checks.positive(g=g)
        self.direction = float(checks.finite("wave direction", direction))
        self.amplitude, self.omega, self.phase = (np.array(v, float) for v in (a, w, e))
        self.g = g
        self.k = self.omega ** 2 / g
        dk = np.diff(self.k)
        self._horner = len(self.k) >= _HORNER_MIN and np.allclose(dk, dk[0], rtol=1e-9, atol=0.0)
        self._cos, self._sin = np.cos(self.direction), np.sin(self.direction)

    @classmethod
    def regular(cls, height: float, period: float, direction: float, phase: float = 0.0, g: float = 9.81):
        """One component of crest-to-trough ``height`` (m), ``period`` (s), direction (rad)."""
        checks.positive(period=period)
        return cls(0.5 * height, 2 * np.pi / period, direction, phase, g)

    @classmethod
    def calm(cls, g: float = 9.81):
        """No waves: ζ = 0 and p = −ρgz."""
        return cls([], [], 0.0, g=g)

    @classmethod
    def jonswap(cls, hs: float, tp: float, gamma: float, direction: float, seed: int,
                n_components: int = 100, band=(0.5, 3.0), g: float = 9.81):
        """Random-phase realisation of a JONSWAP spectrum of significant height
        ``hs`` (m), peak period ``tp`` (s) and peak enhancement ``gamma``.

        S(ω) ∝ ω⁻⁵ exp(−1.25 (ω_p/ω)⁴) γ^exp(−(ω−ω_p)²/(2σ²ω_p²)), σ = 0.07
        below ω_p and 0.09 above, on ``band`` × ω_p, scaled so that Σ a_j²/2 =
        Hs²/16 exactly. Components sit at the centres of ``n_components``
        equal wavenumber bins (a_j = √(2 S(ω_j) Δω_j), Δω_j = g Δk / 2ω_j): the
        record never repeats (the ω_j are incommensurate) and the sums run by
        Horner's rule. Phases uniform on [0, 2π) from ``numpy.random.default_rng(seed)``."""
        checks.positive(hs=hs, tp=tp, gamma=gamma, g=g)
        if int(n_components) != n_components or n_components < _HORNER_MIN:
            raise ValueError(f"n_components must be an integer >= {_HORNER_MIN}, got {n_components!r}")
        lo, hi = band
        if not 0 < lo < 1 < hi:
            raise ValueError(f"band must bracket the peak as (lo < 1 < hi) × ω_p, got {band!r}")
        wp = 2 * np.pi / tp
        k_lo, k_hi = (lo * wp) ** 2 / g, (hi * wp) ** 2 / g
        dk = (k_hi - k_lo) / n_components
        k = k_lo + dk * (np.arange(n_components) + 0.5)
        w = np.sqrt(g * k)
        sigma = np.where(w <= wp, 0.07, 0.09)
        shape = w ** -5 * np.exp(-1.25 * (wp / w) ** 4) * gamma ** np.exp(-((w - wp) ** 2) / (2 * sigma ** 2 * wp ** 2))
        energy = shape * g * dk / (2 * w)                  # S(ω_j)Δω_j up to the scale
        a = np.sqrt(2 * energy * (hs ** 2 / 16) / energy.sum())
        phase = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, n_components)
        return cls(a, w, direction, phase, g)

    def _series(self, s: np.ndarray, decay, t: float) -> np.ndarray:
        """Σ_j a_j e^{k_j·decay} cos(k_j s − ω_j t + ε_j) at every point (decay: m, ≤ 0)."""
        if self.k.size == 0:
            return np.zeros(np.shape(s))
        if self._horner:
            c = self.amplitude * np.exp(1j * (self.phase - self.omega * t))
            u = decay + 1j * s
            return (np.exp(self.k[0] * u) * np.polyval(c[::-1], np.exp((self.k[1] - self.k[0]) * u))).real
        terms = self.amplitude * np.cos(np.multiply.outer(s, self.k) + (self.phase - self.omega * t))
        if np.ndim(decay):
            terms = terms * np.exp(np.multiply.outer(decay, self.k))
        return terms.sum(axis=-1)

    def elevation(self, x, y, t: float) -> np.ndarray:
        """ζ (m) at earth-frame points (x, y) (any equal shapes) at time t (s)."""
        s = np.asarray(x, float) * self._cos + np.asarray(y, float) * self._sin
        return self._series(s, 0.0, t)

    def pressure_head(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Pressure over ρg (m) at earth-frame ``points`` (n, 3), Wheeler-stretched
        (module doc), and the elevation ζ above each point; valid for z ≤ ζ."""
        x, y, z = points.T
        s = x * self._cos + y * self._sin
        zeta = self._series(s, 0.0, t)
        return -z + self._series(s, z - zeta, t), zeta
