"""Retardation function numerics on an analytic pair (no BEM involved).

B(ω) = c·ω² e^{−ω²} ⇔ K(t) = (2/π)·c·(√π/8)(2 − t²) e^{−t²/4}, and
A(ω) − A∞ = (2/π) P∫₀^∞ B(u)/(u² − ω²) du (Kramers-Kronig), evaluated
independently with scipy's Cauchy-weight quadrature."""

import numpy as np
import pytest
from scipy.integrate import quad

from models.vessel.radiation import (added_mass_inf_from_kernel, damping_from_kernel, fourier_weights,
                                     ogilvie_added_mass_inf, retardation_function)

C = 1.0e6
A_INF = 3.0e5


def damping(w):
    return C * w ** 2 * np.exp(-w ** 2)


def kernel_exact(t):
    return 2 / np.pi * C * np.sqrt(np.pi) / 8 * (2 - t ** 2) * np.exp(-t ** 2 / 4)


def added_mass(w):
    """A∞ + (2/π) P∫ B(u)/(u² − ω²) du, the principal value by quad's Cauchy weight."""
    pv = quad(lambda u: damping(u) / (u + w), 0, 12, weight="cauchy", wvar=w, limit=400)[0]
    return A_INF + 2 / np.pi * pv


@pytest.fixture(scope="module")
def pair():
    omega = np.linspace(0.05, 6.0, 120)        # B(6) = 8e-15·c: tail negligible
    t = np.arange(0.0, 30.0, 0.05)
    k = retardation_function(omega, damping(omega)[:, None], t)[:, 0]
    return omega, t, k


def test_fourier_weights_exact_for_piecewise_linear():
    x = np.array([0.0, 0.4, 1.5, 2.0])
    f = np.array([1.0, -2.0, 0.5, 3.0])
    s = np.array([0.0, 1e-4, 0.7, 9.0])
    for si, got in zip(s, fourier_weights(x, s) @ f):
        ref = sum(quad(lambda u: np.interp(u, x, f) * np.cos(si * u), a, b)[0]
                  + 1j * quad(lambda u: np.interp(u, x, f) * np.sin(si * u), a, b)[0]
                  for a, b in zip(x[:-1], x[1:]))
        assert abs(got - ref) < 1e-12 * np.abs(f).sum()


def test_kernel_matches_closed_form(pair):
    omega, t, k = pair
    # piecewise-linear B on Δω = 0.05: error ~ Δω²/12·max|B''| ≈ 1e-3 of K(0)
    np.testing.assert_allclose(k, kernel_exact(t), atol=2e-3 * kernel_exact(0.0))


def test_damping_rebuilt_from_kernel(pair):
    omega, t, k = pair
    rebuilt = damping_from_kernel(t, k, omega)
    np.testing.assert_allclose(rebuilt, damping(omega), atol=5e-3 * damping(1.0))


def test_ogilvie_recovers_added_mass_inf(pair):
    omega, t, k = pair
    a = np.array([added_mass(w) for w in omega])
    per_frequency = ogilvie_added_mass_inf(t, k, omega, a)
    # worst at the lowest ω, where 1/ω amplifies the linear interpolation of B ~ ω² (0.5 %)
    np.testing.assert_allclose(per_frequency, A_INF, rtol=1e-2)
    assert added_mass_inf_from_kernel(t, k, omega, a) == pytest.approx(A_INF, rel=1e-3)


def test_cubic_tail_closed_form():
    """Beyond ω_N the damping continues as B(ω_N)(ω_N/ω)³: compare with a direct
    quadrature of the extended B (data exactly on that law, linear to 0 below)."""
    w_n = 2.0
    omega = np.linspace(1.0, w_n, 400)
    b = (w_n / omega) ** 3
    t = np.array([0.0, 0.2, 1.0, 5.0])
    k = retardation_function(omega, b[:, None], t)[:, 0]

    def extended(w):
        return w / omega[0] * b[0] if w < omega[0] else (w_n / w) ** 3

    for ti, ki in zip(t, k):
        ref = 2 / np.pi * (quad(lambda w: extended(w) * np.cos(w * ti), 0, 1.0)[0]
                           + quad(lambda w: extended(w) * np.cos(w * ti), 1.0, 400.0, limit=4000)[0])
        # data interpolation (Δω = 2.5e-3) and the quadrature cut at 400 rad/s: < 1e-4
        assert ki == pytest.approx(ref, abs=1e-4 * k[0])
