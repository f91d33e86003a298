"""Wake parcel tracking (decay, overtaking, direction) and its effect on the response (acceptance 6)."""
import math

import numpy as np
import pytest

from harness.inputs.signals import regular_wave
from models.tether.cage_wake import RING_LENGTH, new_parcels, wake_advance, wake_force, wake_release
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters

TAU = 2.9
DT = 0.01


def released(velocity):
    parcels = new_parcels()
    head = wake_release(parcels, 0, velocity, 1e-3)
    assert head == 1
    return parcels


def test_parcel_momentum_decays_exponentially_and_it_travels_the_exact_distance():
    parcels = released(1.0)
    for _ in range(300):                                   # 3 s, cage held still
        wake_advance(parcels, DT, TAU, 0.0, 100.0)
    t = 3.0
    assert parcels[1, 0] == pytest.approx(math.exp(-t / TAU), rel=1e-12)
    assert parcels[0, 0] == pytest.approx(TAU * (1.0 - math.exp(-t / TAU)), rel=1e-12)


def test_parcel_overtakes_a_stopped_cage_then_passes_through_and_is_dropped():
    parcels = released(1.0)
    contact = 1.0
    u_w, n = wake_advance(parcels, DT, TAU, 0.0, contact)
    assert n == 1 and u_w == pytest.approx(math.exp(-DT / TAU))
    # It reaches the far side when τ(1 − e^{−t/τ}) = 1 m, t = −τ ln(1 − 1/τ) = 1.23 s.
    t_through = -TAU * math.log(1.0 - contact / TAU)
    steps = 1
    while parcels[3, 0] > 0.0:
        wake_advance(parcels, DT, TAU, 0.0, contact)
        steps += 1
    assert steps * DT == pytest.approx(t_through, abs=DT)


def test_a_cage_pulling_away_leaves_its_wake_behind():
    parcels = released(1.0)
    for _ in range(100):                    # cage keeps going down at 1 m/s, parcel slows
        u_w, n = wake_advance(parcels, DT, TAU, 1.0 * DT, 2.9)
        assert n == 0 and u_w == 0.0
    assert parcels[0, 0] < 0.0


def test_upward_parcels_track_their_own_direction():
    parcels = released(-0.5)
    assert parcels[2, 0] == -1.0
    u_w, n = wake_advance(parcels, DT, TAU, 0.0, 2.9)      # cage stops: overtaken from below
    assert n == 1 and u_w < 0.0
    parcels = released(-0.5)
    u_w, n = wake_advance(parcels, DT, TAU, -1.0 * DT, 2.9)  # cage keeps rising faster
    assert n == 0


def test_reversing_cage_meets_its_wake():
    parcels = released(1.0)
    for _ in range(50):
        wake_advance(parcels, DT, TAU, 1.0 * DT, 2.9)      # still moving down, ahead of the parcel
    u_w = n = 0
    for _ in range(50):
        u_w, n = wake_advance(parcels, DT, TAU, -0.5 * DT, 2.9)   # reversed: moving up into it
        if n:
            break
    assert n == 1 and u_w > 0.0


def test_wake_force_directions():
    c = 8150.0
    # No parcels in contact: no correction.
    assert wake_force(0.0, 0, 0.3, c, c) == (0.0, 0.0)
    # Decelerating cage (0.2 m/s down) overtaken by its wake (0.5 m/s down): pushed on, down.
    force, _ = wake_force(0.5, 3, 0.2, c, c)
    assert force == pytest.approx(c * 0.2 ** 2 + c * 0.3 ** 2)
    # Cage reversing (0.3 m/s up) through water still moving down (0.2 m/s): braked harder.
    force, _ = wake_force(0.2, 3, -0.3, c, c)
    assert force == pytest.approx(c * 0.5 ** 2 - c * 0.3 ** 2)
    # Directional drag coefficients: moving up through the water uses c_up.
    force, _ = wake_force(0.2, 1, -0.3, c, 2 * c)
    assert force == pytest.approx(2 * c * (0.5 ** 2 - 0.3 ** 2))


def test_ring_buffer_reuses_the_oldest_slot_and_ignores_a_cage_at_rest():
    parcels = new_parcels()
    head = 0
    for _ in range(RING_LENGTH + 3):
        head = wake_release(parcels, head, 0.4, 1e-3)
    assert head == 3 and parcels[3].sum() == RING_LENGTH
    assert wake_release(parcels, head, 1e-4, 1e-3) == head


def response(frequency: float, wake: bool) -> complex:
    """Complex cage-heave response to a 1 m regular sheave heave, from the steady second half."""
    periods = 40
    motion = regular_wave(1.0, 1.0 / frequency, periods / frequency, DT)
    out = TetherCageModel(TetherCageParameters(wake_enabled=wake)).run(
        DT, motion.heave, motion.velocity, motion.acceleration)
    keep = motion.time > 0.5 * periods / frequency
    t = out["time"][keep]
    basis = np.column_stack([np.sin(2 * np.pi * frequency * t), np.cos(2 * np.pi * frequency * t)])
    (s, c), *_ = np.linalg.lstsq(basis, out["cage_heave"][keep], rcond=None)
    return complex(s, c)


def test_wake_raises_the_low_and_lowers_the_high_wave_band_response():
    # The paper (Fig. 7, 1730 m): with the wake the transfer function is larger below
    # ~0.17 Hz and smaller above it. Our design reproduces that ordering; the curves
    # cross between 0.15 and 0.18 Hz (measured: ≈ 0.163 Hz).
    frequencies = np.array([0.1, 0.13, 0.15, 0.17, 0.2, 0.25])
    ratio = np.array([abs(response(f, True)) / abs(response(f, False)) for f in frequencies])
    assert np.all(ratio[:3] > 1.005)
    assert np.all(ratio[4:] < 0.95)
    k = np.flatnonzero((ratio[:-1] > 1.0) & (ratio[1:] <= 1.0))
    assert k.size == 1
    k = k[0]
    crossing = frequencies[k] + (ratio[k] - 1.0) * (frequencies[k + 1] - frequencies[k]) / (ratio[k] - ratio[k + 1])
    assert 0.15 < crossing < 0.18
