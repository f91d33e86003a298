"""Hydrostatics of a closed hull mesh cut by the calm free surface z = 0.

The hull is placed by a pose (see :mod:`models.vessel.kinematics`; the zero
pose is the body frame itself), its triangles are clipped at z = 0 and every
quantity is a surface integral over the wetted part S (normal n into the
fluid) by the divergence theorem, the waterplane lid contributing nothing
because z = 0 on it:

    V = ∫ z n_z dS,  V·x_B = ∫ x z n_z dS,  V·z_B = ∫ ½ z² n_z dS,
    A_wp = −∫ n_z dS,  ∫_wp f(x, y) dA = −∫ f n_z dS.

The integrands are polynomials of degree ≤ 2, so the quadrature of
:mod:`models.vessel.wetted` makes these exact for the meshed (faceted) hull
(they are the vertical components of the resultants of these fields).
Earth frame, SI units; second moments of the waterplane are about its
centroid F, the restoring matrix is about the centre of gravity G.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import check_pose
from .mesh import Mesh
from .wetted import WettedSurface


@dataclass(frozen=True)
class Hydrostatics:
    """Hydrostatic properties (earth frame, m, m², m³, m⁴; about G where noted).

    ``volume`` displaced volume; ``centre_of_buoyancy`` B; ``waterplane_area``;
    ``waterplane_centroid`` F (x, y, 0); ``waterplane_inertia`` the second
    moments (I_xx = ∫y², I_yy = ∫x², I_xy = ∫xy) about axes through F;
    ``cog`` G used for the metacentric heights and the restoring matrix."""

    volume: float
    centre_of_buoyancy: np.ndarray
    waterplane_area: float
    waterplane_centroid: np.ndarray
    waterplane_inertia: np.ndarray  # (I_xx, I_yy, I_xy) about F
    cog: np.ndarray
    rho: float
    g: float

    @property
    def bm_t(self) -> float:
        """Transverse metacentric radius BM_T = I_xx / V, m."""
        return self.waterplane_inertia[0] / self.volume

    @property
    def bm_l(self) -> float:
        """Longitudinal metacentric radius BM_L = I_yy / V, m."""
        return self.waterplane_inertia[1] / self.volume

    @property
    def gm_t(self) -> float:
        """Transverse metacentric height GM_T = z_B + BM_T − z_G, m."""
        return self.centre_of_buoyancy[2] + self.bm_t - self.cog[2]

    @property
    def gm_l(self) -> float:
        """Longitudinal metacentric height GM_L = z_B + BM_L − z_G, m."""
        return self.centre_of_buoyancy[2] + self.bm_l - self.cog[2]

    def restoring_matrix(self) -> np.ndarray:
        """(6, 6) linear restoring matrix C about G: the change of the pressure
        force/moment (about the moving G) is −C·δη for a small displacement δη
        of the pose (translation of G, rotation about G). Gravity, acting at G,
        has no moment about G and no stiffness. C is not symmetric when B is
        not on G's vertical (C46, C56 ≠ 0: the hull is then not in
        equilibrium). Units N/m, N, N·m/rad."""
        rg = self.rho * self.g
        a = self.waterplane_area
        fx, fy = self.waterplane_centroid[:2] - self.cog[:2]
        ixx, iyy, ixy = self.waterplane_inertia
        v = self.volume
        b = self.centre_of_buoyancy - self.cog
        c = np.zeros((6, 6))
        c[2, 2] = rg * a
        c[2, 3] = c[3, 2] = rg * a * fy
        c[2, 4] = c[4, 2] = -rg * a * fx
        c[3, 3] = rg * (ixx + a * fy ** 2 + v * b[2])
        c[4, 4] = rg * (iyy + a * fx ** 2 + v * b[2])
        c[3, 4] = c[4, 3] = -rg * (ixy + a * fx * fy)
        c[3, 5] = -rg * v * b[0]
        c[4, 5] = -rg * v * b[1]
        return c


def hydrostatics(mesh: Mesh, cog=(0.0, 0.0, 0.0), pose=np.zeros(6), *, rho: float = 1025.0,
                 g: float = 9.81) -> Hydrostatics:
    """Hydrostatics of ``mesh`` (closed, body frame) placed at ``pose`` in calm
    water; ``cog`` is G in the body frame (m). Raises ValueError if the hull
    is not afloat (nothing, or everything, below z = 0)."""
    cog = np.asarray(cog, float)

    def moments(x, y, z, _height):
        return np.stack([z, x * z, y * z, 0.5 * z * z, np.ones_like(z), x, y, y * y, x * x, x * y], axis=1)

    # row 2 of the resultant of a field f is −∫ f n_z dS
    s_z, s_xz, s_yz, s_zz, area, s_x, s_y, s_yy, s_xx, s_xy = WettedSurface(mesh, cog).resultant(
        pose, lambda x, y, z: z, moments)[2]
    volume = -s_z
    if volume <= 0.0 or area <= 1e-9 * mesh.extent ** 2:
        raise ValueError("the hull does not pierce the free surface in this pose "
                         f"(displaced volume {volume:g} m³, waterplane area {area:g} m²)")
    centre = -np.array([s_xz, s_yz, s_zz]) / volume
    fx, fy = s_x / area, s_y / area
    inertia = np.array([s_yy - fy * fy * area, s_xx - fx * fx * area, s_xy - fx * fy * area])
    g_earth = cog + check_pose(pose)[:3]
    return Hydrostatics(volume, centre, area, np.array([fx, fy, 0.0]), inertia, g_earth, rho, g)
