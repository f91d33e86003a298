"""TetherCage: FMI 2.0 co-simulation slave over models.tether.tether_model.TetherCageModel.

Heave positive UP, tensions positive in tension, SI units. The physics and its
conventions are documented in ``models/tether/tether_model.py``; this file only maps FMI
variables onto it. The model is (re)built at fmi2ExitInitializationMode from the
parameter values the host has set. The warnings of its ``step`` (a velocity input that
disagrees with the heave input, the first Newton failure of the solver, pay-out inputs
that disagree; each once) are logged with status fmi2Warning, category
``logStatusWarning``; the step still succeeds.

Pay-out (launch and recovery; ``models/tether/tether_payout.py``): the inputs
``winch.payout`` (m, unstretched tether paid out since the start, + lengthens the
deployed tether) and ``winch.payout_rate`` (m/s, + pays out) are, like the sheave inputs,
values at the START of the step: the rate is held over the step and the position
re-synchronises (the model's pay-out at the end of the step is ``winch.payout +
winch.payout_rate·H``, a step shorter than the one before making its share of the
correction only; when the two disagree the position wins and a warning is logged
once). The output ``tether.deployed_length`` (m, unstretched) is ``tether.length`` (the
length deployed at the start) plus the pay-out. Left unconnected (both 0) the FMU
behaves exactly as with a fixed length. A pay-out below the minimum deployed length, or
a non-finite pay-out input, fails the step (fmi2Error naming the input).

Native hot path (``fmu_src/native_path.py``): after initialisation the FMU's entry library
takes the steps without entering Python (``models/tether/native_step.py``: the same
compiled step as ``TetherCageModel.step``, so the same results bit for bit, the same
warnings and errors), pay-out included; a split or merge of the top element, a rejected
input and everything rare go through this slave. ``solver.native_step`` = false or the environment variable ``TETHERSIM_NATIVE=0``
forces the Python path.

Outputs read in Initialization Mode are those of the model fmi2ExitInitializationMode will
start from (built from the parameters and ``ship.heave`` set so far, again when they
change; while they cannot be used, the running model's, and the error comes at
fmi2ExitInitializationMode): a host that hands ``tension.top`` to the vessel before
leaving initialisation (libcosim, ecos) hands over the static tension of the tether it
set up. Dependencies (modelDescription): at a communication point every output is what
the last step left, so none depends on an input set since; in Initialization Mode only
``cage.heave`` depends on an input (``ship.heave``: the cage's static position moves
with the sheave's), all on the parameters.
"""
from __future__ import annotations

import math

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Variability, Integer, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

# The pythonfmu loader finds the slave class by the literal text "class X(Fmi2Slave):",
# hence the alias.
from fmu_src.native_path import NativePath
from models.tether import native_step
from fmu_src.slave_support import InitialisingSlave as Fmi2Slave
from models.errors import ModelInputError
from models.tether.tether_model import MAX_SUBSTEPS, TetherCageModel
from models.tether.tether_params import TetherCageParameters

# the inputs in one store, the native step's order (models/tether/native_step.py)
_HEAVE, _VELOCITY, _ACCELERATION, _PAYOUT, _PAYOUT_RATE = range(5)
# the Real outputs in the order of TetherCageModel.real_outputs (one output_block)
_REAL_BLOCK = ["tension.top", "tension.cage", "cage.depth", "cage.heave", "cage.heave_velocity",
               "cage.heave_acceleration"]
_isfinite = math.isfinite

WARNING_CATEGORY = "logStatusWarning"
"""Log category of the model's warnings (fmi2Warning): inconsistent sheave inputs, solver trouble."""


class TetherCage(Fmi2Slave):
    author = "tethersim"
    description = ("Vertically tethered ROV cage: lumped-mass tension-only tether (Driscoll, Lueck & Nahon 2000) "
                   "with quadratic cage drag and a wake model, driven by the ship's sheave heave")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=600.0, step_size=0.01)
    initial_dependencies = {"cage.heave": ("ship.heave",)}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values: dict = {}
        self.register_dataclass_parameters(self.values, TetherCageParameters)
        self.use_acceleration_input = False
        self._flag("ship.use_acceleration_input", "use_acceleration_input",
                   "true: take the sheave acceleration from ship.heave_acceleration; "
                   "false: estimate it from successive ship.heave_velocity samples")
        self.inputs = np.zeros(5)
        self.input("ship.heave", self.inputs, _HEAVE, "m", "Heave of the A-frame sheave (up)")
        self.input("ship.heave_velocity", self.inputs, _VELOCITY, "m/s",
                   "Sheave heave velocity (up); ignored when ship.derive_velocity is true")
        self.input("ship.heave_acceleration", self.inputs, _ACCELERATION, "m/s2",
                   "Sheave heave acceleration (up); used when ship.use_acceleration_input is true")
        self.model = TetherCageModel()
        self.output("tension.top", Real, lambda: self.current.top_tension, "N",
                    "Force of the tether on the sheave (tension at the A-frame)")
        self.output("tension.cage", Real, lambda: self.current.cage_tension, "N", "Tension at the cage termination T(L)")
        self.output("cage.depth", Real, lambda: self.current.cage_depth, "m", "Depth of the cage below the sheave (down)")
        self.output("cage.heave", Real, lambda: self.current.cage_heave, "m", "Cage heave from static equilibrium (up)")
        self.output("cage.heave_velocity", Real, lambda: self.current.cage_heave_velocity, "m/s", "Cage heave velocity (up)")
        self.output("cage.heave_acceleration", Real, lambda: self.current.cage_heave_acceleration, "m/s2",
                    "Cage heave acceleration (up)")
        self.output("tether.slack", Boolean, lambda: self.current.slack, description="Some tether element is slack now")
        self.output("snap.count", Integer, lambda: self.current.snap_count,
                    description="Snap loads so far: tension.cage back at 25 % of static from below 1 % at 5 static "
                                "tensions per second or faster, echoes within 2L/c not counted")
        self.output("solver.newton_failures", Integer, lambda: self.current.newton_failures,
                    description="Solver substeps whose Newton iteration reached its iteration limit so far "
                                "(should stay 0; if not, make solver.max_step smaller)")
        # the outputs of each type from one call of the model (fmi2Get*, every step)
        self._outputs_from_step = False
        self.output_block(Real, _REAL_BLOCK, self._real_outputs)
        self.output_block(Integer, ["snap.count", "solver.newton_failures"], lambda: self.current.integer_outputs())
        self.output_block(Boolean, ["tether.slack"], lambda: [self.current.slack])
        # registered after the older variables, whose value references so stay what they were
        self.derive_velocity = False
        self._flag("ship.derive_velocity", "derive_velocity",
                   "true: derive the sheave velocity from successive ship.heave samples (second-order backward "
                   "difference) and ignore ship.heave_velocity, for hosts that connect the heave only; false: "
                   "take ship.heave_velocity")
        self.input("winch.payout", self.inputs, _PAYOUT, "m",
                   "Unstretched tether paid out since the start (+ lengthens the deployed tether)")
        self.input("winch.payout_rate", self.inputs, _PAYOUT_RATE, "m/s",
                   "Pay-out rate (+ pays out), held over the step; winch.payout re-synchronises the length")
        self.output("tether.deployed_length", Real, lambda: self.current.deployed_length, "m",
                    "Unstretched tether deployed now: tether.length plus the pay-out")
        self.output_block(Real, _REAL_BLOCK + ["tether.deployed_length"],
                          lambda: self._real_outputs() + [self.current.deployed_length])
        self.add_largest_step(lambda: self.current.largest_step,
                              f"Largest communication step fmi2DoStep takes: {MAX_SUBSTEPS} internal steps of "
                              "solver.max_step (1000 s at its default); a larger step is refused (fmi2Error)")
        self.native_step = True
        self._flag("solver.native_step", "native_step",
                   "true: the FMU's entry library takes the steps the compiled step covers without entering "
                   "Python (the same results, bit for bit); false: every call goes through Python (comparison, "
                   "debugging; so does the environment variable TETHERSIM_NATIVE=0)")
        vr = {var.name: ref for ref, var in self.vars.items()}
        self.native = NativePath(self, native_step.native_step, self.inputs, (
            [vr[name] for name in ("ship.heave", "ship.heave_velocity", "ship.heave_acceleration", "winch.payout",
                                   "winch.payout_rate")],
            [vr[name] for name in _REAL_BLOCK + ["tether.deployed_length"]],
            [vr["snap.count"], vr["solver.newton_failures"]], [vr["tether.slack"]]), self._native_warnings)

    def _flag(self, name: str, attribute: str, description: str) -> None:
        """A fixed Boolean parameter kept in ``self.<attribute>``."""
        self.add(Boolean(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                         description=description, getter=lambda: getattr(self, attribute),
                         setter=lambda v: setattr(self, attribute, v)))

    def initial_settings(self) -> tuple:
        return repr(sorted(self.values.items())), self.inputs.item(_HEAVE)

    def build_model(self, settings: tuple) -> TetherCageModel:
        """The model of the parameters, at rest with the sheave at ``ship.heave``."""
        model = TetherCageModel(TetherCageParameters(**self.values))
        model.reset(settings[1])
        return model

    def exit_initialization_mode(self):
        self._outputs_from_step = False
        self.start_model()
        self._arm()
        return True

    def do_step(self, current_time: float, step_size: float) -> bool:
        heave, velocity, acceleration, payout, payout_rate = self.inputs.tolist()
        derive, measured = self.derive_velocity, self.use_acceleration_input
        # inputs the model does not use: a non-finite one is the host's error all the same
        if derive and not _isfinite(velocity):
            self.fail("ship.heave_velocity", f"input is {velocity!r} at t = {current_time:g} s; the step was not taken")
        if not measured and not _isfinite(acceleration):
            self.fail("ship.heave_acceleration",
                      f"input is {acceleration!r} at t = {current_time:g} s; the step was not taken")
        self._outputs_from_step = False
        try:
            warnings = self.model.step(step_size, heave, None if derive else velocity,
                                       acceleration if measured else None, payout, payout_rate)
        except ModelInputError as err:
            self.fail(err.name, f"{err.problem} at t = {current_time:g} s; the step was not taken")
        self._outputs_from_step = True
        self._log_warnings(warnings, current_time, self._log)
        self._arm()
        return True

    def _log(self, category: str, message: str) -> None:
        self.log(message, Fmi2Status.warning, category)

    def _log_warnings(self, warnings, current_time: float, log) -> None:
        """Log the (name, text) pairs of the step from ``current_time`` (s) with ``log``
        (``_log``, or the native path's: the same text either way)."""
        for name, problem in warnings:
            log(WARNING_CATEGORY, f"{self.instance_name}: {name}: in the step from t = {current_time:g} s, {problem}")

    def _arm(self) -> None:
        """Let the native path take the next steps (``fmu_src/native_path.py``)."""
        if self.native_step and self.native.available:
            self.native.arm(*native_step.arguments(self.model, self.inputs, self.native.outputs, self.derive_velocity,
                                                   self.use_acceleration_input))

    def _native_warnings(self, code: int, current_time: float, step_size: float) -> None:
        """Log the warnings of a native step (``native_step.native_step``'s ``code``)."""
        warnings = self.model.step_warnings(native_step.warnings_status(code), step_size)
        self._log_warnings(warnings, current_time, self.native.log)

    def _real_outputs(self) -> list[float]:
        """The Real outputs as the model's last step left them (``last_step_outputs``) while
        the model has not changed since (``_outputs_from_step``: set by ``do_step``, cleared
        by all else that changes the model), else as the model (``current``) computes them now."""
        return self.model.last_step_outputs.tolist() if self._outputs_from_step else self.current.real_outputs()

    def model_state(self):
        return self.model.get_state()

    def restore_model_state(self, arrays):
        self.model.set_state(arrays)
        self._outputs_from_step = False
        self._arm()
