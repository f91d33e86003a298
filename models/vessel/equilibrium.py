"""Static equilibrium of the floating vessel: heave, roll and pitch at which
the pressure force balances the weight and a given external load.

Horizontal modes (surge, sway, yaw) carry no hydrostatic stiffness; they are
held at the start pose (moorings are the caller's). Newton's method on
(z, roll, pitch) with a finite-difference Jacobian, so it works with either
Froude-Krylov model (:mod:`models.vessel.froude_krylov`) in calm water.
Earth axes, about G, SI units.
"""

from __future__ import annotations

import numpy as np

from . import checks
from .waves import WaveField

_VERTICAL = [2, 3, 4]                 # heave, roll, pitch
_STEP = np.array([1e-4, 1e-5, 1e-5])  # m, rad, rad: finite-difference steps


def static_equilibrium(model, mass: float, external=np.zeros(6), start=np.zeros(6), g: float = 9.81,
                       tol: float = 1e-9, max_iter: int = 30) -> np.ndarray:
    """Pose (6,) of equilibrium for a vessel of ``mass`` (kg) whose pressure
    force is ``model.force(pose, t, waves)``; ``external`` is the other load
    (6,) (N, N·m, earth axes, about G) or a callable ``external(pose) -> (6,)``
    (e.g. a tether pull whose moment arm turns with the trim). Weight acts at
    G: no moment. Raises ValueError if Newton does not converge (|step| < tol
    in m/rad) within ``max_iter`` iterations, e.g. when the load sinks the hull."""
    checks.positive(mass=mass, g=g)
    calm = WaveField.calm(g)
    load = external if callable(external) else (lambda pose, e=checks.finite("external", external): e)
    weight = np.array([0.0, 0.0, -mass * g, 0.0, 0.0, 0.0])

    def residual(pose):
        return (model.force(pose, 0.0, calm) + weight + load(pose))[_VERTICAL]

    pose = checks.finite("start", start).copy()
    for _ in range(max_iter):
        r = residual(pose)
        jac = np.empty((3, 3))
        for j, (dof, h) in enumerate(zip(_VERTICAL, _STEP)):
            probe = pose.copy()
            probe[dof] += h
            jac[:, j] = (residual(probe) - r) / h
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
