"""Static equilibrium of the floating vessel: heave, roll and pitch at which
the pressure force balances the weight and a given external load.

Horizontal modes (surge, sway, yaw) carry no hydrostatic stiffness; they are
held at the start pose (moorings are the caller's). Newton's method on
(z, roll, pitch) with a finite-difference Jacobian, so it works with either
Froude-Krylov model (:mod:`models.vessel.froude_krylov`) in calm water;
:func:`restoring_stiffness` is the same Jacobian at a pose, for the stability of
the equilibrium found. Earth axes, about G, SI units.
"""

from __future__ import annotations

import numpy as np

from . import checks
from .waves import WaveField

_VERTICAL = [2, 3, 4]                 # heave, roll, pitch
_STEP = np.array([1e-4, 1e-5, 1e-5])  # m, rad, rad: finite-difference steps


def _residual(model, mass: float, external, g: float):
    """residual(pose) -> (3,): heave force, roll and pitch moments of the pressure, the
    weight and ``external`` (6,) or ``external(pose)``, in calm water (N, N·m)."""
    calm = WaveField.calm(g)
    load = external if callable(external) else (lambda pose, e=checks.finite("external", external): e)
    weight = np.array([0.0, 0.0, -mass * g, 0.0, 0.0, 0.0])

    def residual(pose):
        return (model.force(pose, 0.0, calm) + weight + load(pose))[_VERTICAL]
    return residual


def _jacobian(residual, pose: np.ndarray, r: np.ndarray) -> np.ndarray:
    """(3, 3) forward-difference ∂residual/∂(z, roll, pitch) at ``pose`` (r = residual(pose))."""
    jac = np.empty((3, 3))
    for j, (dof, h) in enumerate(zip(_VERTICAL, _STEP)):
        probe = pose.copy()
        probe[dof] += h
        jac[:, j] = (residual(probe) - r) / h
    return jac


def restoring_stiffness(model, mass: float, pose, external=np.zeros(6), g: float = 9.81) -> np.ndarray:
    """(3, 3) restoring stiffness K = −∂F/∂(z, roll, pitch) in heave, roll and pitch at
    ``pose`` (N/m, N, N·m/rad; rows force, columns motion) of the same loads as
    :func:`static_equilibrium` (finite differences): the equilibrium is stable when the
    symmetric part of K is positive definite (K₄₄ ≈ ρgV·GM_T, K₅₅ ≈ ρgV·GM_L for a free
    hull; a tether pull at a sheave above G takes off T·(z_A − z_G))."""
    checks.positive(mass=mass, g=g)
    residual = _residual(model, mass, external, g)
    pose = checks.finite("pose", pose).copy()
    return -_jacobian(residual, pose, residual(pose))


def static_equilibrium(model, mass: float, external=np.zeros(6), start=np.zeros(6), g: float = 9.81,
                       tol: float = 1e-9, max_iter: int = 30) -> np.ndarray:
    """Pose (6,) of equilibrium for a vessel of ``mass`` (kg) whose pressure
    force is ``model.force(pose, t, waves)``; ``external`` is the other load
    (6,) (N, N·m, earth axes, about G) or a callable ``external(pose) -> (6,)``
    (e.g. a tether pull whose moment arm turns with the trim). Weight acts at
    G: no moment. Raises ValueError if Newton does not converge (|step| < tol
    in m/rad) within ``max_iter`` iterations, e.g. when the load sinks the hull."""
    checks.positive(mass=mass, g=g)
    residual = _residual(model, mass, external, g)
    pose = checks.finite("start", start).copy()
    for _ in range(max_iter):
        r = residual(pose)
        jac = _jacobian(residual, pose, r)
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            raise ValueError("static equilibrium not found: no hydrostatic stiffness at this pose "
                             "(hull out of the water or submerged)") from None
        pose[_VERTICAL] += step
        if np.abs(step).max() < tol:
            return pose
    raise ValueError(f"static equilibrium not found in {max_iter} iterations (last step {np.abs(step).max():g}); "
                     "is the load more than the hull can float?")
