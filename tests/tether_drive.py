"""Sheave motions the tether tests drive the model with (SI, heave up)."""
import numpy as np
from scipy.special import erf

from harness.inputs.signals import ShipMotion, ramp_in, regular_wave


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
