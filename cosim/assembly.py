"""The standard wheel/rail/contact topology of Figure 5-5, as connections by name.

    wheel.velocity_*, wheel.displacement_normal -> contact.wheel_*        (gain 1)
    rail.velocity_*,  rail.displacement_normal  -> contact.rail_*         (gain 1)
    contact.force_*, contact.moment_spin        -> rail.force_*, ...      (gain +1: forces on the rail)
    contact.force_*, contact.moment_spin        -> wheel.force_*, ...     (gain -1: the wheel gets -f)
A rigid rail has no block: the contact's rail inputs are fixed at 0.
"""

from __future__ import annotations

from components.contact.dynamics import ContactDynamics

from .blocks import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS, ContactBlock, StructureBlock
from .system import Connection, InterconnectedSystem


def standard_connections(has_rail: bool, names=("wheel", "rail", "contact")) -> tuple[list, dict]:
    wheel, rail, contact = names
    conns = []
    fixed = {}
    for sig in STRUCTURE_OUTPUTS:
        conns.append(Connection(f"{wheel}.{sig}", f"{contact}.wheel_{sig}"))
        if has_rail:
            conns.append(Connection(f"{rail}.{sig}", f"{contact}.rail_{sig}"))
        else:
            fixed[f"{contact}.rail_{sig}"] = 0.0
    for sig in STRUCTURE_INPUTS:
        if has_rail:
            conns.append(Connection(f"{contact}.{sig}", f"{rail}.{sig}", gain=1.0))
        conns.append(Connection(f"{contact}.{sig}", f"{wheel}.{sig}", gain=-1.0))
    return conns, fixed


def contact_dynamics(scenario) -> ContactDynamics:
    return ContactDynamics(scenario.contact_model(), scenario.steady_creepages(),
                           scenario.data["contact"]["rolling_speed_m_s"], scenario.hertz_stiffness())


def native_system(scenario) -> InterconnectedSystem:
    wheel = scenario.wheel()
    rail = scenario.rail()
    blocks = [StructureBlock("wheel", wheel.state_space(), description=wheel.name)]
    if rail is not None:
        blocks.append(StructureBlock("rail", rail.state_space(), description=getattr(rail, "name", "rail")))
    blocks.append(ContactBlock("contact", contact_dynamics(scenario)))
    conns, fixed = standard_connections(rail is not None)
    return InterconnectedSystem(blocks, conns, fixed, name=scenario.title)
