"""Contact FMU (FMI 3.0 Model Exchange): wheel and rail motion -> dynamic contact forces.

Wraps components.contact.dynamics (Eq 5.43: FASTSIM with falling friction, linearised Hertz
spring). Inputs: wheel and rail velocities and normal displacements at the contact; outputs: the
dynamic forces on the rail (the wheel receives minus these), the total creepages and normal load.
No states: every output depends directly on the inputs.
"""

import numpy as np
from squeal_fmu_common import (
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

from components import interface

FLOAT_PARAMETERS = interface.CONTACT_FLOAT_PARAMETERS
INT_PARAMETERS = interface.CONTACT_INT_PARAMETERS
BOOL_PARAMETERS = interface.CONTACT_BOOL_PARAMETERS
INPUTS, OUTPUTS = interface.CONTACT_INPUTS, interface.CONTACT_OUTPUTS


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
        for k, (name, unit, desc) in enumerate(INPUTS):
            scalar_input(self, name, unit, desc, getter=(lambda k=k: float(self._u[k])),
                         setter=(lambda v, k=k: self._set_u(k, v)))
            self._in_index[len(self.vars) - 1] = k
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
                             ellipse_scaling="hertz" if self.ellipse_follows_load else "fixed",
                             creep_coefficients_override=self._creep_coefficients())
        self.dynamics = ContactDynamics(model, (self.steady_creepage_longitudinal, self.steady_creepage_lateral,
                                                self.steady_creepage_spin), self.rolling_speed, self.hertz_stiffness)
        self.p = self.dynamics.parameters()
        self._y_valid = False

    def _creep_coefficients(self):
        """(C11, C22, C23[, C33]) given as parameters, or None (0: Kalker's table)."""
        c = (self.kalker_c11, self.kalker_c22, self.kalker_c23)
        if not any(c):
            return None
        return c + ((self.kalker_c33,) if self.kalker_c33 else ())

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
