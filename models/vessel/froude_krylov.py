"""Froude-Krylov + hydrostatic force on the vessel, non-linear or linear.

Both models return the force of the undisturbed incident-wave pressure
(hydrostatic part included; the weight is NOT included) as a (6,) array
``(Fx, Fy, Fz, Mx, My, Mz)``: N and N·m, earth axes, moment about the centre
of gravity G. Pose and wave conventions: :mod:`models.vessel.kinematics`,
:mod:`models.vessel.waves`.

* :class:`NonlinearFroudeKrylov` integrates the Wheeler-stretched pressure
  over the instantaneous wetted surface of the placed hull every call (MOTSIM's
  approach): F = −∫ p n dS, M = −∫ p (r − r_G) × n dS.
* :class:`LinearFroudeKrylov` is the fallback: buoyancy at rest − C·η plus
  Σ Re[a_j X_FK(ω_j, β_j) e^{i(ε_j − ω_j t)}] with C the restoring matrix and
  X_FK the frequency-domain Froude-Krylov coefficients, both about G and from
  the mean wetted surface (no dependence on the body's horizontal drift).

The caller chooses; with the non-linear model, only the diffraction part of
the frequency-domain excitation may be added (the Froude-Krylov part is in
here), with the linear one the full excitation is FK (here) + diffraction.
"""

from __future__ import annotations

import numpy as np

from .hydrostatics import Hydrostatics
from .kinematics import check_pose
from .mesh import Mesh
from .waves import WaveField
from .wetted import WettedSurface

try:
    from . import wetted_kernels
except ImportError:        # no numba: the vectorised resultant, NumPy only
    wetted_kernels = None


def _check_time(t: float) -> None:
    if not np.isfinite(t):
        raise ValueError(f"time t must be finite, got {t!r}")


class NonlinearFroudeKrylov:
    """Pressure force on the instantaneous wetted surface of a closed hull.

    mesh: closed hull (body frame, normals into the fluid); cog: G in the body
    frame (m); rho (kg/m³), g (m/s²); ``compiled``: use the numba kernels of
    :mod:`models.vessel.wetted_kernels` when numba is importable (same result to
    round-off, 2.3× faster on the default ship), else the vectorised NumPy resultant."""

    def __init__(self, mesh: Mesh, cog, rho: float = 1025.0, g: float = 9.81, compiled: bool = True):
        mesh.check_closed()
        self.surface = WettedSurface(mesh, cog)
        self.rho, self.g = rho, g
        use = compiled and wetted_kernels is not None
        self.kernels = wetted_kernels.CompiledResultant(self.surface) if use else None

    @property
    def method(self) -> str:
        """Which resultant runs, for a log line."""
        if self.kernels is not None:
            return "compiled kernels (numba)"
        return "NumPy only (numba is not importable in this host: about half the speed)"

    def force(self, pose, t: float, waves: WaveField) -> np.ndarray:
        """(6,) force and moment about G, earth axes, for ``pose`` at time ``t`` (s)."""
        _check_time(t)
        if self.kernels is not None and waves.k.size:
            return self.rho * self.g * self.kernels.stretched_head(check_pose(pose), t, waves)

        def clearance(x, y, z):
            return z - waves.elevation(x, y, t)

        def head(x, y, z, heights):
            return waves.stretched_head(x, y, z, heights, t)

        return self.rho * self.g * self.surface.resultant(pose, clearance, head)


class LinearFroudeKrylov:
    """Linear restoring + linear Froude-Krylov force about G.

    hydrostatics: of the hull at rest (gives the buoyancy at rest and C);
    fk_coefficients(omega, direction) -> (n, 6) complex X_FK per unit wave
    amplitude, capytaine's e^{−iωt} convention (e.g. HydroDatabase.froude_krylov)."""

    def __init__(self, hydrostatics: Hydrostatics, fk_coefficients):
        hs = hydrostatics
        weight_of_water = hs.rho * hs.g * hs.volume
        arm = hs.centre_of_buoyancy - hs.cog
        self.rest = np.array([0.0, 0.0, weight_of_water, weight_of_water * arm[1], -weight_of_water * arm[0], 0.0])
        self.stiffness = hs.restoring_matrix()
        self.fk_coefficients = fk_coefficients

    def force(self, pose, t: float, waves: WaveField) -> np.ndarray:
        """(6,) force and moment about G, earth axes; angles of ``pose`` taken as small."""
        pose = check_pose(pose)
        _check_time(t)
        f = self.rest - self.stiffness @ pose
        if waves.amplitude.size:
            x = self.fk_coefficients(waves.omega, waves.direction)
            phasor = waves.amplitude * np.exp(1j * (waves.phase - waves.omega * t))
            f = f + (phasor @ x).real
        return f


def linear_froude_krylov_coefficients(mesh: Mesh, cog, omega, direction, rho: float = 1025.0,
                                      g: float = 9.81) -> np.ndarray:
    """(len(omega), len(direction), 6) complex X_FK per unit amplitude: the
    linear Airy pressure ρg e^{kz} e^{ik(x cosβ + y sinβ)} (deep water, capytaine's
    e^{−iωt} convention) integrated over the calm wetted surface at rest with
    the same clipping and quadrature as the non-linear model, moments about G.
    The linear fallback then equals the non-linear model in small waves."""
    k = np.asarray(omega, float) ** 2 / g
    beta = np.asarray(direction, float)

    def airy(x, y, z, _height):
        along = np.multiply.outer(x, np.cos(beta)) + np.multiply.outer(y, np.sin(beta))
        pressure = np.exp(np.multiply.outer(z, k)[:, :, None] + 1j * np.multiply.outer(along, k).transpose(0, 2, 1))
        return pressure.reshape(len(z), -1)

    x = rho * g * WettedSurface(mesh, cog).resultant(np.zeros(6), lambda x, y, z: z, airy)
    return x.T.reshape(len(k), len(beta), 6)
