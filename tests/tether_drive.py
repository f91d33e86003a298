"""Sheave motions the tether tests drive the model with (SI, heave up)."""
import numpy as np
from scipy.special import erf

from harness.analyses.analysis import spectral_peaks, welch_spectrum
from harness.inputs.signals import ShipMotion, ramp_in, regular_wave
from models.tether.tether_analytic import rod_tip_mass_frequencies


def velocity_pulse(duration: float, dt: float, peak_velocity: float, width: float, at: float = 0.5) -> ShipMotion:
    """A Gaussian sheave-velocity pulse of standard deviation ``width`` (s) centred at ``at``."""
    t = dt * np.arange(int(round(duration / dt)))
    g = np.exp(-0.5 * ((t - at) / width) ** 2)
    v = peak_velocity * g
    a = -v * (t - at) / width ** 2
    h = peak_velocity * width * np.sqrt(np.pi / 2) * (1 + erf((t - at) / (width * np.sqrt(2))))
    return ShipMotion(t, h, v, a)


def ramped_sine(amplitude: float, frequency: float, duration: float, dt: float, ramp: float = 20.0) -> ShipMotion:
    """A regular sheave heave faded in over ``ramp`` seconds."""
    return ramp_in(regular_wave(amplitude, 1.0 / frequency, duration, dt), ramp)


def drive(model, motion: ShipMotion, with_acceleration: bool = True):
    """Run ``model`` over ``motion`` (one sample per step) and return its output arrays."""
    return model.run(motion.dt, motion.heave, motion.velocity,
                     motion.acceleration if with_acceleration else None)


def pulse_mode_frequencies(model, params, length: float, dt: float, modes: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(found, expected) frequencies (Hz) of the first ``modes`` axial modes: the spectral
    peaks of ``model``'s top tension after a 0.01 m/s, 20 ms sheave-velocity pulse (400 s
    in steps ``dt``, s) nearest to the rod with a tip mass of ``length`` (m) and the
    tether and cage of ``params``."""
    out = drive(model, velocity_pulse(400.0, dt, peak_velocity=0.01, width=0.02))
    spectrum = welch_spectrum(out["top_tension"], dt, segment_duration=200.0)
    expected = rod_tip_mass_frequencies(length, params.mass_per_length, params.axial_stiffness, params.cage_mass,
                                        modes)
    peaks = spectral_peaks(spectrum, f_min=0.5 * expected[0], f_max=1.1 * expected[-1], prominence=2.0)
    return np.array([peaks[np.argmin(np.abs(peaks - f))] for f in expected]), expected
