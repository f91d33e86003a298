"""What every pythonfmu slave of this project shares: parameters from a dataclass, units,
a complete ModelStructure, named errors and NumPy-aware FMU state.

pythonfmu 0.7.0 writes neither units nor ModelStructure/InitialUnknowns, and its FMU
state holds only registered variables (as JSON). ``ProjectSlave`` fills those gaps:

* ``register_dataclass_parameters`` exposes every field of a parameter dataclass (whose
  metadata carries the structured name, unit and description) as an FMI parameter.
* ``to_xml`` adds ``<UnitDefinitions>``, the ``unit`` of every Real variable,
  ``<InitialUnknowns>`` (every output, calculated at initialisation) and the outputs'
  dependencies: at a communication point on the inputs of ``output_dependencies``
  (``ModelStructure/Outputs``; an output not listed depends on no input: it is what the
  last step left, so hosts need not iterate a feedback loop through it), in
  Initialization Mode on every parameter and the inputs of ``initial_dependencies``.
* ``_get_fmu_state``/``_set_fmu_state`` add the model's NumPy arrays (subclasses
  implement ``model_state``/``restore_model_state``); the serialised form is one ``.npz``
  (no pickle), so a restored run continues bit for bit. A state from outside is checked
  before anything of it is restored, and bytes that are not a state never raise
  (``fmu_src/fmu_state.py``).
* ``InitialisingSlave`` (TetherCage, Vessel): outputs read in Initialization Mode are
  those of the model fmi2ExitInitializationMode will start from.
* ``fail`` logs an error naming the variable (category ``logModelError``) and raises, so
  the host sees the call fail (fmi2Error once the status shim is installed). Any
  exception leaving an FMI entry point balances pythonfmu's exception clean-up
  (``_guarded``), which would otherwise free the slave while still in use.
* pythonfmu runs the FMU's slave module again at every fmi2Instantiate and puts the
  resources folder on ``sys.path`` again: ``hold_slave_module`` and ``ProjectSlave``'s
  constructor keep that from accumulating (the slave module only imports the class,
  fmu_src/bundle.py), so a host can instantiate and free an FMU without end.
* ``get_real``/``set_real`` (and the Integer and Boolean ones) are pythonfmu's, made
  cheap per call. pythonfmu looks every value reference up in ``self.vars``,
  checks its type with ``isinstance`` and appends to a list, variable by variable, on
  every fmi2Get/fmi2Set. ``ProjectSlave`` keeps, per type, tables from value reference
  to getter and setter (filled by ``register_variable``) and turns each list of
  references into a "plan", remembered (hosts ask for the same references every step):
  the getters' values in a list; one call of an ``output_block`` (a function giving
  several outputs at once) when the references are outputs of a block; one slice
  assignment for inputs in consecutive places of one store (``input``). Anything the
  tables do not hold (an unknown reference, one of another type, a variable without a
  setter) goes to pythonfmu's method, which raises its error: values and errors are
  pythonfmu's.
"""
from __future__ import annotations

import ctypes
import sys
from dataclasses import fields
from functools import partial
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

from fmu_src.fmu_state import restorable_variables, state_from_bytes, state_to_bytes
from models.errors import ModelInputError

# SI base-unit exponents of every unit this project declares.
_BASE_UNITS = {
    "m": dict(m=1), "s": dict(s=1), "kg": dict(kg=1), "N": dict(kg=1, m=1, s=-2),
    "m/s": dict(m=1, s=-1), "m/s2": dict(m=1, s=-2), "kg/m": dict(kg=1, m=-1),
    "N/m": dict(kg=1, s=-2), "kg/m3": dict(kg=1, m=-3), "rad": dict(rad=1),
    "rad/s": dict(rad=1, s=-1), "deg": dict(rad=1, factor=0.017453292519943295),
    "N.m": dict(kg=1, m=2, s=-2), "N/m2": dict(kg=1, m=-1, s=-2), "kg.m2": dict(kg=1, m=2),
    "N.m/rad": dict(kg=1, m=2, s=-2, rad=-1), "W": dict(kg=1, m=2, s=-3), "J": dict(kg=1, m=2, s=-2),
    "N.s/m": dict(kg=1, s=-1), "N.m.s/rad": dict(kg=1, m=2, s=-1, rad=-1), "1/s": dict(s=-1),
}


_KINDS = (Real, Integer, Boolean)   # String get/set stay pythonfmu's (not per step)
_CONVERT = {Real: float, Integer: int, Boolean: bool}
_PYTHONFMU_GET = {Real: Fmi2Slave.get_real, Integer: Fmi2Slave.get_integer, Boolean: Fmi2Slave.get_boolean}
_PYTHONFMU_SET = {Real: Fmi2Slave.set_real, Integer: Fmi2Slave.set_integer, Boolean: Fmi2Slave.set_boolean}
_MAX_PLANS = 256


def _each(getters, convert):
    """pythonfmu's get_*: every getter called, its value converted."""
    return lambda: [convert(get()) for get in getters]


def _select(reader, index):
    """Values ``index`` of one call of a block's reader."""
    return lambda: (lambda values: [values[i] for i in index])(reader())


def _set_each(setters):
    """pythonfmu's set_*: the setters called in order, with as many values as there are."""
    def plan(values):
        for set_value, value in zip(setters, values):
            set_value(value)
    return plan


def _set_slice(store, first, count, each):
    """Inputs in consecutive places of one store: one slice assignment of the list of
    values (``each`` for anything else, e.g. fewer values than references, which
    pythonfmu's zip accepts)."""
    stop = first + count

    def plan(values):
        if type(values) is list and len(values) == count:
            store[first:stop] = values
        else:
            each(values)
    return plan


class ModelFailure(RuntimeError):
    """Raised by a slave after logging the reason; the host sees the call fail."""


LARGEST_STEP = "solver.largest_step"
"""The variable of the largest communication step (``ProjectSlave.add_largest_step``; the
status shim knows it by this name, fmu_src/fmi_contract.h)."""

MODEL_ERROR_CATEGORY = "logModelError"
"""Log category of a rejected parameter or input; the FMU's status shim
(fmu_src/status_shim.c) turns the failure that follows into fmi2Error."""

_py_incref = ctypes.pythonapi.Py_IncRef
_py_incref.argtypes, _py_incref.restype = [ctypes.py_object], None


def _balance_pythonfmu_cleanup(slave: Fmi2Slave) -> None:
    """Take one extra reference to what pythonfmu's C++ instance holds: the slave, its
    class and its log queue.

    pythonfmu 0.7.0 (PySlaveInstance::handle_py_exception) answers an exception raised in
    a slave method with ``cleanPyObject()``: it drops its references to these three
    objects but keeps the pointers, and drops them again when the host frees the instance
    (the destructor calls ``cleanPyObject()`` too). After a rejected input or parameter
    the objects were therefore released once too often and freed while still in use: the
    host process crashed at a later garbage collection (3 in 6 runs of a NaN input then
    fmi2FreeInstance through fmpy). One extra reference per raised failure balances that
    drop, so the objects live until fmi2FreeInstance releases them as usual. pythonfmu is
    pinned (pyproject.toml), so this exact behaviour is what runs. Every exception that
    leaves an FMI entry point takes it (:func:`_guarded`), whoever raised it: the model's
    named errors (:meth:`ProjectSlave.fail`) and pythonfmu's own (a value reference the
    FMU does not have: 3 of 6 processes crashed before the balance covered it).
    """
    for obj in (slave, type(slave), slave.log_queue):
        _py_incref(obj)


def hold_slave_module(namespace: dict, local_namespace: dict) -> None:
    """Called by an FMU's slave module with its ``globals()`` and ``locals()``.

    pythonfmu 0.7.0 (findClass, PySlaveInstance.cpp) looks for the slave class at every
    fmi2Instantiate: it imports the slave module, then runs its source once more with the
    module's dict as globals and a fresh dict as locals, then releases the module's dict,
    a reference it never took (PyModule_GetDict lends it). A slave module that defined
    the class made a new class at every run, which never died (findClass keeps the list
    of its MRO): 54 kB kept per instantiation. The slave module now only imports the
    class, and this takes, in that second run (locals not the globals), the reference
    pythonfmu releases, so the module's dict outlives any number of instantiations. (If a
    pythonfmu did not release it, the dict of a module that lives to the process's end
    would only be held once more.)"""
    if local_namespace is not namespace:
        _py_incref(namespace)


def _forget_repeated_path(folder: str | None) -> None:
    """pythonfmu 0.7.0 puts the FMU's resources folder first on ``sys.path`` at every
    fmi2Instantiate and never takes it off: ``sys.path`` grew by one entry per
    instantiation (and every later import searched them all). Keeps its first one."""
    if folder in sys.path:
        first = sys.path.index(folder) + 1
        sys.path[first:] = [path for path in sys.path[first:] if path != folder]


def _marking_initialised(method):
    """``exit_initialization_mode`` that marks the slave initialised when it succeeds
    (``ProjectSlave.initialised``: from then on the model has its fixed parameters)."""
    def exit_initialization_mode(self):
        result = method(self)
        self.initialised = True
        return result
    exit_initialization_mode.__doc__ = method.__doc__
    return exit_initialization_mode


_FMI_ENTRIES = ("setup_experiment", "enter_initialization_mode", "exit_initialization_mode", "do_step",
                "terminate", "get_real", "get_integer", "get_boolean", "get_string", "set_real", "set_integer",
                "set_boolean", "set_string", "_get_fmu_state", "_set_fmu_state")
"""The slave methods pythonfmu's C++ instance calls, whose exceptions it answers with its
clean-up (:func:`_balance_pythonfmu_cleanup`). (The state (de)serialisers are static
methods, called without the slave: they cannot be guarded, and never raise for what a
host gives them, ``fmu_state.state_from_bytes``.)"""


def _guarded(method):
    """``method`` balancing pythonfmu's clean-up once for an exception that leaves it (the
    exception is marked, so an entry point called from another balances it once)."""
    def entry(self, *args):
        try:
            return method(self, *args)
        except BaseException as err:
            if not getattr(err, "_pythonfmu_balanced", False):
                err._pythonfmu_balanced = True
                _balance_pythonfmu_cleanup(self)
            raise
    entry.__name__, entry.__doc__, entry.guarded = method.__name__, method.__doc__, True
    return entry


def _guard_entries(cls, inherited: bool = False) -> None:
    """Guard the FMI entry points ``cls`` defines (and, if ``inherited``, those it inherits)."""
    for name in _FMI_ENTRIES:
        method = cls.__dict__.get(name) or (getattr(cls, name) if inherited else None)
        if method is not None and not getattr(method, "guarded", False):
            setattr(cls, name, _guarded(method))


class ProjectSlave(Fmi2Slave):
    """Base of the project's slaves (see the module docstring)."""

    log_categories = {**Fmi2Slave.log_categories,
                      MODEL_ERROR_CATEGORY: "A parameter or input value the model rejects (named in the message)"}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "exit_initialization_mode" in cls.__dict__:
            cls.exit_initialization_mode = _marking_initialised(cls.__dict__["exit_initialization_mode"])
        _guard_entries(cls)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _forget_repeated_path(self.resources)
        self.initialised = False        # fmi2ExitInitializationMode succeeded (a new instance at fmi2Reset)
        self.units: dict[str, str] = {}
        # per type: value reference -> getter / setter, the output blocks, the remembered plans
        # of get_* and set_* calls (see the module docstring)
        self._getters = {kind: {} for kind in _KINDS}
        self._setters = {kind: {} for kind in _KINDS}
        self._blocks = {kind: [] for kind in _KINDS}
        self._slots: dict[int, tuple[list, int]] = {}       # inputs: value reference -> (store, index)
        self._plans = {kind: {} for kind in _KINDS}
        self._set_plans = {kind: {} for kind in _KINDS}
        self._real_plans, self._real_set_plans = self._plans[Real], self._set_plans[Real]
        self._integer_plans, self._integer_set_plans = self._plans[Integer], self._set_plans[Integer]
        self._boolean_plans, self._boolean_set_plans = self._plans[Boolean], self._set_plans[Boolean]

    # ------------------------------------------------------------- variables
    def register_variable(self, var, nested: bool = True):
        super().register_variable(var, nested)
        vr = var.value_reference
        for kind in _KINDS:
            if isinstance(var, kind):
                self._getters[kind][vr] = var.getter
                if var.setter is not None:
                    self._setters[kind][vr] = var.setter
        self._forget_plans()

    def _forget_plans(self) -> None:
        for plans in (*self._plans.values(), *self._set_plans.values()):
            plans.clear()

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

    def add_largest_step(self, getter, description: str):
        """Register ``solver.largest_step`` (s; a local variable, calculated, fixed after
        initialisation): the largest communication step fmi2DoStep takes, ``getter()``.
        The status shim reads it at the end of initialisation and refuses a larger step
        (fmi2Error) before it reaches the slave."""
        return self.add(Real(LARGEST_STEP, causality=Fmi2Causality.local, variability=Fmi2Variability.fixed,
                             initial=Fmi2Initial.calculated, description=description, getter=getter), unit="s")

    def input(self, name: str, store: list, index: int, unit: str, description: str):
        """Register a continuous Real input kept in ``store[index]`` (start 0)."""
        var = self.add(Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                            start=0.0, description=description, getter=partial(store.__getitem__, index),
                            setter=partial(store.__setitem__, index)), unit=unit)
        self._slots[var.value_reference] = (store, index)
        self._forget_plans()
        return var

    # ------------------------------------------------- fmi2Get/fmi2Set, fast
    def output_block(self, kind, names, reader) -> None:
        """Let one call of ``reader()`` give the values of the registered ``kind`` (Real,
        Integer or Boolean) variables ``names``: a list in that order, each value exactly
        what pythonfmu's getter of that variable would give after its conversion (float,
        int, bool). An fmi2Get of those variables, or of any selection of them, then calls
        ``reader`` once instead of a getter per variable."""
        by_name = {var.name: vr for vr, var in self.vars.items() if isinstance(var, kind)}
        missing = [name for name in names if name not in by_name]
        if missing:
            raise ValueError(f"output_block: no {kind.__name__} variables {missing}")
        self._blocks[kind].append(({by_name[name]: i for i, name in enumerate(names)}, reader))
        self._forget_plans()

    def _plan(self, kind, vrs):
        """A function of no arguments giving pythonfmu's ``get_<kind>(vrs)``, remembered per
        ``vrs`` (hosts ask for the same references every step)."""
        vrs = list(vrs)
        getters = self._getters[kind]
        if not all(vr in getters for vr in vrs):
            return partial(_PYTHONFMU_GET[kind], self, vrs)     # pythonfmu's error, not remembered
        for positions, reader in self._blocks[kind]:
            if vrs and all(vr in positions for vr in vrs):
                index = [positions[vr] for vr in vrs]
                plan = reader if index == list(range(len(positions))) else _select(reader, index)
                break
        else:
            plan = _each(tuple(getters[vr] for vr in vrs), _CONVERT[kind])
        return self._remember(self._plans[kind], vrs, plan)

    def _set_plan(self, kind, vrs):
        """A function of the values doing pythonfmu's ``set_<kind>(vrs, values)``,
        remembered per ``vrs``."""
        vrs = list(vrs)
        setters = self._setters[kind]
        if not all(vr in setters for vr in vrs):
            return partial(_PYTHONFMU_SET[kind], self, vrs)     # pythonfmu's error, not remembered
        each = _set_each(tuple(setters[vr] for vr in vrs))
        slots = [self._slots.get(vr) for vr in vrs]
        plan = each
        if vrs and None not in slots:
            store, first = slots[0]
            if all(slot[0] is store and slot[1] == first + i for i, slot in enumerate(slots)):   # one slice
                plan = _set_slice(store, first, len(vrs), each)
        return self._remember(self._set_plans[kind], vrs, plan)

    @staticmethod
    def _remember(plans: dict, vrs: list, plan):
        if len(plans) < _MAX_PLANS:
            plans[tuple(vrs)] = plan
        return plan

    # pythonfmu's semantics: values converted as pythonfmu converts them; set_* in order;
    # whatever the tables lack goes to pythonfmu's method, which gives its error (KeyError
    # for an unknown reference, TypeError for one of another type or without a setter),
    # having set the values before it, as it would.
    def get_real(self, vrs):
        plan = self._real_plans.get(tuple(vrs))
        return (plan or self._plan(Real, vrs))()

    def get_integer(self, vrs):
        plan = self._integer_plans.get(tuple(vrs))
        return (plan or self._plan(Integer, vrs))()

    def get_boolean(self, vrs):
        plan = self._boolean_plans.get(tuple(vrs))
        return (plan or self._plan(Boolean, vrs))()

    def set_real(self, vrs, values):
        plan = self._real_set_plans.get(tuple(vrs))
        (plan or self._set_plan(Real, vrs))(values)

    def set_integer(self, vrs, values):
        plan = self._integer_set_plans.get(tuple(vrs))
        (plan or self._set_plan(Integer, vrs))(values)

    def set_boolean(self, vrs, values):
        plan = self._boolean_set_plans.get(tuple(vrs))
        (plan or self._set_plan(Boolean, vrs))(values)

    # ---------------------------------------------------------------- errors
    def fail(self, name: str, problem: str):
        """Log an error naming the variable ``name`` and raise ``ModelFailure``."""
        message = f"{self.instance_name}: {name}: {problem}"
        self.log(message, Fmi2Status.error, MODEL_ERROR_CATEGORY)
        raise ModelFailure(message)       # balanced by the entry point it leaves (_guarded)

    # ----------------------------------------------------------------- state
    def model_state(self) -> dict[str, np.ndarray]:
        """Arrays of everything the model evolves (override)."""
        return {}

    def restore_model_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Put the arrays of ``model_state`` back (override)."""

    def _get_fmu_state(self):
        return {"variables": super()._get_fmu_state(), "arrays": self.model_state()}

    def _set_fmu_state(self, state):
        """Restore ``state``: its variables and the model's arrays each checked first
        (``fmu_state.restorable_variables``, the model's ``set_state``), so a state the
        FMU cannot take fails the call (fmi2Error naming ``fmu_state``) and changes
        nothing. Only variables of the FMU are set, through their setters."""
        try:
            restore = restorable_variables(self.vars, state, self.initialised)
            self.restore_model_state(state["arrays"])
        except ModelInputError as err:
            self.fail(err.name, f"{err.problem} (fmi2SetFMUstate: nothing was restored)")
        for setter, value in restore:
            setter(value)

    _fmu_state_to_bytes = staticmethod(state_to_bytes)
    _fmu_state_from_bytes = staticmethod(state_from_bytes)

    # ------------------------------------------------------ modelDescription
    output_dependencies: dict[str, tuple[str, ...]] = {}
    """Output name -> the inputs it depends on at a communication point (without a step);
    not listed: none."""
    initial_dependencies: dict[str, tuple[str, ...]] = {}
    """Output name -> the inputs it depends on in Initialization Mode (besides the
    parameters); not listed: none."""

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
        index = {var.name: i for i, var in enumerate(self.vars.values(), start=1)}
        causality = {var.name: var.causality for var in self.vars.values()}
        parameters = [index[name] for name, kind in causality.items() if kind == Fmi2Causality.parameter]
        for table in (self.output_dependencies, self.initial_dependencies):
            for name, inputs in table.items():
                if causality.get(name) != Fmi2Causality.output or any(
                        causality.get(i) != Fmi2Causality.input for i in inputs):
                    raise ValueError(f"dependencies of {name}: {inputs} (an output on inputs of {type(self).__name__})")

        def listed(indices) -> str:
            return " ".join(map(str, sorted(indices)))

        structure = root.find("ModelStructure")
        by_index = {i: name for name, i in index.items()}
        for unknown in structure.find("Outputs"):
            name = by_index[int(unknown.get("index"))]
            unknown.set("dependencies", listed(index[i] for i in self.output_dependencies.get(name, ())))
        initial = SubElement(structure, "InitialUnknowns")
        for var in self.vars.values():
            if var.causality == Fmi2Causality.output:
                inputs = [index[i] for i in self.initial_dependencies.get(var.name, ())]
                SubElement(initial, "Unknown", index=str(index[var.name]), dependencies=listed(parameters + inputs))
        return root


_guard_entries(ProjectSlave, inherited=True)


class InitialisingSlave(ProjectSlave):
    """A slave whose model is built at fmi2ExitInitializationMode from settings (its
    parameters and some inputs; ``initial_settings``, ``build_model``): the outputs read in
    Initialization Mode are those of the model it will start from (``current``), built at
    the first read, again when the settings change, and kept for
    fmi2ExitInitializationMode (``start_model``). While the settings cannot be used the
    outputs are the running model's and the error (remembered: not built again at every
    read) comes at fmi2ExitInitializationMode. So a host that passes outputs on before
    leaving initialisation (libcosim, ecos; one that orders the exchange by the
    InitialUnknowns' dependencies) starts from the values the FMU starts from."""

    _initialising = False
    _initial: tuple | None = None       # (settings, the model or the ModelInputError building it raised)

    def initial_settings(self) -> tuple:
        """What the model is built from, comparable (override)."""
        raise NotImplementedError

    def build_model(self, settings: tuple):
        """The model of ``settings``, at rest (override); raises ModelInputError."""
        raise NotImplementedError

    @property
    def current(self):
        """The model the outputs read: in Initialization Mode the one
        fmi2ExitInitializationMode will start from, else the running one (``model``)."""
        if not self._initialising:
            return self.model
        initial = self._initial_model()
        return self.model if isinstance(initial, ModelInputError) else initial

    def _initial_model(self):
        settings = self.initial_settings()
        if self._initial is None or self._initial[0] != settings:
            try:
                outcome = self.build_model(settings)
            except ModelInputError as err:
                outcome = err
            self._initial = settings, outcome
        return self._initial[1]

    def enter_initialization_mode(self):
        self._initialising = True

    def start_model(self) -> None:
        """At fmi2ExitInitializationMode: the model of the settings becomes the running one,
        or the error building it fails the call (``fail``, naming the variable)."""
        initial, self._initial, self._initialising = self._initial_model(), None, False
        if isinstance(initial, ModelInputError):
            self.fail(initial.name, initial.problem)
        self.model = initial
