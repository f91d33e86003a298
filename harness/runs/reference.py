"""The monolithic reference of a coupled run, built from a Vessel FMU's own resources.

:class:`models.monolithic_reference.MonolithicReference` integrates vessel + tether + cage
as one ODE from the models' parameter dataclasses. A coupled run's vessel is a Vessel
FMU, which bundles its hull's hydrodynamic database (``resources/`` +
:data:`~models.vessel.vessel_params.DATABASE_FILE`) and its parameter defaults and Morison
members (:data:`~models.vessel.vessel_params.DEFAULTS_FILE`), written by fmu_src/build.py.
This module reads those two files from the FMU's zip (no FMI calls), so the reference
integrates the very hull the FMU runs; the tether has TetherCage's defaults
(:class:`~models.tether.tether_params.TetherCageParameters`).
"""
from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

from models.monolithic_reference import LINEAR, NO_WAKE, MonolithicReference
from models.parameter_fields import with_structured_names
from models.tether.tether_params import TetherCageParameters
from models.vessel.hydrodb import HydroDatabase
from models.vessel.vessel_params import DATABASE_FILE, DEFAULTS_FILE, hull_defaults, hull_members


def vessel_from_fmu(fmu: str | Path, values: dict | None = None):
    """(database, VesselParameters, Morison members) of the Vessel FMU ``fmu``'s resources
    (its hydrodynamic database and hull defaults), with ``values`` set by structured name.
    Raises ValueError naming ``fmu`` if it is not a zip holding both files."""
    names = [f"resources/{DATABASE_FILE}", f"resources/{DEFAULTS_FILE}"]
    try:
        archive = zipfile.ZipFile(fmu)
    except (OSError, zipfile.BadZipFile) as err:
        raise ValueError(f"fmu {str(fmu)!r} is not a readable FMU (zip): {err}") from None
    with tempfile.TemporaryDirectory() as folder, archive:
        missing = [name for name in names if name not in archive.namelist()]
        if missing:
            raise ValueError(f"fmu {str(fmu)!r} is not a Vessel FMU: it has no {', '.join(missing)}")
        for name in names:
            archive.extract(name, folder)
        resources = Path(folder) / "resources"
        return (HydroDatabase.load(resources / DATABASE_FILE),
                with_structured_names(hull_defaults(resources), values), hull_members(resources))


def monolithic_reference(fmu: str | Path, vessel_values: dict | None = None,
                         tether_values: dict | None = None) -> MonolithicReference:
    """The reference of a coupled run of the Vessel FMU ``fmu`` (its own database, hull
    defaults and members) with TetherCage's defaults, the values by structured name given
    to each (plus :data:`~models.monolithic_reference.LINEAR` and
    :data:`~models.monolithic_reference.NO_WAKE`, the reference's scope)."""
    database, params, members = vessel_from_fmu(fmu, {**(vessel_values or {}), **LINEAR})
    tether = with_structured_names(TetherCageParameters(), {**(tether_values or {}), **NO_WAKE})
    return MonolithicReference(database, params, tether, members)
