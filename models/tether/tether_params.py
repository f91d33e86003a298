"""Parameters of the tether + cage + wake model, with their structured names, units and checks.

Defaults are the ROPOS system of the paper (Table 1, MODEL.md §5) at 1730 m. Every field
carries its structured name (``tether.length`` …), SI unit and description as dataclass
metadata; the FMU wrapper exposes exactly these, and every error message uses the name.
"""
from __future__ import annotations

from dataclasses import dataclass

from models.errors import ParameterError
from models.parameter_fields import check_fields
from models.parameter_fields import parameter as _p


@dataclass
class TetherCageParameters:
    """All parameters of a vertically tethered cage (SI units, z positive down in the model)."""

    length: float = _p("tether.length", "m", "Unstretched deployed tether length L", 1730.0, positive=True)
    elements: int = _p("tether.elements", "", "Number of tether elements N", 50, minimum=1, maximum=5000)
    mass_per_length: float = _p("tether.mass_per_length", "kg/m",
                                "Effective tether mass per unit length m, entrained water included", 3.01,
                                positive=True)
    weight_per_length: float = _p("tether.weight_per_length", "N/m",
                                  "In-water tether weight per unit length W", 25.4, minimum=0.0)
    axial_stiffness: float = _p("tether.axial_stiffness", "N", "Axial stiffness EA", 45.5e6, positive=True)
    diameter: float = _p("tether.diameter", "m", "Tether diameter D", 0.03, positive=True)
    drag_coefficient: float = _p("tether.drag_coefficient", "", "Tangential drag coefficient CDT", 0.02,
                                 minimum=0.0)
    damping_ratio: float = _p("tether.damping_ratio", "",
                              "Kelvin-Voigt axial damping, as the damping ratio of the fundamental axial mode "
                              "(stiffness-proportional: higher modes more); acts only while an element is taut",
                              0.0, minimum=0.0, below=1.0)
    consistent_mass: bool = _p("tether.consistent_mass", "",
                               "Use the consistent element mass matrix instead of lumped masses", False)
    cage_mass: float = _p("cage.mass", "kg", "Cage virtual mass M_CG (structure + added + entrained water)",
                          7750.0, positive=True)
    cage_weight: float = _p("cage.weight", "N", "Cage in-water weight W_CG", 43200.0, minimum=0.0)
    cage_drag: float = _p("cage.drag", "kg/m", "Cage quadratic drag coefficient CV_CG = rho*A_C*C_D/2",
                          8150.0, minimum=0.0)
    rov_mass: float = _p("rov.mass", "kg", "ROV virtual mass when in the cage (0: ROV out)", 0.0, minimum=0.0)
    rov_weight: float = _p("rov.weight", "N", "ROV in-water weight when in the cage (0: ROV out)", 0.0)
    wake_enabled: bool = _p("wake.enabled", "", "Model the wake of the cage (paper section 7)", True)
    wake_decay_time: float = _p("wake.decay_time", "s", "Decay time of the wake's momentum tau", 2.9,
                                positive=True)
    wake_contact_length: float = _p("wake.contact_length", "m",
                                    "Vertical extent over which wake parcels act on the cage (about the cage "
                                    "height)", 2.9, positive=True)
    wake_drag_factor_down: float = _p("wake.drag_factor_down", "",
                                      "Cage drag coefficient factor for downward motion through the water",
                                      1.0, minimum=0.0)
    wake_drag_factor_up: float = _p("wake.drag_factor_up", "",
                                    "Cage drag coefficient factor for upward motion through the water",
                                    1.0, minimum=0.0)
    wake_added_mass_down: float = _p("wake.added_mass_down", "kg",
                                     "Added mass change while the cage moves down", 0.0)
    wake_added_mass_up: float = _p("wake.added_mass_up", "kg",
                                   "Added mass change while the cage moves up", 0.0)
    water_density: float = _p("water.density", "kg/m3", "Sea water density rho_w", 1025.0, positive=True)
    gravity: float = _p("gravity", "m/s2", "Acceleration of gravity (checks W < m*g)", 9.81, positive=True)
    max_step: float = _p("solver.max_step", "s",
                         "Largest internal integration step; communication steps are divided to fit. A mode "
                         "of frequency f has a period error of about (2*pi*f*dt)^2/12: 0.4 % at 3.4 Hz "
                         "with 10 ms",
                         0.01, positive=True)
    hht_alpha: float = _p("solver.hht_alpha", "",
                          "HHT-alpha numerical damping of unresolved element modes, in [-1/3, 0] "
                          "(0: trapezoidal rule)", -0.05, minimum=-1.0 / 3.0, maximum=0.0)

    def validate(self) -> None:
        """Raise ``ParameterError`` naming the first parameter that cannot be used."""
        check_fields(self)
        if self.weight_per_length >= self.mass_per_length * self.gravity:
            raise ParameterError("tether.weight_per_length",
                                 f"in-water weight {self.weight_per_length:g} N/m must be less than "
                                 f"mass_per_length*gravity = {self.mass_per_length * self.gravity:g} N/m")
        if self.cage_weight + self.rov_weight <= 0.0:
            raise ParameterError("cage.weight", "cage + ROV in-water weight must be > 0 for the tether to "
                                 "hang taut")
        for name, dm in (("wake.added_mass_down", self.wake_added_mass_down),
                         ("wake.added_mass_up", self.wake_added_mass_up)):
            if self.cage_mass + self.rov_mass + dm <= 0.0:
                raise ParameterError(name, f"leaves a cage mass <= 0 ({self.cage_mass + self.rov_mass + dm:g} kg)")
