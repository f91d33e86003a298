"""Natural frequencies and strain-wave echoes against the rod with a tip mass (acceptance 3)."""
import numpy as np
import pytest

from harness.analyses.analysis import echo_times
from harness.calibration.estimates import wave_speed_from_echoes
from models.tether.tether_analytic import wave_speed
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters
from tether_drive import drive, pulse_mode_frequencies, velocity_pulse


def undamped(length: float, **kw) -> TetherCageParameters:
    """Drag and wake off: the linear rod with a tip mass the closed form describes."""
    return TetherCageParameters(length=length, drag_coefficient=0.0, cage_drag=0.0, wake_enabled=False, **kw)


# At 975 m the 4th mode is at 6.0 Hz; the trapezoid-like HHT scheme lengthens a period
# by about (ω·dt)²/12, 1.2 % at 10 ms there, so that case runs with 5 ms steps
# (0.3 %). At 1730 m (4th mode 3.4 Hz) the default 10 ms step gives 0.4 %.
@pytest.mark.parametrize("length, step", [(1730.0, 0.01), (975.0, 0.005)])
def test_first_four_natural_frequencies_match_rod_with_tip_mass(length, step):
    p = undamped(length, max_step=step)
    found, expected = pulse_mode_frequencies(TetherCageModel(p), p, length, step)
    assert found == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("length", [1730.0, 975.0])
def test_strain_wave_echoes_are_spaced_by_the_round_trip_time(length):
    # A 50 ms wide strain pulse: wide enough for N = 50 elements to carry it without
    # lumped-mass dispersion, 2 ms steps to resolve its front (the echo is broadband).
    step = 0.002
    p = undamped(length, max_step=step)
    round_trip = 2.0 * length / wave_speed(p.axial_stiffness, p.mass_per_length)
    out = drive(TetherCageModel(p), velocity_pulse(0.5 + 4.0 * round_trip, step, peak_velocity=0.01, width=0.05))
    times = echo_times(out["time"], out["top_tension"], 0.2, 0.5 + 3.6 * round_trip,
                       min_separation=0.5 * round_trip)
    echoes = times[1:]                       # the first jerk is the sheave pulse itself
    assert len(echoes) >= 3
    assert np.diff(echoes) == pytest.approx(round_trip, rel=0.01)
    c = wave_speed_from_echoes(echoes, length)
    assert c.value == pytest.approx(wave_speed(p.axial_stiffness, p.mass_per_length), rel=0.01)
