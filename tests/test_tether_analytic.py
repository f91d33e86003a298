"""The closed forms the tests and the calibration rely on (models/tether/tether_analytic.py)."""
import math

import numpy as np
import pytest

from models.tether.tether_analytic import mass_reflection, rod_tip_mass_frequencies, tip_mass_roots


def test_tip_mass_roots_solve_the_frequency_equation():
    roots = tip_mass_roots(0.672, 6)
    assert roots * np.tan(roots) == pytest.approx(np.full(6, 0.672), rel=1e-10)
    assert np.all((roots > np.arange(6) * math.pi) & (roots < np.arange(6) * math.pi + math.pi / 2))


def test_ropos_frequencies_are_the_papers():
    f = rod_tip_mass_frequencies(1730.0, 3.01, 45.5e6, 7750.0, 4)
    # The paper observed the 2nd-4th at 1.17, 2.24, 3.36 Hz (its EA, m carry ±3 %).
    assert f[1:] == pytest.approx([1.17, 2.24, 3.36], rel=0.03)


def test_mass_reflection_is_lossless_with_the_right_limits_and_phase():
    z, m = 11700.0, 7750.0
    f = np.array([1e-6, 0.1, 1.0, 4.0, 1e4])
    r = mass_reflection(f, m, z)
    assert np.abs(r) == pytest.approx(np.ones(5), rel=1e-12)          # a mass stores, never dissipates
    assert r[0] == pytest.approx(-1.0, abs=1e-4)                       # massless end: free, tension reverses
    assert r[-1] == pytest.approx(1.0, abs=1e-3)                       # heavy end: held, tension doubles
    assert np.angle(r[1:4]) == pytest.approx(2 * np.arctan(z / (2 * np.pi * f[1:4] * m)), rel=1e-12)
