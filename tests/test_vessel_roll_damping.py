"""The default ship's roll damping (models.vessel.hull_build.roll_damping): 5 % of
critical at the roll natural frequency, checked by a free roll decay of the model."""
from dataclasses import replace
from pathlib import Path

import numpy as np

from models.vessel.hull_build import DEFAULT_SHIP, database, parameter_defaults
from models.vessel.vessel_model import VesselModel
from models.vessel.vessel_params import HULL_FIELDS, VesselParameters

CACHE = Path(__file__).resolve().parent.parent / "build" / "cache"


def _decay_ratio(db, params, dt=0.05, duration=80.0):
    """Damping ratio from the logarithmic decrement of successive roll maxima."""
    model = VesselModel(db, replace(params, initial_roll=0.02, nonlinear=False))
    roll = []
    for _ in range(int(duration / dt)):
        model.step(dt, 0.0)
        roll.append(model.pose[3] - model.equilibrium[3])
    roll = np.array(roll)
    peaks = [roll[i] for i in range(1, len(roll) - 1) if roll[i - 1] < roll[i] > roll[i + 1] and roll[i] > 0]
    delta = np.mean(np.log(np.array(peaks[:-1]) / np.array(peaks[1:])))
    return delta / np.sqrt(4 * np.pi ** 2 + delta ** 2)


def test_default_ship_roll_decay_has_five_percent_damping_above_radiation():
    """Roll decay of the default ship with its hull defaults against the same ship with
    no viscous roll damping: the damping ratios differ by 0.05 within 0.005 (the
    radiation damping and the frequency dependence of A44 make up the rest)."""
    db = database(DEFAULT_SHIP, CACHE)
    hull = parameter_defaults(DEFAULT_SHIP, db)
    assert set(hull) == set(HULL_FIELDS)          # what coupled scenarios print as "the hull's"
    defaults = replace(VesselParameters(), **hull)
    damped, radiation_only = _decay_ratio(db, defaults), _decay_ratio(db, replace(defaults, roll_linear=0.0))
    print(f"roll damping ratio: defaults {damped:.4f}, radiation only {radiation_only:.4f} "
          f"(b1 = {defaults.roll_linear:.3e} N.m.s/rad)")
    assert abs((damped - radiation_only) - 0.05) < 0.005
