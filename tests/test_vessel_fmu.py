"""Vessel.fmu (the default support ship) as users' tools see it: compliance, the contract's
variables and units, resources, a fresh-process fmpy run equal to the model itself,
equilibrium under the initial tension, state bit for bit, named errors."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import replace

import numpy as np
import pytest

from conftest import STATIC_TENSION, WAVES, run_in_fresh_host
from harness.compliance import check_fmpy_validate, check_fmutool
from fmu_driver import VESSEL_OUTPUTS
from models.vessel import froude_krylov
from models.vessel.hydrodb import HydroDatabase
from models.vessel.hydrostatics import hydrostatics
from models.vessel.semisub import members as semisub_members, semisub
from models.vessel.vessel_model import VesselModel
from models.vessel.vessel_params import DATABASE_FILE, DOFS, hull_defaults

DT = 0.05
CONTRACT = {"mass": "kg", "cog.x": "m", "cog.y": "m", "cog.z": "m", "gyration.roll": "m", "gyration.pitch": "m",
            "gyration.yaw": "m", "aframe.x": "m", "aframe.y": "m", "aframe.z": "m", "wave.kind": None,
            "wave.height": "m", "wave.period": "s", "wave.gamma": "", "wave.heading": "deg", "wave.seed": None,
            "hydro.nonlinear": None, **{f"damping.{dof}_linear": "N.m.s/rad" if dof in ("roll", "pitch", "yaw")
                                        else "N.s/m" for dof in DOFS},
            **{f"damping.{dof}_quadratic": "kg.m2" if dof in ("roll", "pitch", "yaw") else "kg/m" for dof in DOFS},
            "mooring.surge_stiffness": "N/m", "mooring.sway_stiffness": "N/m", "mooring.yaw_stiffness": "N.m/rad",
            "initial.heave": "m", "initial.roll": "rad", "initial.pitch": "rad", "aframe.tether_tension": "N",
            "motion.heave": "m", "motion.roll_velocity": "rad/s", "aframe.heave": "m",
            "aframe.heave_velocity": "m/s", "aframe.heave_acceleration": "m/s2", "wave.elevation": "m"}



@pytest.fixture(scope="module")
def resources(vessel_fmu, tmp_path_factory):
    folder = tmp_path_factory.mktemp("vessel_resources")
    with zipfile.ZipFile(vessel_fmu) as z:
        for name in (DATABASE_FILE, "vessel_defaults.json"):
            (folder / name).write_bytes(z.read(f"resources/{name}"))
    return folder


def test_fmpy_validate_reports_no_problem(vessel_fmu):
    assert check_fmpy_validate(vessel_fmu) == ("PASS", "No problems found")


def test_fmutool_check_passes(vessel_fmu):
    assert check_fmutool(vessel_fmu) == ("PASS", "compliant with FMI-2.0, no semantic error")


def test_model_description_declares_the_contract_and_bundles_the_database(vessel_fmu, resources):
    with zipfile.ZipFile(vessel_fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        requirements = z.read("resources/requirements.txt").decode()
    cs = root.find("CoSimulation").attrib
    assert cs["canGetAndSetFMUstate"] == "true" and cs["canSerializeFMUstate"] == "true"
    variables = {sv.get("name"): sv for sv in root.find("ModelVariables")}
    for name, unit in CONTRACT.items():
        assert name in variables, name
        if unit:
            assert variables[name].find("Real").get("unit") == unit, name
    assert variables["aframe.tether_tension"].get("causality") == "input"
    assert variables["wave.elevation"].get("causality") == "output"
    assert variables["hydro.nonlinear"].find("Boolean").get("start") == "true"
    # the default ship: Wigley 69 × 14.5 × 4.9 m, ≈ 2 230 t, sheave at the stern 6 m up
    db = HydroDatabase.load(resources / DATABASE_FILE)
    mass = float(variables["mass"].find("Real").get("start"))
    assert mass == pytest.approx(2.23e6, rel=0.01) and mass == pytest.approx(db.rho * db.volume, rel=1e-9)
    assert np.ptp(db.hull_vertices[:, 0]) == pytest.approx(69.0)
    assert np.ptp(db.hull_vertices[:, 1]) == pytest.approx(14.5, rel=2e-3)   # no station exactly at x = 0
    assert float(variables["aframe.x"].find("Real").get("start")) == -34.5
    assert float(variables["aframe.z"].find("Real").get("start")) == 6.0
    for package in ("numpy==", "scipy==", "numba=="):      # numba: the compiled Froude-Krylov kernels
        assert package in requirements


def _reference(resources, changes: dict, tensions: np.ndarray) -> np.ndarray:
    """The same run with the model in this process, outputs in the driver's order."""
    model = VesselModel(HydroDatabase.load(resources / DATABASE_FILE), replace(hull_defaults(resources), **changes),
                        tensions[0])
    rows = []
    for tension in tensions:
        model.step(DT, tension)
        motion = np.column_stack([model.pose, model.velocity]).ravel()
        rows.append([*motion, *model.aframe, model.wave_elevation])
    return np.array(rows)


@pytest.mark.parametrize("numba", [True, False], ids=["numba", "numpy-only"])
def test_fresh_host_run_equals_the_model_and_state_continues_bit_for_bit(vessel_fmu, resources, tmp_path,
                                                                          monkeypatch, numba):
    """JONSWAP Hs 2 m, Tp 9 s, 150° (non-linear FK), tension 200 kN ± 50 kN: the FMU's
    bundled model gives the in-process model's outputs (to 1e-12), with its compiled
    kernels and, on a host without numba, with the NumPy resultant (its log says which);
    rollback and a serialised state restored in a new instance continue bit for bit."""
    t = DT * np.arange(300)
    tensions = 2e5 + 5e4 * np.sin(2 * np.pi * t / 7.0)
    np.save(tmp_path / "tensions.npy", tensions)
    params = {"wave.kind": 2, "wave.height": 2.0, "wave.period": 9.0, "wave.heading": 150.0, "wave.seed": 3}
    result, output = run_in_fresh_host("vessel", dict(fmu=str(vessel_fmu), inputs=str(tmp_path / "tensions.npy"),
                                                      dt=DT, split=200, params=params, out=str(tmp_path / "o.npz"),
                                                      hide_numba=not numba), tmp_path)
    assert result["models_file"].startswith(result["unzip_dir"]) and result["plain_modules"] == []
    assert result["compiled"] == numba, output
    assert ("by compiled kernels (numba)" if numba else "by NumPy only (numba is not importable") in output
    assert result["rollback_identical"] and result["deserialised_identical"], output
    got = np.load(tmp_path / "o.npz")["outputs"]
    changes = dict(wave_kind=2, wave_height=2.0, wave_period=9.0, wave_heading=150.0, wave_seed=3)
    if not numba:
        monkeypatch.setattr(froude_krylov, "wetted_kernels", None)
    expected = _reference(resources, changes, tensions)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    assert np.ptp(got[:, 4]) > 0.1          # heave moves in these waves


def test_fmu_starts_in_equilibrium_under_the_initial_tension(vessel_fmu, tmp_path):
    """Calm water, 300 kN at initialisation and after: G and the sheave stay within 1 mm
    of their start over 15 s (the static sinkage and trim are in the initial state:
    motion.heave is the sinkage, < 0; aframe.heave is measured from equilibrium, 0)."""
    np.save(tmp_path / "tensions.npy", np.full(300, 3e5))
    run_in_fresh_host("vessel", dict(fmu=str(vessel_fmu), inputs=str(tmp_path / "tensions.npy"), dt=DT,
                                     split=150, out=str(tmp_path / "o.npz")), tmp_path)
    out = np.load(tmp_path / "o.npz")["outputs"]
    assert np.ptp(out[:, [0, 2, 4, 6, 8, 10, 12]], axis=0).max() < 1e-3
    assert np.abs(out[:, 12]).max() < 1e-3
    assert out[0, 4] < -0.03 and out[0, 8] < 0          # sinks (≈ 300 kN / ρgA_wp) and trims by the stern


def test_libcosim_gives_the_same_outputs_as_fmpy(vessel_fmu, tmp_path):
    """Defaults (calm water, non-linear), tension 0 at initialisation then 0–300 kN
    pulses: Open Simulation Platform's libcosim and fmpy give the same outputs (1e-12)."""
    t = DT * np.arange(200)
    tensions = 1.5e5 * (1 - np.cos(2 * np.pi * t / 4.0))
    np.save(tmp_path / "tensions.npy", tensions)
    run_in_fresh_host("vessel", dict(fmu=str(vessel_fmu), inputs=str(tmp_path / "tensions.npy"), dt=DT, split=100,
                                     out=str(tmp_path / "fmpy.npz")), tmp_path)
    np.save(tmp_path / "rows.npy", tensions[:, None])
    run_in_fresh_host("libcosim", dict(fmu=str(vessel_fmu), inputs=str(tmp_path / "rows.npy"), dt=DT,
                                       input_names=["aframe.tether_tension"], output_names=VESSEL_OUTPUTS,
                                       out=str(tmp_path / "cosim.npz")), tmp_path)
    fmpy_out = np.load(tmp_path / "fmpy.npz")["outputs"]
    assert np.ptp(fmpy_out[:, 12]) > 1e-3                # the sheave moves under the pulses
    np.testing.assert_allclose(np.load(tmp_path / "cosim.npz")["outputs"], fmpy_out, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("params, tension, names", [
    ({"mass": -1.0}, float("nan"), ("mass", "aframe.tether_tension")),
    ({"wave.kind": 2, "wave.period": 60.0}, float("inf"), ("wave.period", "aframe.tether_tension"))])
def test_bad_parameter_and_non_finite_input_fail_naming_them(vessel_fmu, tmp_path, params, tension, names):
    result, output = run_in_fresh_host("vessel_errors", dict(fmu=str(vessel_fmu), params=params, tension=tension),
                                       tmp_path)
    assert result["parameter_failed"] and result["input_failed"], (result, output)
    assert result["parameter_status"] == 3 and result["input_status"] == 3, result      # fmi2Error
    for name in names:
        assert name in output, (name, output[-2000:])


def test_outputs_in_initialisation_mode_are_those_the_run_starts_from(vessel_fmu, tmp_path):
    """Hosts such as libcosim and ecos pass outputs on before fmi2ExitInitializationMode
    (a winch's AHC takes the sheave's acceleration from them): read in initialisation mode,
    after the parameters and the tension are set, they are exactly those after it (regular
    2 m / 8 s waves at full height: the sheave accelerates at t = 0). With a parameter the
    model cannot use they are the defaults' (finite) and the error comes at
    fmi2ExitInitializationMode (status 3)."""
    params = {**WAVES, "aframe.tether_tension": STATIC_TENSION}
    result, _ = run_in_fresh_host("vessel_initial_outputs", dict(fmu=str(vessel_fmu), params=params,
                                                                   bad={"mass": -1.0}), tmp_path)
    during = dict(zip(result["names"], result["during"]))
    assert result["during"] == result["after"]
    assert abs(during["aframe.heave_acceleration"]) > 0.1 and abs(during["wave.elevation"]) > 0.5
    assert np.all(np.isfinite(result["bad_during"])) and result["bad_status"] == 3


def test_no_stable_equilibrium_fails_initialisation_naming_cog_z_and_gm(vessel_fmu, tmp_path):
    """G raised to 2.5 m above the waterline (GM_T ≈ −0.66 m; default 0.6 m, GM_T 1.24 m),
    non-linear and linear FK: fmi2ExitInitializationMode returns fmi2Error (3) with a
    message naming ``cog.z`` and both metacentric heights in m, instead of the model
    running to NaN; the failed instance frees, and a good one runs after it."""
    cases = [{"cog.z": 2.5}, {"cog.z": 2.5, "hydro.nonlinear": False}]
    result, output = run_in_fresh_host("vessel_unstable", dict(fmu=str(vessel_fmu), cases=cases), tmp_path)
    assert result["cases"] == [{"failed_call": "exitInitializationMode", "status": 3}] * 2, (result, output[-2000:])
    assert result["good_finite"], result
    assert output.count("cog.z") >= 2 and output.count("GM_T = -0.6") >= 2 and output.count("GM_L = 6") >= 2, \
        output[-2000:]


def test_vessel_fmu_command_builds_a_cylinder(tmp_path):
    """``tethersim vessel-fmu --hull cylinder --radius 5 --draft 10``: a valid FMU whose
    defaults float the cylinder (mass = ρ·π·R²·T within 0.1 %: the polygon keeps the
    circle's area) with G at half draft and the sheave at x = −R; a ``--member`` is
    stored with the parameter defaults."""
    from harness.cli import main
    out = tmp_path / "Cylinder.fmu"
    assert main(["vessel-fmu", "--hull", "cylinder", "--radius", "5", "--draft", "10",
                 "--member=-6,0,-8,-6,0,1,0.4,1.2", "--output", str(out)]) == 0
    assert check_fmpy_validate(out) == ("PASS", "No problems found")
    with zipfile.ZipFile(out) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        members = json.loads(z.read("resources/vessel_defaults.json"))["members"]
    assert members == [dict(name="member 1", start=[-6.0, 0.0, -8.0], end=[-6.0, 0.0, 1.0], diameter=0.4,
                            drag_coefficient=1.2)]
    start = {sv.get("name"): sv.find("Real").get("start") for sv in root.find("ModelVariables")
             if sv.find("Real") is not None and sv.find("Real").get("start") is not None}
    assert float(start["mass"]) == pytest.approx(1025.0 * np.pi * 25.0 * 10.0, rel=1e-3)
    assert float(start["cog.z"]) == -5.0 and float(start["aframe.x"]) == -5.0


def test_vessel_fmu_command_builds_the_semisub(tmp_path):
    """``tethersim vessel-fmu --hull semisub``: a valid FMU of the triangular
    semi-submersible whose defaults float it (mass = ρV of its mesh), with G 8 m below
    the waterline, the sheave at x = −35 m and its columns and pontoons as Morison members."""
    from harness.cli import main
    out = tmp_path / "Semisub.fmu"
    assert main(["vessel-fmu", "--hull", "semisub", "--panel-size", "5", "--omega", "0.05", "1.5", "30",
                 "--directions", "1", "--output", str(out)]) == 0
    assert check_fmpy_validate(out) == ("PASS", "No problems found")
    with zipfile.ZipFile(out) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        members = json.loads(z.read("resources/vessel_defaults.json"))["members"]
    start = {sv.get("name"): float(sv.find("Real").get("start")) for sv in root.find("ModelVariables")
             if sv.find("Real") is not None and sv.find("Real").get("start") is not None}
    volume = hydrostatics(semisub(panel_size=5.0)).volume
    assert start["mass"] == pytest.approx(1025.0 * volume, rel=1e-9)
    assert (start["cog.z"], start["aframe.x"], start["gyration.yaw"]) == pytest.approx((-8.0, -35.0, 25.9))
    assert len(members) == len(semisub_members(panel_size=5.0)) > 0


@pytest.mark.parametrize("argv, message", [(["--mesh", "hull.stl"], "--mesh needs --cog, --gyration, --aframe"),
                                           (["--hull", "cylinder", "--draft", "3"], "needs --radius"),
                                           (["--hull", "box", "--radius", "3"], "--radius do not apply"),
                                           (["--hull", "wigley", "--ring-radius", "30"], "--ring-radius do not apply"),
                                           (["--hull", "box", "--length", "10", "--beam", "5", "--draft", "2",
                                             "--member", "1,0,-1,1,0,-1,0.3,1"], "member 1: has zero length")])
def test_vessel_fmu_command_rejects_incomplete_hulls(tmp_path, capsys, argv, message):
    from harness.cli import main
    assert main(["vessel-fmu", *argv, "--output", str(tmp_path / "x.fmu")]) == 2
    assert message in capsys.readouterr().err
