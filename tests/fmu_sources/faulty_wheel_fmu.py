"""A single-mode wheel FMU with the wheel interface that fails on purpose after ``fault_time``
(for the fault-handling tests): ``fault_mode`` 1 returns NaN outputs, 2 raises (pythonfmu3 then
reports a fatal error for the call). Self-contained: no components import."""

import math

from pythonfmu3 import (
    Dimension,
    Float64,
    Fmi3Causality,
    Fmi3Initial,
    Fmi3SlaveBase,
    Fmi3Variability,
    Int32,
    ModelExchange,
)


class FaultyWheel(Fmi3SlaveBase, ModelExchange):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time = 0.0
        self.fault_mode = 0
        self.fault_time = 0.005
        self.mass = 298.3
        self.frequency = 90.2
        self.zeta = 0.01
        self.x = [0.0, 0.0]
        self.inp = [0.0, 0.0, 0.0, 0.0]
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous))
        self.register_variable(Int32("fault_mode", causality=Fmi3Causality.parameter,
                                     variability=Fmi3Variability.fixed, initial=Fmi3Initial.exact))
        self.register_variable(Float64("fault_time", causality=Fmi3Causality.parameter,
                                       variability=Fmi3Variability.fixed, initial=Fmi3Initial.exact))
        for k, n in enumerate(("force_longitudinal", "force_lateral", "force_normal", "moment_spin")):
            self.register_variable(Float64(n, causality=Fmi3Causality.input, variability=Fmi3Variability.continuous,
                                           start=0.0, getter=(lambda k=k: self.inp[k]),
                                           setter=(lambda v, k=k: self.inp.__setitem__(k, v))))
        for k, n in enumerate(("velocity_longitudinal", "velocity_lateral", "velocity_normal",
                               "angular_velocity_spin", "displacement_normal")):
            self.register_variable(Float64(n, causality=Fmi3Causality.output, variability=Fmi3Variability.continuous,
                                           initial=Fmi3Initial.calculated, getter=(lambda k=k: self._out(k))))
        self.register_variable(Float64("x", causality=Fmi3Causality.local, variability=Fmi3Variability.continuous,
                                       initial=Fmi3Initial.exact, start=[0.0, 0.0], dimensions=[Dimension(start="2")],
                                       getter=lambda: list(self.x), setter=self._set_x))
        self.register_variable(Float64("der(x)", causality=Fmi3Causality.local,
                                       variability=Fmi3Variability.continuous, initial=Fmi3Initial.calculated,
                                       derivative=[len(self.vars) - 1], dimensions=[Dimension(start="2")],
                                       getter=self.get_continuous_state_derivatives))

    def _set_x(self, v):
        self.x = list(v)

    def _check(self):
        if self.fault_mode == 2 and self.time > self.fault_time:
            raise RuntimeError("deliberate fault")

    def _out(self, k):
        self._check()
        if self.fault_mode == 1 and self.time > self.fault_time:
            return float("nan")
        phi = 1.0 / math.sqrt(self.mass)
        return phi * self.x[0] if k == 1 else 0.0

    def set_continuous_states(self, values):
        self.x = list(values)

    def get_continuous_states(self):
        return list(self.x)

    def get_number_of_continuous_states(self):
        return 2

    def get_continuous_state_derivatives(self):
        self._check()
        w = 2 * math.pi * self.frequency
        phi = 1.0 / math.sqrt(self.mass)
        return [-2 * self.zeta * w * self.x[0] - w * w * self.x[1] + phi * self.inp[1], self.x[0]]
