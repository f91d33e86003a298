"""harness.runs.reference reads a Vessel FMU's resources: what is not one is refused naming
``fmu`` and what is missing (the reading of a real Vessel.fmu is checked by
tests/test_monolithic_reference.py and tests/test_coupling_reference.py). Run time < 1 s."""
from __future__ import annotations

import zipfile

import pytest

from harness.runs.reference import monolithic_reference, vessel_from_fmu
from models.vessel.vessel_params import DATABASE_FILE, DEFAULTS_FILE


def test_a_file_that_is_not_a_zip_is_refused_naming_fmu(tmp_path):
    path = tmp_path / "Vessel.fmu"
    path.write_text("not a zip")
    with pytest.raises(ValueError, match=r"fmu '.*Vessel\.fmu' is not a readable FMU"):
        vessel_from_fmu(path)
    with pytest.raises(ValueError, match="fmu '.*Missing.fmu' is not a readable FMU"):
        monolithic_reference(tmp_path / "Missing.fmu")


def test_an_fmu_without_the_vessel_resources_is_refused_naming_what_is_missing(tmp_path):
    """A TetherCage-like FMU: a model description and resources, but no hull database."""
    path = tmp_path / "TetherCage.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
        z.writestr(f"resources/{DEFAULTS_FILE}", "{}")
    with pytest.raises(ValueError) as err:
        vessel_from_fmu(path)
    message = str(err.value)
    assert "TetherCage.fmu' is not a Vessel FMU" in message
    assert f"resources/{DATABASE_FILE}" in message and DEFAULTS_FILE not in message
