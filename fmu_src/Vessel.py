"""Vessel: FMI 2.0 co-simulation slave over models.vessel.vessel_model.VesselModel.

Heave up, angles in rad, earth-fixed motions of G from its design position (the body
frame at rest: static sinkage and trim under the tether are part of them), tether
tension positive pulling the A-frame sheave down, SI units. The physics and its
conventions are documented in ``models/vessel/vessel_model.py``; this file only maps
FMI variables onto it. The hull's hydrodynamic database and its parameter defaults
(mass, G, radii of gyration, A-frame) and its slender members for Morison drag are the
FMU's resources (``vessel_database.npz``, ``vessel_defaults.json``, written at build time by
``models/vessel/hull_build.py``). Its ``requirements.txt`` lists NumPy, SciPy and numba;
numba compiles the non-linear Froude-Krylov kernels (2.3× faster), and a host without it
still runs the FMU, on NumPy alone, and says so in the log. The model
is (re)built at fmi2ExitInitializationMode from the parameters and the tether tension
the host has set, in static equilibrium under that tension; parameters it cannot use fail
that call with fmi2Error and a message naming the parameter (a hull with no stable
equilibrium, GM ≤ 0: ``cog.z``, with GM_T and GM_L in m). Outputs read in initialisation
mode are those of that model already (built at the first read, again when a parameter or
the tension changes, and kept for fmi2ExitInitializationMode), so a host that passes them
on before leaving initialisation (libcosim, ecos: e.g. the sheave's acceleration in waves
to a winch) starts from the same values as one that reads them after; while the values set
so far cannot be used, the outputs are the defaults' and the error comes at
fmi2ExitInitializationMode.

Dependencies (modelDescription): at a communication point no output depends on the
tension set since the last step (the step held the tension it was given; the
acceleration is that of the step's end under it), so a host needs no iteration of the
vessel-tether loop. In Initialization Mode the equilibrium's heave, roll and pitch
(static sinkage, heel and trim under the pull), and with them the sheave's heave and
acceleration, depend on ``aframe.tether_tension``; surge, sway, yaw, the velocities (at
rest) and the wave elevation do not.
"""
from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

from pythonfmu import Real
from pythonfmu.default_experiment import DefaultExperiment

# The pythonfmu loader finds the slave class by the literal text "class X(Fmi2Slave):",
# hence the alias.
from fmu_src.slave_support import InitialisingSlave as Fmi2Slave
from models.errors import InputError, ModelInputError
from models.vessel.hydrodb import HydroDatabase
from models.vessel.vessel_model import MAX_SUBSTEPS, VesselModel
from models.vessel.vessel_params import DATABASE_FILE, VesselParameters, hull_defaults, hull_members

_DOFS = (("surge", "m"), ("sway", "m"), ("heave", "m"), ("roll", "rad"), ("pitch", "rad"), ("yaw", "rad"))


class Vessel(Fmi2Slave):
    author = "tethersim"
    description = ("Support ship in waves, 6 dof in the time domain (Cummins; MOTSIM-style): non-linear "
                   "Froude-Krylov on the instantaneous wetted surface, capytaine radiation/diffraction, viscous "
                   "damping of every dof, soft moorings, tether pull at the A-frame sheave")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=600.0, step_size=0.05)
    initial_dependencies = {name: ("aframe.tether_tension",) for name in (
        "motion.heave", "motion.roll", "motion.pitch", "aframe.heave", "aframe.heave_acceleration")}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        folder = Path(self.resources)
        self.database = HydroDatabase.load(folder / DATABASE_FILE)
        self.values: dict = {}
        self.register_dataclass_parameters(self.values, VesselParameters)
        defaults = hull_defaults(folder)
        self.values.update({f.name: getattr(defaults, f.name) for f in fields(VesselParameters)})
        self.inputs = [0.0]
        self.input("aframe.tether_tension", self.inputs, 0, "N",
                   "Pull of a vertical tether hanging from the A-frame sheave (positive pulls it down)")
        self.members = hull_members(folder)
        self.model = VesselModel(self.database, defaults, members=self.members)
        for index, (name, unit) in enumerate(_DOFS):
            self.output(f"motion.{name}", Real, lambda i=index: float(self.current.pose[i]), unit,
                        f"{name.capitalize()} of G from its design position (earth axes, z up; static "
                        "sinkage included)" if index < 3 else
                        f"{name.capitalize()} angle (Z-Y-X Euler, about G; static heel/trim included)")
            self.output(f"motion.{name}_velocity", Real, lambda i=index: float(self.current.velocity[i]),
                        f"{unit}/s", f"Rate of motion.{name}")
        self.output("aframe.heave", Real, lambda: self.current.aframe[0], "m",
                    "Vertical displacement of the A-frame sheave from its equilibrium position (up)")
        self.output("aframe.heave_velocity", Real, lambda: self.current.aframe[1], "m/s",
                    "Vertical velocity of the A-frame sheave (up)")
        self.output("aframe.heave_acceleration", Real, lambda: self.current.aframe[2], "m/s2",
                    "Vertical acceleration of the A-frame sheave (up)")
        self.output("wave.elevation", Real, lambda: self.current.wave_elevation, "m",
                    "Incident-wave elevation at the vessel's mean origin (calm waterline amidships)")
        self.add_largest_step(lambda: self.current.largest_step,
                              f"Largest communication step fmi2DoStep takes: {MAX_SUBSTEPS} internal steps of "
                              "solver.max_step (100 s at its default); a larger step is refused (fmi2Error)")

    def initial_settings(self) -> tuple:
        return repr(sorted(self.values.items())), self.inputs[0]

    def build_model(self, settings: tuple) -> VesselModel:
        """The model of the parameters, in equilibrium under the tether tension (N)."""
        if not math.isfinite(settings[1]):
            raise InputError("aframe.tether_tension", f"initial tension is {settings[1]!r}")
        return VesselModel(self.database, VesselParameters(**self.values), settings[1], self.members)

    def exit_initialization_mode(self):
        self.start_model()
        if self.model.nonlinear is not None:
            self.log(f"{self.instance_name}: non-linear Froude-Krylov by {self.model.nonlinear.method}")
        return True

    def do_step(self, current_time: float, step_size: float) -> bool:
        try:
            self.model.step(step_size, self.inputs[0])
        except ModelInputError as err:
            self.fail(err.name, err.problem)
        return True

    def model_state(self):
        return self.model.get_state()

    def restore_model_state(self, arrays):
        self.model.set_state(arrays)
