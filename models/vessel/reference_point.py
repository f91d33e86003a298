"""Move linear hydrodynamic coefficients from one reference point to another.

The database holds A(ω), B(ω), A∞ and the excitation with rotations and moments about
the G it was built for (G₀); a vessel whose G₁ differs (the ``cog.*`` parameters) needs
them about G₁. With r = G₀ − G₁, the small motion ξ₁ = (u, θ) about G₁ moves G₀ by
u + θ × r, i.e. ξ₀ = T ξ₁ with

    T = [[I, −[r×]], [0, I]],

and a force/moment (F, M₀) about G₀ is (F, M₀ + r × F) = Tᵀ f₀ about G₁. Hence
A₁ = Tᵀ A₀ T (likewise B, A∞, K(t)) and X₁ = Tᵀ X₀. SI units, earth axes at rest.
"""
from __future__ import annotations

import numpy as np


def motion_transform(old, new) -> np.ndarray:
    """(6, 6) T with ξ_old = T ξ_new for reference points ``old``, ``new`` (m)."""
    rx, ry, rz = np.asarray(old, float) - np.asarray(new, float)
    cross = np.array([[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]])
    t = np.eye(6)
    t[:3, 3:] = -cross
    return t


def shift_matrix(matrix: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Tᵀ·A·T for a (…, 6, 6) stack of motion-to-force matrices."""
    return np.einsum("ki,...kl,lj->...ij", transform, matrix, transform)


def shift_force(force: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Tᵀ·X for a (…, 6) stack of force/moment vectors (real or complex)."""
    return force @ transform
