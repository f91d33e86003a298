"""Wave-band response independent of the element count and of the mass matrix (acceptance 4)."""
import numpy as np
import pytest

from harness.analyses.analysis import transfer_function
from harness.inputs.signals import band_limited_noise, ramp_in
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters
from tether_drive import drive

BAND = (0.1, 0.25)


@pytest.fixture(scope="module")
def sheave():
    # 0.3 m rms band-limited heave: the tether stays taut (no slack), as in normal operation.
    return ramp_in(band_limited_noise(0.3, 0.08, 0.3, 1200.0, 0.01, seed=7), 30.0)


def wave_band_response(sheave, **kw):
    """Cage-heave and top-tension transfer functions from sheave heave over the wave band."""
    out = drive(TetherCageModel(TetherCageParameters(**kw)), sheave)
    heave = transfer_function(sheave.heave, out["cage_heave"], sheave.dt, band=BAND)
    tension = transfer_function(sheave.heave, out["top_tension"], sheave.dt, band=BAND)
    return heave.response, tension.response


@pytest.fixture(scope="module")
def reference(sheave):
    return wave_band_response(sheave, elements=200)


def assert_same_response(actual, expected, rel):
    """Complex responses agree within ``rel`` of the magnitude, bin by bin."""
    for a, e in zip(actual, expected):
        assert np.max(np.abs(a - e) / np.abs(e)) < rel


@pytest.mark.parametrize("elements", [10, 25, 50])
def test_wave_band_response_is_independent_of_element_count(sheave, reference, elements):
    # Same input realisation for every N, so the estimates' random errors cancel and
    # the 1 % acceptance applies to the model difference alone.
    assert_same_response(wave_band_response(sheave, elements=elements), reference, rel=0.01)


def test_lumped_and_consistent_mass_agree_in_the_wave_band(sheave):
    lumped = wave_band_response(sheave, elements=50)
    consistent = wave_band_response(sheave, elements=50, consistent_mass=True)
    assert_same_response(consistent, lumped, rel=0.01)


def test_the_response_is_not_trivially_the_same_for_a_different_cage(sheave, reference):
    # Guard that the comparison above can fail: 15 % more cage mass changes H by > 1 %.
    heavier = wave_band_response(sheave, elements=200, cage_mass=1.15 * 7750.0)
    with pytest.raises(AssertionError):
        assert_same_response(heavier, reference, rel=0.01)
