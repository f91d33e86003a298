"""TetherCage.fmu as users' tools see it: compliance, foreign host, state, instances, bad input (acceptance 1, 7)."""
from __future__ import annotations

import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import run_in_fresh_host
from harness.compliance import check_fmpy_validate, check_fmutool
from harness.inputs.signals import ramp_in, regular_wave
from models.tether.tether_model import TetherCageModel
from models.tether.tether_params import TetherCageParameters

DT = 0.01


def sheave_inputs(path, duration=60.0, amplitude=1.0, period=6.5):
    """(heave, velocity) rows of a ramped regular sheave heave, saved as .npy."""
    motion = ramp_in(regular_wave(amplitude, period, duration, DT), 10.0)
    rows = np.column_stack([motion.heave, motion.velocity])
    np.save(path, rows)
    return rows


def test_fmpy_validate_reports_no_problem(tethercage_fmu):
    assert check_fmpy_validate(tethercage_fmu) == ("PASS", "No problems found")


def test_fmutool_check_passes(tethercage_fmu):
    assert check_fmutool(tethercage_fmu) == ("PASS", "compliant with FMI-2.0, no semantic error")


def test_model_description_declares_units_capabilities_and_the_contract(tethercage_fmu):
    with zipfile.ZipFile(tethercage_fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        requirements = z.read("resources/requirements.txt").decode()
    cs = root.find("CoSimulation").attrib
    assert cs["needsExecutionTool"] == "false"
    assert cs["canGetAndSetFMUstate"] == "true" and cs["canSerializeFMUstate"] == "true"
    variables = {sv.get("name"): sv for sv in root.find("ModelVariables")}
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    expected = {"tether.length": "m", "tether.axial_stiffness": "N", "tether.mass_per_length": "kg/m",
                "cage.drag": "kg/m", "wake.decay_time": "s", "ship.heave": "m",
                "ship.heave_velocity": "m/s", "ship.heave_acceleration": "m/s2", "tension.top": "N",
                "tension.cage": "N", "cage.depth": "m", "cage.heave_acceleration": "m/s2"}
    for name, unit in expected.items():
        assert variables[name].find("Real").get("unit") == unit, name
    for name, sv in variables.items():
        real = sv.find("Real")
        if real is not None and real.get("unit"):
            assert real.get("unit") in units, name
    assert variables["tether.elements"].find("Integer").get("start") == "50"
    assert variables["wake.enabled"].find("Boolean").get("start") == "true"
    assert variables["snap.count"].find("Integer") is not None
    assert variables["tether.slack"].get("causality") == "output"
    for package in ("numpy==", "scipy==", "numba=="):
        assert package in requirements


@pytest.fixture(scope="module")
def fmpy_run(tethercage_fmu, tmp_path_factory):
    work = tmp_path_factory.mktemp("fmpy_run")
    rows = sheave_inputs(work / "inputs.npy")
    result, _ = run_in_fresh_host("run", dict(fmu=str(tethercage_fmu), inputs=str(work / "inputs.npy"),
                                              dt=DT, out=str(work / "out.npz")), work)
    return rows, np.load(work / "out.npz")["outputs"], result


def test_the_fmu_runs_its_bundled_model_and_matches_the_model_itself(fmpy_run):
    rows, outputs, result = fmpy_run
    assert result["models_file"].startswith(result["unzip_dir"]) and result["plain_modules"] == []
    reference = TetherCageModel(TetherCageParameters()).run(DT, rows[:, 0], rows[:, 1])
    for j, name in enumerate(["top_tension", "cage_tension", "cage_depth", "cage_heave",
                              "cage_heave_velocity", "cage_heave_acceleration"]):
        np.testing.assert_allclose(outputs[:, j], reference[name], rtol=1e-12, atol=1e-9, err_msg=name)


def test_libcosim_gives_the_same_outputs_as_fmpy(tethercage_fmu, fmpy_run, tmp_path):
    rows, outputs, _ = fmpy_run
    np.save(tmp_path / "inputs.npy", rows)
    run_in_fresh_host("libcosim", dict(fmu=str(tethercage_fmu), inputs=str(tmp_path / "inputs.npy"), dt=DT,
                                       out=str(tmp_path / "out.npz")), tmp_path)
    cosim = np.load(tmp_path / "out.npz")["outputs"]
    np.testing.assert_allclose(cosim, outputs, rtol=1e-12, atol=1e-9)


def test_state_rollback_and_serialised_state_continue_bit_for_bit(tethercage_fmu, tmp_path):
    sheave_inputs(tmp_path / "inputs.npy", duration=40.0, amplitude=3.0, period=5.0)   # slack + wake history
    result, _ = run_in_fresh_host("state", dict(fmu=str(tethercage_fmu), inputs=str(tmp_path / "inputs.npy"),
                                                dt=DT, split=2500), tmp_path)
    assert result["changes"]
    assert result["rollback_identical"] and result["deserialised_identical"]


def test_instances_in_one_process_stay_independent(tethercage_fmu, tmp_path):
    sheave_inputs(tmp_path / "a.npy", amplitude=1.0, period=6.5)
    sheave_inputs(tmp_path / "b.npy", amplitude=2.0, period=8.0)
    params = [{}, {"tether.length": 975.0, "tether.elements": 30, "wake.enabled": False}]
    result, _ = run_in_fresh_host("instances", dict(fmu=str(tethercage_fmu), dt=DT, params=params,
                                                    inputs=[str(tmp_path / "a.npy"), str(tmp_path / "b.npy")]),
                                  tmp_path)
    assert result["differ"] and all(result["identical"])


@pytest.mark.parametrize("name, value", [
    ("tether.elements", 0), ("tether.length", -1.0), ("tether.axial_stiffness", 0.0),
    ("tether.mass_per_length", float("nan")), ("tether.drag_coefficient", -0.1),
    ("wake.decay_time", 0.0), ("cage.mass", float("inf"))])
def test_bad_parameter_fails_initialisation_naming_it(tethercage_fmu, tmp_path, name, value):
    result, output = run_in_fresh_host("bad_parameter", dict(fmu=str(tethercage_fmu), params={name: value}),
                                       tmp_path)
    assert result["failed"] and result["status"] == 3, (result, output)
    assert name in output
    assert result["good_after"]


@pytest.mark.parametrize("name, value", [("ship.heave", "nan"), ("ship.heave_velocity", "inf"),
                                         ("ship.heave_acceleration", "-inf")])
def test_non_finite_input_fails_the_step_naming_it(tethercage_fmu, tmp_path, name, value):
    result, output = run_in_fresh_host("bad_input", dict(fmu=str(tethercage_fmu), input=name, value=value),
                                       tmp_path)
    assert result["failed"] and result["status"] == 3, (result, output)
    assert name in output
