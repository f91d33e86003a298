"""Static equilibrium (sinkage and trim) against wall-sided hydrostatics."""

import numpy as np
import pytest

from models.vessel import hulls
from models.vessel.equilibrium import static_equilibrium
from models.vessel.froude_krylov import NonlinearFroudeKrylov
from models.vessel.hydrostatics import hydrostatics
from models.vessel.waves import WaveField

RHO, G = 1025.0, 9.81


@pytest.fixture(scope="module")
def box():
    return hulls.box(20.0, 8.0, 3.0, freeboard=2.0, panel_size=1.0)


def test_sinkage_and_trim_of_a_box(box):
    """Light ship (90 % of the displacement) pulled down by 20 kN at x = −8 m
    (a stern A-frame): a wall-sided box rises/sinks by ΔV/A exactly, and trims
    by the moment over ρgV·GM_L; equilibrium must also null the residual."""
    cog = np.array([0.0, 0.0, 0.5])
    fk = NonlinearFroudeKrylov(box, cog, RHO, G)
    mass = 0.9 * RHO * 480.0
    pull = 2.0e4
    arm = np.array([-8.0, 0.0, 2.0]) - cog      # sheave relative to G, body axes

    def tether(pose):
        # the sheave turns with the trim; vertical pull (earth), moment about G
        theta = pose[4]
        r = np.array([arm[0] * np.cos(theta) + arm[2] * np.sin(theta), 0.0,
                      -arm[0] * np.sin(theta) + arm[2] * np.cos(theta)])
        f = np.array([0.0, 0.0, -pull])
        return np.concatenate([f, np.cross(r, f)])

    pose = static_equilibrium(fk, mass, tether, g=G)
    # heave: ρ·(new volume) = mass + pull/g, and a wall-sided box changes draft by ΔV/A
    volume = mass / RHO + pull / (RHO * G)
    assert pose[2] == pytest.approx(3.0 - volume / 160.0, abs=1e-4)
    # trim: My = x·P < 0 at the stern (stern down, pitch < 0); θ = My / (ρgV·GM_L)
    # at the new draft; the small-angle law within 0.5 % (measured 0.07 %; the issue asks 2 %)
    hs = hydrostatics(box, cog, pose=[0, 0, pose[2], 0, 0, 0], rho=RHO, g=G)
    theta = pull * arm[0] / (RHO * G * hs.volume * hs.gm_l)
    assert pose[4] == pytest.approx(theta, rel=0.005)
    assert pose[3] == pytest.approx(0.0, abs=1e-9)
    residual = fk.force(pose, 0.0, WaveField.calm()) + tether(pose)
    np.testing.assert_allclose(residual[[2, 3, 4]], [mass * G, 0, 0], atol=1e-6 * mass * G)


def test_overloaded_hull_reports_failure(box):
    fk = NonlinearFroudeKrylov(box, (0, 0, 0.5), RHO, G)
    with pytest.raises(ValueError, match="equilibrium"):
        static_equilibrium(fk, 3.0 * RHO * 480.0, g=G)
