"""Contact FMU (FMI 3.0 Model Exchange): wheel and rail motion -> dynamic contact forces.

Wraps components.contact.dynamics (Eq 5.43: FASTSIM with falling friction, linearised Hertz
spring). Inputs: wheel and rail velocities and normal displacements at the contact; outputs: the
dynamic forces on the rail (the wheel receives minus these), the total creepages and normal load.
No states: every output depends directly on the inputs.
"""

import numpy as np
from squeal_fmu_common import (
    STRUCTURE_OUTPUTS,
    Boolean,
    FastScalarIO,
    Float64,
    Fmi3Causality,
    Fmi3SlaveBase,
    Fmi3Variability,
    Int32,
    ModelExchange,
    parameter,
    register_units,
    scalar_input,
    scalar_output,
)

FLOAT_PARAMETERS = (
    ("steady_creepage_longitudinal", "1", "gamma10, rail minus wheel", 0.0),
    ("steady_creepage_lateral", "1", "gamma20, rail minus wheel", 0.0),
    ("steady_creepage_spin", "1/m", "gamma60, rail minus wheel", 0.0),
    ("steady_normal_load", "N", "steady normal load N0", 62000.0),
    ("rolling_speed", "m/s", "rolling speed V0", 10.0),
    ("hertz_stiffness", "N/m", "linearised contact stiffness k_H", 1.5e9),
    ("semi_axis_a", "m", "contact semi-axis along the rolling direction at N0", 0.005),
    ("semi_axis_b", "m", "lateral contact semi-axis at N0", 0.005),
    ("mu0", "1", "Coulomb friction coefficient", 0.3),
    ("falling_ratio", "1", "lambda of Eq 2.29", 0.0),
    ("saturation_coefficient", "1", "kappa of Eq 2.28", 0.005),
    ("shear_modulus", "Pa", "shear modulus G", 7.9e10),
    ("poisson_ratio", "1", "Poisson's ratio", 0.27),
)
INT_PARAMETERS = (
    ("friction_variant", "0 weighting of the resultant, 1 local coefficient inside FASTSIM, 2 none", 0),
    ("fastsim_nx", "FASTSIM elements per strip", 30),
    ("fastsim_ny", "FASTSIM strips", 20),
    ("traction_bound", "0 parabolic (Kalker), 1 elliptic (Hertz)", 0),
    ("creep_model", "0 FASTSIM, 1 Shen-Hedrick-Elkins", 0),
    ("slip_rule", "0 bound scaling (Eqs C.14-C.15), 1 directional", 0),
)
BOOL_PARAMETERS = (
    ("ellipse_follows_load", "true: semi-axes scale as N^(1/3) with the load", True),
    ("spin_in_resultant", "true: the falling weighting includes sqrt(ab) gamma6", False),
)
OUTPUTS = (("force_longitudinal", "N", "dynamic longitudinal contact force on the rail"),
           ("force_lateral", "N", "dynamic lateral contact force on the rail"),
           ("force_normal", "N", "dynamic normal contact force on the rail"),
           ("moment_spin", "N.m", "dynamic spin moment on the rail"),
           ("creepage_longitudinal", "1", "total longitudinal creepage"),
           ("creepage_lateral", "1", "total lateral creepage"),
           ("creepage_spin", "1/m", "total spin creepage"),
           ("normal_load", "N", "total normal load"))


class SquealContact(FastScalarIO, Fmi3SlaveBase, ModelExchange):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "Curve-squeal wheel/rail contact: FASTSIM with falling friction and Hertz spring"
        self.time = 0.0
        register_units(self)
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous))
        for name, unit, desc, default in FLOAT_PARAMETERS:
            setattr(self, name, default)
            parameter(self, name, unit, desc)
        for name, desc, default in INT_PARAMETERS:
            setattr(self, name, default)
            parameter(self, name, None, desc, kind=Int32)
        for name, desc, default in BOOL_PARAMETERS:
            setattr(self, name, default)
            parameter(self, name, None, desc, kind=Boolean)
        self._u = np.zeros(10)
        self._y = np.zeros(8)
        self._y_valid = False
        self._in_index, self._out_index = {}, {}
        k = 0
        for b in ("wheel", "rail"):
            for n, unit, desc in STRUCTURE_OUTPUTS:
                scalar_input(self, f"{b}_{n}", unit, f"{b}: {desc.replace('this body', 'the ' + b)}",
                             getter=(lambda k=k: float(self._u[k])), setter=(lambda v, k=k: self._set_u(k, v)))
                self._in_index[len(self.vars) - 1] = k
                k += 1
        for k, (name, unit, desc) in enumerate(OUTPUTS):
            scalar_output(self, name, unit, desc, getter=(lambda k=k: float(self._outputs()[k])))
            self._out_index[len(self.vars) - 1] = k
        self._rebuild()

    def _rebuild(self):
        from components.contact import ContactModel, FallingFriction
        from components.contact.dynamics import ContactDynamics

        variants = ("weighting", "local", "none")
        friction = FallingFriction(self.mu0, self.falling_ratio, self.saturation_coefficient,
                                   variants[int(self.friction_variant)], bool(self.spin_in_resultant))
        model = ContactModel((self.semi_axis_a, self.semi_axis_b), self.steady_normal_load, friction,
                             shear_modulus=self.shear_modulus, poisson=self.poisson_ratio, nx=int(self.fastsim_nx),
                             ny=int(self.fastsim_ny), bound=("parabolic", "elliptic")[int(self.traction_bound)],
                             slip_rule=("bound_scaling", "directional")[int(self.slip_rule)],
                             creep_model=("fastsim", "shen_hedrick_elkins")[int(self.creep_model)],
                             ellipse_scaling="hertz" if self.ellipse_follows_load else "fixed")
        self.dynamics = ContactDynamics(model, (self.steady_creepage_longitudinal, self.steady_creepage_lateral,
                                                self.steady_creepage_spin), self.rolling_speed, self.hertz_stiffness)
        self.p = self.dynamics.parameters()
        self._y_valid = False

    def exit_initialization_mode(self):
        self._rebuild()

    def _set_u(self, k, v):
        self._u[k] = v
        self._y_valid = False

    def _inputs_changed(self):
        self._y_valid = False

    def _outputs(self):
        if not self._y_valid:
            from components.contact.dynamics import contact_outputs_kernel

            contact_outputs_kernel(self._u, self.p, self._y)
            self._y_valid = True
        return self._y

    def get_continuous_state_derivatives(self):
        return []

    def set_continuous_states(self, values):
        pass

    def get_continuous_states(self):
        return []

    def get_number_of_continuous_states(self):
        return 0
