"""What every pythonfmu slave of this project shares: parameters from a dataclass, units,
a complete ModelStructure, named errors and NumPy-aware FMU state.

pythonfmu 0.7.0 writes neither units nor ModelStructure/InitialUnknowns, and its FMU
state holds only registered variables (as JSON). ``ProjectSlave`` fills those gaps:

* ``register_dataclass_parameters`` exposes every field of a parameter dataclass (whose
  metadata carries the structured name, unit and description) as an FMI parameter.
* ``to_xml`` adds ``<UnitDefinitions>``, the ``unit`` of every Real variable and
  ``<InitialUnknowns>`` (every output, calculated at initialisation).
* ``_get_fmu_state``/``_set_fmu_state`` add the model's NumPy arrays (subclasses
  implement ``model_state``/``restore_model_state``); the serialised form is one ``.npz``
  (no pickle), so a restored run continues bit for bit.
* ``fail`` logs an error naming the variable (category ``logModelError``) and raises, so
  the host sees the call fail (fmi2Error once the status shim is installed).
"""
from __future__ import annotations

import io
import json
from dataclasses import fields
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

# SI base-unit exponents of every unit this project declares.
_BASE_UNITS = {
    "m": dict(m=1), "s": dict(s=1), "kg": dict(kg=1), "N": dict(kg=1, m=1, s=-2),
    "m/s": dict(m=1, s=-1), "m/s2": dict(m=1, s=-2), "kg/m": dict(kg=1, m=-1),
    "N/m": dict(kg=1, s=-2), "kg/m3": dict(kg=1, m=-3), "rad": dict(rad=1),
    "rad/s": dict(rad=1, s=-1), "deg": dict(rad=1, factor=0.017453292519943295),
    "N.m": dict(kg=1, m=2, s=-2), "N/m2": dict(kg=1, m=-1, s=-2), "kg.m2": dict(kg=1, m=2),
    "N.m/rad": dict(kg=1, m=2, s=-2, rad=-1), "W": dict(kg=1, m=2, s=-3), "J": dict(kg=1, m=2, s=-2),
    "N.s/m": dict(kg=1, s=-1), "N.m.s/rad": dict(kg=1, m=2, s=-1, rad=-1),
}


class ModelFailure(RuntimeError):
    """Raised by a slave after logging the reason; the host sees the call fail."""


MODEL_ERROR_CATEGORY = "logModelError"
"""Log category of a rejected parameter or input; the FMU's status shim
(fmu_src/status_shim.c) turns the failure that follows into fmi2Error."""


class ProjectSlave(Fmi2Slave):
    """Base of the project's slaves (see the module docstring)."""

    log_categories = {**Fmi2Slave.log_categories,
                      MODEL_ERROR_CATEGORY: "A parameter or input value the model rejects (named in the message)"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.units: dict[str, str] = {}

    # ------------------------------------------------------------- variables
    def add(self, var, unit: str = ""):
        """Register ``var``; remember its unit (Real variables only)."""
        self.register_variable(var, nested=False)
        if unit:
            if unit not in _BASE_UNITS:
                raise ValueError(f"{var.name}: unit {unit!r} has no definition")
            self.units[var.name] = unit
        return var

    def register_dataclass_parameters(self, values: dict, params_type) -> None:
        """Expose each field of ``params_type`` as a fixed parameter stored in ``values``."""
        for f in fields(params_type):
            meta = f.metadata
            values[f.name] = f.default
            getter = (lambda n=f.name: values[n])
            setter = (lambda v, n=f.name: values.__setitem__(n, v))
            kind = {"bool": Boolean, "int": Integer}.get(str(f.type), Real)
            self.add(kind(meta["name"], causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                          description=meta["description"], getter=getter, setter=setter),
                     unit=meta["unit"] if kind is Real else "")

    def output(self, name: str, kind, getter, unit: str = "", description: str = ""):
        """Register a continuous output computed at initialisation."""
        variability = Fmi2Variability.continuous if kind is Real else Fmi2Variability.discrete
        return self.add(kind(name, causality=Fmi2Causality.output, variability=variability,
                             initial=Fmi2Initial.calculated, description=description, getter=getter),
                        unit=unit)

    def input(self, name: str, store: list, index: int, unit: str, description: str):
        """Register a continuous Real input kept in ``store[index]`` (start 0)."""
        return self.add(Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                             start=0.0, description=description, getter=lambda: store[index],
                             setter=lambda v: store.__setitem__(index, v)), unit=unit)

    # ---------------------------------------------------------------- errors
    def fail(self, name: str, problem: str):
        """Log an error naming the variable ``name`` and raise ``ModelFailure``."""
        message = f"{self.instance_name}: {name}: {problem}"
        self.log(message, Fmi2Status.error, MODEL_ERROR_CATEGORY)
        raise ModelFailure(message)

    # ----------------------------------------------------------------- state
    def model_state(self) -> dict[str, np.ndarray]:
        """Arrays of everything the model evolves (override)."""
        return {}

    def restore_model_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Put the arrays of ``model_state`` back (override)."""

    def _get_fmu_state(self):
        return {"variables": super()._get_fmu_state(), "arrays": self.model_state()}

    def _set_fmu_state(self, state):
        super()._set_fmu_state(state["variables"])
        self.restore_model_state(state["arrays"])

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        buf = io.BytesIO()
        variables = np.frombuffer(json.dumps(state["variables"]).encode("utf-8"), dtype=np.uint8)
        np.savez(buf, __variables__=variables, **state["arrays"])
        return buf.getvalue()

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "__variables__"}
            variables = json.loads(z["__variables__"].tobytes().decode("utf-8"))
        return {"variables": variables, "arrays": arrays}

    # ------------------------------------------------------ modelDescription
    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        used = sorted(set(self.units.values()))
        if used:
            unit_defs = Element("UnitDefinitions")
            for unit in used:
                u = SubElement(unit_defs, "Unit", name=unit)
                SubElement(u, "BaseUnit", {k: f"{v:.17g}" if k == "factor" else str(v)
                                           for k, v in _BASE_UNITS[unit].items()})
            children = list(root)
            position = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
            root.insert(position, unit_defs)
        for sv in root.find("ModelVariables"):
            unit = self.units.get(sv.get("name"))
            if unit:
                sv.find("Real").set("unit", unit)
        structure = root.find("ModelStructure")
        initial = SubElement(structure, "InitialUnknowns")
        for index, var in enumerate(self.vars.values(), start=1):
            if var.causality == Fmi2Causality.output:
                SubElement(initial, "Unknown", index=str(index))
        return root
