"""The standard wheel/rail/contact topology of Figure 5-5, as connections by name.

    wheel.velocity_*, wheel.displacement_normal -> contact.wheel_*        (gain 1)
    rail.velocity_*,  rail.displacement_normal  -> contact.rail_*         (gain 1)
    contact.force_*, contact.moment_spin        -> rail.force_*, ...      (gain +1: forces on the rail)
    contact.force_*, contact.moment_spin        -> wheel.force_*, ...     (gain -1: the wheel gets -f)
A rigid rail has no block: the contact's rail inputs are fixed at 0.

With ``contact.second_patch`` (two-point contact: tread and flange) the wheel and the rail are one body each,
touched at two points (components/structures/multipoint.py: their point and cross mobilities, Eq 5.26), and
each patch has its own contact block: patch 2's signals carry the suffix ``_patch2`` on the wheel and the rail
and its block is ``contact_patch2`` (components/interface.py), connected as above point by point. The wheel
and the rail are then native blocks (an FMU of ours has one contact point); the contact blocks may be FMUs,
one instance per patch with its own parameters.
"""

from __future__ import annotations

from components.contact.dynamics import ContactDynamics
from components.contact.fastsim import BOUNDS, SLIP_RULES
from components.contact.friction import CREEP_MODELS, VARIANTS
from components.interface import contact_block_name, patch_suffix
from components.structures.multipoint import MultiPointModal, MultiPointRail
from cosim.master.blocks import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS, ContactBlock, StructureBlock
from cosim.master.system import Connection, InterconnectedSystem


def standard_connections(has_rail: bool, names=("wheel", "rail", "contact"), n_patches: int = 1) -> tuple[list, dict]:
    """The connections of the loop (module docstring) and the inputs fixed at 0 (a rigid rail's); with
    ``n_patches`` contacts, patch k's between the wheel's and rail's signals of suffix patch_suffix(k) and the
    contact block contact_block_name(k)."""
    wheel, rail, contact = names
    conns = []
    fixed = {}
    for k in range(n_patches):
        sfx = patch_suffix(k)
        cb = contact + sfx
        for sig in STRUCTURE_OUTPUTS:
            conns.append(Connection(f"{wheel}.{sig}{sfx}", f"{cb}.wheel_{sig}"))
            if has_rail:
                conns.append(Connection(f"{rail}.{sig}{sfx}", f"{cb}.rail_{sig}"))
            else:
                fixed[f"{cb}.rail_{sig}"] = 0.0
        for sig in STRUCTURE_INPUTS:
            if has_rail:
                conns.append(Connection(f"{cb}.{sig}", f"{rail}.{sig}{sfx}", gain=1.0))
            conns.append(Connection(f"{cb}.{sig}", f"{wheel}.{sig}{sfx}", gain=-1.0))
    return conns, fixed


def contact_dynamics(scenario, patch: int = 0) -> ContactDynamics:
    """The contact of patch ``patch`` (0: the main one) as the contact block's dynamics."""
    return ContactDynamics(scenario.contact_model(patch), scenario.steady_creepages(patch),
                           scenario.contact.rolling_speed_m_s, scenario.hertz_stiffness(patch))


def native_system(scenario) -> InterconnectedSystem:
    return loop_system(scenario, dict.fromkeys(("wheel", "rail", "contact"), "native"), {})


def wheel_fmu_parameters(scenario) -> dict:
    w = scenario.wheel
    pos = w.contact_position_m
    return {"lateral_offset": pos.lateral, "vertical_offset": pos.vertical,
            "contact_angle": scenario.contact.contact_angle_deg, "left_hand_wheel": w.side == "left",
            "damping_factor": w.damping_factor, "damping_cap": w.damping_cap or 0.0,
            "damping_all_modes": w.damping_applies_to == "all",
            "flexible_modeshape_factor": w.flexible_modeshape_factor}


def rail_fmu_parameters(scenario) -> dict:
    r = scenario.rail
    pos = r.contact_position_m
    return {"lateral_offset": pos.lateral, "vertical_offset": pos.vertical,
            "contact_angle": scenario.contact.contact_angle_deg}


def contact_fmu_parameters(scenario, patch: int = 0) -> dict:
    """The contact FMU's parameters for patch ``patch`` (0: the main one)."""
    m = scenario.contact_model(patch)
    g = scenario.steady_creepages(patch)
    c = scenario.contact
    cc = c.creep_coefficients                     # 0: Kalker's table for the ellipse (the FMU's default)
    kalker = (cc.C11, cc.C22, cc.C23, cc.C33 or 0.0) if cc is not None else (0.0, 0.0, 0.0, 0.0)
    return {**dict(zip(("kalker_c11", "kalker_c22", "kalker_c23", "kalker_c33"), kalker, strict=True)),
            "steady_creepage_longitudinal": g[0], "steady_creepage_lateral": g[1], "steady_creepage_spin": g[2],
            "steady_normal_load": m.nominal_normal_load, "rolling_speed": c.rolling_speed_m_s,
            "hertz_stiffness": scenario.hertz_stiffness(patch), "semi_axis_a": m.semi_axes[0],
            "semi_axis_b": m.semi_axes[1],
            "mu0": m.friction.mu0, "falling_ratio": m.friction.falling_ratio,
            "saturation_coefficient": m.friction.saturation_coefficient, "shear_modulus": m.shear_modulus,
            "poisson_ratio": m.poisson, "friction_variant": VARIANTS.index(m.friction.variant), "fastsim_nx": m.nx,
            "fastsim_ny": m.ny, "traction_bound": BOUNDS[m.bound], "creep_model": CREEP_MODELS.index(m.creep_model),
            "slip_rule": SLIP_RULES[m.slip_rule], "ellipse_follows_load": m.ellipse_scaling == "hertz",
            "spin_in_resultant": m.friction.spin_in_resultant}


def convert_units(conns: list, blocks: dict) -> list:
    """Put unit conversions on the connections (libcosim-style linear transformations): a block
    whose signals carry other units (a third-party FMU) gets SI values converted on the way in and
    gives SI values converted on the way out."""
    out = []
    for c in conns:
        g, o = c.gain, c.offset
        sb, sname = c.source.split(".", 1)
        tb, tname = c.target.split(".", 1)
        f, off = blocks[sb].si_transform(sname)              # source SI = f y + off
        g, o = g * f, g * off + o
        f, off = blocks[tb].si_transform(tname)              # target value = (SI - off) / f
        g, o = g / f, (o - off) / f
        out.append(Connection(c.source, c.target, g, o))
    return out


def fmu_system(scenario, fmu_paths: dict) -> InterconnectedSystem:
    """The loop with FMU blocks: ``fmu_paths`` {role: path} for wheel, rail (if any), contact."""
    return loop_system(scenario, dict.fromkeys(("wheel", "rail", "contact"), "fmu"), fmu_paths)


def has_rail_block(scenario) -> bool:
    """The loop has a rail block (a definition or a rail FMU); without one the rail is rigid."""
    return scenario.rail.definition is not None or scenario.rail.fmu is not None


def loop_system(scenario, kinds: dict, fmu_paths: dict) -> InterconnectedSystem:
    """The standard loop with each block an FMU or native, as ``kinds`` {role: "fmu" | "native"}
    says; ``fmu_paths`` {role: path} for the FMU blocks.

    A wheel or rail FMU named by the scenario (third-party) gets its own parameters and the mapping
    from the roles of docs/fmu-interface.md to its variable names (``fmu_variables``); unit
    conversions sit on the connections. A native block and an FMU block of the same component give
    the same signals to round-off (tests/test_fmus.py)."""
    def fmu(role, params, name=None):
        from cosim.master.fmu_block import FmuBlock

        d = getattr(scenario, role) if role in ("wheel", "rail") else None     # the contact is always ours
        if d is not None and d.fmu is not None:
            return FmuBlock(role, fmu_paths[role], dict(d.fmu_parameters), names=dict(d.fmu_variables))
        return FmuBlock(name or role, fmu_paths[role], params)

    has_rail = has_rail_block(scenario)
    n = len(scenario.patches())
    if n > 1:
        fmus = [r for r in ("wheel", "rail") if kinds[r] == "fmu" and (r == "wheel" or has_rail)]
        if fmus:
            raise scenario.input_error(("time_domain", "blocks"), f"a second contact patch needs native "
                                       f"{' and '.join(fmus)} blocks: an FMU of ours has one contact point (set "
                                       "time_domain.blocks: native, or {wheel: native, rail: native, contact: fmu})")
    if kinds["wheel"] == "fmu":
        blocks = [fmu("wheel", wheel_fmu_parameters(scenario))]
    elif n == 1:
        wheel = scenario.wheel_structure()
        blocks = [StructureBlock("wheel", wheel.state_space(), description=wheel.name)]
    else:
        wheel = MultiPointModal(tuple(scenario.wheel_structure(k) for k in range(n)))
        blocks = [StructureBlock("wheel", wheel.state_space(), description=f"{wheel.main.name} at {n} points")]
    if has_rail:
        if kinds["rail"] == "fmu":
            blocks.append(fmu("rail", rail_fmu_parameters(scenario)))
        elif n == 1:
            rail = scenario.rail_structure()
            blocks.append(StructureBlock("rail", rail.state_space(), description=getattr(rail, "name", "rail")))
        else:
            rail = MultiPointRail(tuple(scenario.rail_structure(k) for k in range(n)))
            blocks.append(StructureBlock("rail", rail.state_space(),
                                         description=f"{getattr(rail.main, 'name', 'rail')} at {n} points"))
    for k in range(n):
        if kinds["contact"] == "fmu":
            blocks.append(fmu("contact", contact_fmu_parameters(scenario, k), contact_block_name(k)))
        else:
            blocks.append(ContactBlock(contact_block_name(k), contact_dynamics(scenario, k)))
    conns, fixed = standard_connections(has_rail, n_patches=n)
    conns = convert_units(conns, {b.name: b for b in blocks})
    return InterconnectedSystem(blocks, conns, fixed, name=scenario.title)


__all__ = ["standard_connections", "contact_dynamics", "native_system", "wheel_fmu_parameters",
           "rail_fmu_parameters", "contact_fmu_parameters", "convert_units", "fmu_system", "has_rail_block",
           "loop_system"]
