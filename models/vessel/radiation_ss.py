"""State-space model of the radiation memory, fitted to K(t) by realization.

The time-domain model replaces the convolution μ(t) = ∫₀ᵗ K(t−τ) ẋ(τ) dτ
(6 outputs, N and N·m) by

    ż = A z + B ẋ,     μ = C z,      so that  K(t) ≈ C e^{At} B,

with a few dozen states z. Why state space rather than the convolution: a
convolution over a 40–60 s memory at a 50 ms step costs ~1000 × 36 products
per step and makes the velocity history part of the FMU state (to be
serialised); the state-space model costs one (n×n) product per step, its
states are ordinary ODE states for any integrator (variable step included),
and its stability can be checked once, here.

Fit: the Eigensystem Realization Algorithm (Kung 1978; Juang & Pappa 1985;
Kristiansen, Egeland & Hjulstad 2005 for radiation kernels) on K(t) sampled
every ``dt``: the block-Hankel matrix of the samples is truncated by SVD to
``order`` states (balanced realization), giving a discrete system
(A_d, B, C) with K(k·dt) ≈ C A_d^k B; then A = log(A_d)/dt. The kernel is
first scaled by √|K_ii(0)| per dof so that translations and rotations weigh
alike. A realization with any eigenvalue of A with Re ≥ 0 is rejected and
the order lowered until it is stable; if none is, ValueError.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RadiationStateSpace:
    """ż = A z + B ẋ, μ = C z (units: μ in N, N·m for ẋ in m/s, rad/s)."""

    A: np.ndarray   # (n, n), 1/s
    B: np.ndarray   # (n, 6)
    C: np.ndarray   # (6, n)

    def kernel(self, t: np.ndarray) -> np.ndarray:
        """K(t) = C e^{At} B of the model, shape (len(t), 6, 6)."""
        lam, vec = np.linalg.eig(self.A)
        left = self.C @ vec
        right = np.linalg.solve(vec, self.B)
        return np.einsum("im,tm,mj->tij", left, np.exp(np.outer(t, lam)), right).real

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """K(iω) = C (iωI − A)⁻¹ B, shape (len(omega), 6, 6); compare with
        B(ω) + iω(A(ω) − A∞) of the database."""
        eye = np.eye(len(self.A))
        return np.array([self.C @ np.linalg.solve(1j * w * eye - self.A, self.B) for w in omega])

    @property
    def stable(self) -> bool:
        return bool(np.all(np.linalg.eigvals(self.A).real < 0))


def _realize(h0, h1, n, ndof):
    u, s, vt = np.linalg.svd(h0, full_matrices=False)
    root = np.sqrt(s[:n])
    ad = (u[:, :n].T @ h1 @ vt[:n].T) / np.outer(root, root)
    b = (root[:, None] * vt[:n])[:, :ndof]
    c = (u[:, :n] * root)[:ndof]
    return ad, b, c


def fit_state_space(t: np.ndarray, kernel: np.ndarray, order: int = 36, dt: float = 0.25) -> RadiationStateSpace:
    """Realize K(t) ((len(t), 6, 6) on a uniform grid t from 0) as a stable
    state-space model of at most ``order`` states, from samples every ``dt`` s
    (a multiple of the grid step) over the whole of t."""
    step = t[1] - t[0]
    stride = int(round(dt / step))
    if stride < 1 or not np.isclose(stride * step, dt):
        raise ValueError(f"dt = {dt} s must be a multiple of the kernel's time step {step} s")
    samples = kernel[::stride]
    ndof = kernel.shape[1]
    scale = np.sqrt(np.abs(np.diagonal(kernel[0])))
    scale = np.where(scale > 1e-12 * scale.max(), scale, 1.0)
    y = samples / np.outer(scale, scale)[None]
    r = (len(y) - 1) // 2
    if order > ndof * r:
        raise ValueError(f"order {order} exceeds the Hankel rank {ndof * r} available from {len(y)} samples")
    h0 = np.block([[y[i + j] for j in range(r)] for i in range(r)])
    h1 = np.block([[y[i + j + 1] for j in range(r)] for i in range(r)])
    for n in range(order, 0, -1):
        ad, b, c = _realize(h0, h1, n, ndof)
        lam, vec = np.linalg.eig(ad)
        if np.all(np.abs(lam) < 1.0) and not np.any((np.abs(lam.imag) < 1e-12) & (lam.real <= 0)):
            a = (vec @ np.diag(np.log(lam) / dt) @ np.linalg.inv(vec)).real
            return RadiationStateSpace(a, b * scale[None, :], scale[:, None] * c)
    raise ValueError("no stable state-space realization of the radiation kernel was found")
