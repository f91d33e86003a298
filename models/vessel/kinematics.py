"""Rigid-body pose of the vessel: from body-frame points to earth-frame points.

Frames (both right-handed, z up): the earth frame has its origin on the mean
sea surface; the body frame (x forward, y port) coincides with it when the
vessel is at rest in its reference position.

A pose is ``(x, y, z, roll, pitch, yaw)``: the displacement of the centre of
gravity G from its rest position, in m along the earth axes, and Z-Y-X
Euler angles in rad (R = Rz(yaw)·Ry(pitch)·Rx(roll)), the rotation being
about G. A body point r_b is then at ``r_G + t + R·(r_b − r_G)``. Positive
roll lowers the starboard side, positive pitch lowers the bow, positive yaw
turns the bow to port. For small angles R ≈ I + [α×], α = (roll, pitch, yaw),
the convention of the linear restoring and radiation matrices about G.
"""

from __future__ import annotations

import math

import numpy as np

from .checks import finite


def _rows(roll: float, pitch: float, yaw: float) -> tuple[tuple[float, float, float], ...]:
    """The rows of R = Rz(yaw)·Ry(pitch)·Rx(roll), in plain floats."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(3, 3) rotation body → earth, R = Rz(yaw)·Ry(pitch)·Rx(roll)."""
    return np.array(_rows(roll, pitch, yaw))


def rotate(roll: float, pitch: float, yaw: float, vector) -> tuple[float, float, float]:
    """R·v for one body-frame vector v (3 floats), in plain floats: ~10× cheaper than
    ``rotation_matrix(...) @ v`` for a single vector (the vessel's sheave arm, every
    step)."""
    vx, vy, vz = vector
    (a, b, c), (d, e, f), (g, h, i) = _rows(roll, pitch, yaw)
    return a * vx + b * vy + c * vz, d * vx + e * vy + f * vz, g * vx + h * vy + i * vz


def check_pose(pose) -> np.ndarray:
    """Pose as a (6,) float array; ValueError if its shape is wrong or it holds NaN/inf."""
    p = finite("pose", pose)
    if p.shape != (6,):
        raise ValueError(f"pose must be (x, y, z, roll, pitch, yaw), got shape {p.shape}")
    return p


def place(points_rel_cog: np.ndarray, cog: np.ndarray, pose) -> tuple[np.ndarray, np.ndarray]:
    """Earth-frame positions of body points given relative to G (n, 3), and
    the earth-frame position of G, for ``pose``."""
    p = check_pose(pose)
    g_earth = cog + p[:3]
    return points_rel_cog @ rotation_matrix(*p[3:]).T + g_earth, g_earth
