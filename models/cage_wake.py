"""Wake of the cage: tracked water parcels whose momentum decays (paper §7, MODEL.md §4).

The paper gives only a description; this is the design implemented here.

Frame and signs: z positive DOWN (the tether frame), velocities in m/s, positions in m.

* **Release.** Every ``release_interval`` seconds (τ/40 by default, so the wake is
  resolved independently of the integration step), while the cage moves faster than
  ``v_min``, one parcel is released at the cage's *lee face* (the face behind the cage
  with respect to its motion) with the cage's absolute velocity ``w0 = ż_c``. It
  remembers its direction ``σ = sign(w0)``.
* **Decay.** A parcel's velocity decays exponentially, ``w(t) = w0·exp(−age/τ)``, and it
  moves with it: over a step ``dt`` it travels ``w·τ·(1 − exp(−dt/τ))`` (exact for the
  exponential), τ = ``wake.decay_time`` (2.9 s in the paper).
* **Position relative to the cage.** Each parcel carries its penetration
  ``p = σ·(z_p − z_lee,0)`` measured from the lee face, into the cage, along its own
  direction: ``p = 0`` at release, ``p < 0`` while the cage pulls away from it,
  ``p > 0`` once the parcel has caught up with the cage (it *overtakes*, typically as the
  cage decelerates) or the cage has reversed into it (the cage *passes back through its
  wake*).
* **Contact.** A parcel acts on the cage while ``0 < p < contact_length`` (the vertical
  extent of the cage; the paper's length scale, 2.9 m ≈ cage height). Once
  ``p ≥ contact_length`` it has passed through the cage and is dropped. Parcels older
  than four decay times (2 % of their momentum left) are overwritten (ring buffer).
* **Force.** With ``u_w`` the mean velocity of the parcels in contact, an additional
  force acts on the lee side, along the velocity difference:
  ``F_w = C·(u_w − ż_c)·|u_w − ż_c|`` (N, + down), ``C`` the cage's quadratic drag
  coefficient for the direction of the relative flow (``cage.drag`` times the up/down
  factor). A decelerating cage is pushed on by the water it set moving (momentum from
  wake to cage); a cage reversing through its own wake is braked harder (momentum from
  cage to wake) — the two mechanisms the paper uses to explain its Fig. 7.
  The force is evaluated from the parcel state at the start of each step (explicit in
  the wake, implicit in the cage velocity).

All functions are numba-compiled and work on preallocated arrays (no allocation per
step). The parcel state is four arrays of the ring-buffer length:
``p`` (m), ``w`` (m/s), ``sigma`` (±1), ``active`` (1.0 or 0.0).
"""
from __future__ import annotations

import math

import numpy as np

from models.jit import njit

RELEASES_PER_DECAY_TIME = 40
"""Parcels released per decay time τ: the wake's time resolution is τ/40."""

LIFETIME_DECAY_TIMES = 4.0
"""Parcels are forgotten after this many decay times."""


RING_LENGTH = int(math.ceil(LIFETIME_DECAY_TIMES * RELEASES_PER_DECAY_TIME)) + 1
"""Parcel slots: enough for every parcel younger than its lifetime."""


def new_parcels() -> np.ndarray:
    """Empty parcel state, shape (4, RING_LENGTH): rows p, w, sigma, active."""
    return np.zeros((4, RING_LENGTH))


@njit(inline="always")
def wake_force(u_w, count, cage_velocity, c_down, c_up):
    """Lee-side wake force on the cage (N, + down) and its derivative w.r.t. cage velocity.

    ``c_down`` applies when the relative flow pushes the cage up (cage moving down
    through the water), ``c_up`` when it pushes it down, as for the cage's own drag.
    """
    if count == 0:
        return 0.0, 0.0
    dv = u_w - cage_velocity
    c = c_up if dv > 0.0 else c_down
    return c * dv * abs(dv), -2.0 * c * abs(dv)


@njit(inline="always")
def wake_advance(parcels, dt, decay_time, cage_displacement, contact_length):
    """Move every parcel over one step ``dt`` (s) while the cage moves ``cage_displacement`` (m, + down).

    Returns the mean velocity (m/s, + down) of the parcels then in contact with the cage
    and their count (0.0, 0 when none), for the force over the next step.
    """
    decay = math.exp(-dt / decay_time)
    travel = decay_time * (1.0 - decay)
    total = 0.0
    count = 0
    for k in range(parcels.shape[1]):
        if parcels[3, k] > 0.0:
            dz = parcels[1, k] * travel
            parcels[1, k] *= decay
            pk = parcels[0, k] + parcels[2, k] * (dz - cage_displacement)
            parcels[0, k] = pk
            if pk >= contact_length:
                parcels[3, k] = 0.0
            elif pk > 0.0:
                total += parcels[1, k]
                count += 1
    if count == 0:
        return 0.0, 0
    return total / count, count


@njit(inline="always")
def wake_release(parcels, head, cage_velocity, v_min):
    """Release a parcel at the lee face with the cage's velocity; returns the next ring slot."""
    if abs(cage_velocity) <= v_min:
        return head
    parcels[0, head] = 0.0
    parcels[1, head] = cage_velocity
    parcels[2, head] = 1.0 if cage_velocity > 0.0 else -1.0
    parcels[3, head] = 1.0
    return (head + 1) % parcels.shape[1]
