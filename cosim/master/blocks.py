"""Blocks of the co-simulation: named inputs, outputs and states (after python-control's
``InputOutputSystem``). A block is either native (in-process, on a component) or an FMU
(:mod:`cosim.master.fmu_block`). Every block offers the same calls, in the order a Model-Exchange
master makes them: ``set_time``, ``set_states``, ``set_inputs``, ``outputs``, ``derivatives``.
"""

from __future__ import annotations

import numpy as np

from components import interface
from components.contact.dynamics import ContactDynamics, contact_outputs_kernel
from components.interface import names, patch_suffix, structure_signal_names, units
from components.structures.modal import StateSpace

# the block contract (components/interface.py) as the master uses it: names and units per block
STRUCTURE_INPUTS = names(interface.STRUCTURE_INPUTS)
STRUCTURE_OUTPUTS = names(interface.STRUCTURE_OUTPUTS)
STRUCTURE_UNITS = {**units(interface.STRUCTURE_INPUTS), **units(interface.STRUCTURE_OUTPUTS)}
CONTACT_INPUTS = names(interface.CONTACT_INPUTS)
CONTACT_OUTPUTS = names(interface.CONTACT_OUTPUTS)
CONTACT_UNITS = {**units(interface.CONTACT_INPUTS), **units(interface.CONTACT_OUTPUTS)}


class Block:
    """Base class: subclasses set the names and implement the calls."""

    name: str
    input_names: tuple = ()
    output_names: tuple = ()
    state_names: tuple = ()
    units: dict = {}
    kind = "native"

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def feedthrough(self) -> np.ndarray:
        """(n_outputs, n_inputs) bool: which outputs depend directly on which inputs."""
        return np.zeros((len(self.output_names), len(self.input_names)), dtype=bool)

    def initial_states(self) -> np.ndarray:
        return np.zeros(self.n_states)

    def set_time(self, t: float) -> None:
        pass

    def set_states(self, x: np.ndarray) -> None:
        pass

    def set_inputs(self, u: np.ndarray) -> None:
        pass

    def outputs(self) -> np.ndarray:
        raise NotImplementedError

    def derivatives(self) -> np.ndarray:
        return np.zeros(0)

    def terminate(self) -> None:
        pass

    def si_transform(self, name: str) -> tuple[float, float]:
        """(factor, offset) with value_SI = factor * value + offset for a signal: (1, 0) for our blocks,
        which work in SI; a third-party FMU converts its declared units (FmuBlock)."""
        return 1.0, 0.0

    def describe(self) -> str:
        return f"{self.name} ({self.kind})"


class StructureBlock(Block):
    """A wheel or a rail as its state-space model at its contact points (native): one point (the standard
    loop), or N points of a multi-point structure (components/structures/multipoint.py), whose c_displacement
    has a row per point. Inputs and outputs go point by point, each point's with its patch suffix
    (components/interface.py: structure_signal_names)."""

    units = STRUCTURE_UNITS

    def __init__(self, name: str, ss: StateSpace, description: str = ""):
        self.name = name
        self.ss = ss
        self.description = description
        self.state_names = tuple(f"x[{i}]" for i in range(ss.n_states))
        cd = np.atleast_2d(ss.c_displacement)
        self.n_points = cd.shape[0]
        if ss.c.shape[0] != 4 * self.n_points or ss.b.shape[1] != 4 * self.n_points:
            raise ValueError(f"{name}: a state space at {self.n_points} points needs {4 * self.n_points} inputs and "
                             f"velocity outputs (got {ss.b.shape[1]} and {ss.c.shape[0]})")
        self.input_names = structure_signal_names(interface.STRUCTURE_INPUTS, self.n_points)
        self.output_names = structure_signal_names(interface.STRUCTURE_OUTPUTS, self.n_points)
        self.units = {n + patch_suffix(k): u for k in range(self.n_points) for n, u in STRUCTURE_UNITS.items()}
        # each point's four velocities and its normal displacement
        self._c = np.vstack([np.vstack([ss.c[4 * k:4 * k + 4], cd[k:k + 1]]) for k in range(self.n_points)])
        self._x = np.zeros(ss.n_states)
        self._u = np.zeros(4 * self.n_points)

    @property
    def output_matrix(self) -> np.ndarray:
        """(5N, states): the outputs in the order of output_names."""
        return self._c

    def set_states(self, x):
        self._x = x

    def set_inputs(self, u):
        self._u = u

    def outputs(self):
        return self._c @ self._x

    def derivatives(self):
        return self.ss.a @ self._x + self.ss.b @ self._u


class ContactBlock(Block):
    """The contact (friction, normal spring) as a native block: all outputs depend on inputs."""

    input_names = CONTACT_INPUTS
    output_names = CONTACT_OUTPUTS
    units = CONTACT_UNITS

    def __init__(self, name: str, dynamics: ContactDynamics):
        self.name = name
        self.dynamics = dynamics
        self.p = dynamics.parameters()
        self._u = np.zeros(10)

    def feedthrough(self):
        return interface.contact_feedthrough()

    def set_inputs(self, u):
        self._u = u

    def outputs(self):
        y = np.empty(8)
        contact_outputs_kernel(np.ascontiguousarray(self._u, dtype=float), self.p, y)
        return y


__all__ = ["STRUCTURE_INPUTS", "STRUCTURE_OUTPUTS", "STRUCTURE_UNITS", "CONTACT_INPUTS", "CONTACT_OUTPUTS",
           "CONTACT_UNITS", "Block", "StructureBlock", "ContactBlock"]
