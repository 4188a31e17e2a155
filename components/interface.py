"""The block contract: the signals of the wheel, rail and contact blocks, their units, which outputs
depend directly on which inputs, and the contact's parameters (docs/fmu-interface.md).

One definition for every user: the master's native blocks (cosim/master/blocks.py), the FMU scripts
(fmus/*.py, which bundle this package), the FMU builder's model-structure dependencies
(fmus/builder.py) and the FMU conformance check (cosim/tools/fmu_check.py). Signs and frames are
those of docs/conventions.md: contact forces positive on the rail, axis 3 into the rail.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["BODIES", "CONTACT_BOOL_PARAMETERS", "CONTACT_DEPENDENCIES", "CONTACT_FLOAT_PARAMETERS",
           "CONTACT_INPUTS", "CONTACT_INT_PARAMETERS", "CONTACT_OUTPUTS", "STRUCTURE_INPUTS", "STRUCTURE_OUTPUTS",
           "Signal", "contact_block_name", "contact_feedthrough", "names", "patch_suffix", "structure_signal_names",
           "units"]


class Signal(NamedTuple):
    name: str
    unit: str
    description: str


#: a structure (wheel or rail) at the contact: forces in, velocities and the normal displacement out
STRUCTURE_INPUTS = (Signal("force_longitudinal", "N", "longitudinal force acting on this body at the contact"),
                    Signal("force_lateral", "N", "lateral force acting on this body at the contact"),
                    Signal("force_normal", "N", "normal force acting on this body at the contact (axis 3 into the "
                                                "rail)"),
                    Signal("moment_spin", "N.m", "spin moment acting on this body about the contact normal"))
STRUCTURE_OUTPUTS = (Signal("velocity_longitudinal", "m/s", "longitudinal velocity of this body at the contact"),
                     Signal("velocity_lateral", "m/s", "lateral velocity of this body at the contact"),
                     Signal("velocity_normal", "m/s", "normal velocity of this body at the contact (axis 3)"),
                     Signal("angular_velocity_spin", "rad/s", "angular velocity about the contact normal"),
                     Signal("displacement_normal", "m", "normal displacement of this body at the contact (axis 3)"))
#: a structure's outputs depend on its states only (no feedthrough); its derivatives on states and inputs

BODIES = ("wheel", "rail")
#: the contact: the motion of both bodies in, the dynamic forces on the rail and the totals out
CONTACT_INPUTS = tuple(Signal(f"{body}_{s.name}", s.unit,
                              f"{body}: {s.description.replace('this body', 'the ' + body)}")
                       for body in BODIES for s in STRUCTURE_OUTPUTS)
CONTACT_OUTPUTS = (Signal("force_longitudinal", "N", "dynamic longitudinal contact force on the rail"),
                   Signal("force_lateral", "N", "dynamic lateral contact force on the rail"),
                   Signal("force_normal", "N", "dynamic normal contact force on the rail"),
                   Signal("moment_spin", "N.m", "dynamic spin moment on the rail"),
                   Signal("creepage_longitudinal", "1", "total longitudinal creepage"),
                   Signal("creepage_lateral", "1", "total lateral creepage"),
                   Signal("creepage_spin", "1/m", "total spin creepage"),
                   Signal("normal_load", "N", "total normal load"))
#: which inputs each contact output depends on directly (the contact has no states): the forces on all,
#: the creepages on the two bodies' velocities in their direction (Eq 5.35), the load on the
#: normal displacements (Eq 5.41)
CONTACT_DEPENDENCIES = {
    **{o.name: tuple(i.name for i in CONTACT_INPUTS) for o in CONTACT_OUTPUTS[:4]},
    "creepage_longitudinal": ("wheel_velocity_longitudinal", "rail_velocity_longitudinal"),
    "creepage_lateral": ("wheel_velocity_lateral", "rail_velocity_lateral"),
    "creepage_spin": ("wheel_angular_velocity_spin", "rail_angular_velocity_spin"),
    "normal_load": ("wheel_displacement_normal", "rail_displacement_normal"),
}

#: the contact's parameters: (name, unit, description, default)
CONTACT_FLOAT_PARAMETERS = (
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
    ("kalker_c11", "1", "Kalker's C11 instead of his table (0: the table for the ellipse and nu)", 0.0),
    ("kalker_c22", "1", "Kalker's C22 instead of his table (0: the table)", 0.0),
    ("kalker_c23", "1", "Kalker's C23 instead of his table (0: the table)", 0.0),
    ("kalker_c33", "1", "Kalker's C33 instead of his table (0: the table)", 0.0),
)
#: (name, description, default); the codes index components.contact.friction.VARIANTS, CREEP_MODELS and
#: components.contact.fastsim.BOUNDS, SLIP_RULES
CONTACT_INT_PARAMETERS = (
    ("friction_variant", "0 weighting of the resultant, 1 local coefficient inside FASTSIM, 2 none", 0),
    ("fastsim_nx", "FASTSIM elements per strip", 30),
    ("fastsim_ny", "FASTSIM strips", 20),
    ("traction_bound", "0 parabolic (Kalker), 1 elliptic (Hertz)", 0),
    ("creep_model", "0 FASTSIM, 1 Shen-Hedrick-Elkins", 0),
    ("slip_rule", "0 bound scaling (Eqs C.14-C.15), 1 directional", 0),
)
CONTACT_BOOL_PARAMETERS = (
    ("ellipse_follows_load", "true: semi-axes scale as N^(1/3) with the load", True),
    ("spin_in_resultant", "true: the falling weighting includes sqrt(ab) gamma6", False),
)


def names(signals) -> tuple:
    return tuple(s.name for s in signals)


def units(signals) -> dict:
    return {s.name: s.unit for s in signals}


def patch_suffix(patch: int) -> str:
    """The suffix of patch ``patch``'s signals and contact block in a loop of several contact patches (two-point
    contact: tread and flange): "" for the main patch (0), so that a one-patch loop has the names above, and
    "_patch2", "_patch3", ... for the others."""
    if patch < 0:
        raise ValueError(f"a patch index is 0 or more (got {patch})")
    return "" if patch == 0 else f"_patch{patch + 1}"


def contact_block_name(patch: int) -> str:
    """The contact block of patch ``patch``: "contact", "contact_patch2", ..."""
    return "contact" + patch_suffix(patch)


def structure_signal_names(signals, n_patches: int) -> tuple:
    """A structure's inputs or outputs at ``n_patches`` contact points, point by point: the names of
    ``signals`` with each patch's suffix (a wheel or rail touched at the tread and the flange has the forces
    and the motion of both points)."""
    return tuple(s.name + patch_suffix(k) for k in range(n_patches) for s in signals)


def contact_feedthrough() -> np.ndarray:
    """(n_outputs, n_inputs) bool of the contact: CONTACT_DEPENDENCIES as a matrix."""
    inputs = names(CONTACT_INPUTS)
    ft = np.zeros((len(CONTACT_OUTPUTS), len(inputs)), dtype=bool)
    for k, o in enumerate(CONTACT_OUTPUTS):
        for d in CONTACT_DEPENDENCIES[o.name]:
            ft[k, inputs.index(d)] = True
    return ft
