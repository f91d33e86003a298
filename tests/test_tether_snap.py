"""Slack and snap under a large sheave motion (acceptance 5) and smooth inputs (ringing check)."""
import numpy as np
import pytest

from harness.analyses.analysis import welch_spectrum
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters
from tether_drive import drive, ramped_sine


@pytest.fixture(scope="module")
def large_motion():
    return ramped_sine(3.0, 0.2, 200.0, 0.01)


@pytest.mark.parametrize("damping_ratio", [0.0, 0.05])
def test_large_sheave_motion_slackens_the_cage_end_and_snaps(large_motion, damping_ratio):
    model = TetherCageModel(TetherCageParameters(damping_ratio=damping_ratio))
    out = drive(model, large_motion)
    for name in ("top_tension", "cage_tension", "cage_heave", "cage_depth", "cage_heave_acceleration"):
        assert np.all(np.isfinite(out[name])), name
    assert out["cage_tension"].min() == 0.0          # reaches zero ...
    assert np.all(out["cage_tension"] >= 0.0)        # ... and never goes below
    assert np.all(model.element_tensions >= 0.0)
    assert 0.1 < out["slack"].mean() < 0.9
    # Some element is slack for part of every cycle once the 20 s ramp is over:
    # at least one snap per cycle (36 cycles after the ramp).
    cycles_after_ramp = int((200.0 - 20.0) * 0.2)
    assert out["snap_count"][-1] >= cycles_after_ramp
    assert np.all(np.diff(out["snap_count"]) >= 0)
    # Snap loads: the peak top tension well above its static value (87 kN).
    assert out["top_tension"].max() > 1.5 * 87142.0
    assert model.newton_failures == 0


def test_structural_damping_lowers_the_snap_peak(large_motion):
    peaks = [drive(TetherCageModel(TetherCageParameters(damping_ratio=z)), large_motion)["top_tension"].max()
             for z in (0.0, 0.05)]
    assert peaks[1] < 0.8 * peaks[0]


def test_moderate_motion_keeps_the_tether_taut(large_motion):
    out = drive(TetherCageModel(), ramped_sine(0.5, 0.15, 200.0, 0.01))
    assert not out["slack"].any()
    assert out["snap_count"][-1] == 0


@pytest.mark.parametrize("wake", [False, True])
def test_smooth_sheave_motion_gives_smooth_tension_with_held_inputs(wake):
    # Inputs held over each 10 ms communication step, acceleration estimated from the
    # velocity samples (the FMU's default): content above 5 Hz < 1 % of the variance.
    motion = ramped_sine(1.0, 0.15, 600.0, 0.01)
    out = drive(TetherCageModel(TetherCageParameters(wake_enabled=wake)), motion, with_acceleration=False)
    for name in ("top_tension", "cage_tension"):
        spectrum = welch_spectrum(out[name][6000:], 0.01, segment_duration=100.0)
        high = spectrum.density[spectrum.frequency > 5.0].sum() / spectrum.density.sum()
        assert high < 0.01, name
