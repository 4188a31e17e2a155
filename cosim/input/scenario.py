"""Scenarios: YAML files that describe one wheel/rail contact case (docs/scenarios.md).

``Scenario.load(path, overrides={"contact.friction.mu0": 0.4})`` reads, applies overrides and
validates; errors name the file, the line and the field and exit the command with status 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from components.contact import ContactModel, FallingFriction
from components.contact.hertz import hertz_stiffness_from_ellipse
from components.curving.vehicle import CONTACTS
from components.io.errors import InputError, short_repr
from components.io.schema import Field, ListOf, Section, record_class, typed, validate
from components.io.yamlio import YamlDocument, read_yaml, read_yaml_text, safe_dump_text
from components.structures.modal import ModalStructure
from components.structures.wheel import prepare_wheel
from cosim.input.blocks import BLOCK_KINDS, BLOCK_ROLES, block_kinds, describe_blocks
from cosim.input.overrides import apply_overrides, definition_structure, file_path, given_at, read_definitions

POSITION = Section({
    "lateral": Field("float", default=0.0, minimum=-0.2, maximum=0.2, unit="m",
                     doc="lateral offset ly of the contact from the nominal point"),
    "vertical": Field("float", default=0.0, minimum=-0.2, maximum=0.2, unit="m",
                      doc="vertical offset lz of the contact from the nominal point"),
}, doc="contact position relative to the body's nominal contact point")

NORMAL_LOAD = Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=1e6, unit="N",
                    doc="steady normal load N0 (at most 1 MN: a wheel carries about 100 kN)")
SEMI_AXES = Section({
    "a": Field("float", required=True, minimum=1e-5, maximum=0.1, unit="m",
               doc="along the rolling direction (10 um to 0.1 m)"),
    "b": Field("float", required=True, minimum=1e-5, maximum=0.1, unit="m",
               doc="lateral (10 um to 0.1 m)"),
}, required=True, doc="contact ellipse at N0")
HERTZ_STIFFNESS = Field("float", nullable=True, minimum=1e3, maximum=1e12, unit="N/m",
                        doc="linearised contact stiffness k_H (1e3 to 1e12 N/m; steel wheels about 1e9); null = from "
                            "the ellipse (Hertz)")
CONTACT_ANGLE = Field("float", default=0.0, minimum=-90, maximum=90, exclusive_minimum=True, exclusive_maximum=True,
                      unit="deg", doc="rotation of the contact plane about the rolling direction")
CREEPAGES = Section({
    "longitudinal": Field("float", default=0.0, minimum=-1, maximum=1, doc="gamma10 (rail - wheel)"),
    "lateral": Field("float", default=0.0, minimum=-1, maximum=1, doc="gamma20 (rail - wheel)"),
    "spin_per_m": Field("float", default=0.0, minimum=-100, maximum=100, unit="1/m", doc="gamma60"),
}, doc="steady creepages in the squeal-model convention (docs/conventions.md)")
SECOND_PATCH = Section({
    "normal_load_N": NORMAL_LOAD,
    "semi_axes_m": SEMI_AXES,
    "hertz_stiffness_N_m": HERTZ_STIFFNESS,
    "contact_angle_deg": CONTACT_ANGLE,
    "creepages": CREEPAGES,
    "wheel_contact_position_m": POSITION,
    "rail_contact_position_m": POSITION,
}, nullable=True, doc="two-point contact (tread and flange): the wheel's second contact patch, its own load, "
                      "equivalent ellipse, contact angle, creepages and positions on the wheel and the rail "
                      "(relative to their nominal points); friction law, steel and FASTSIM settings as the main "
                      "contact. Both patches excite the wheel and the rail through their point and cross "
                      "mobilities, in `cosim stability` and in the time domain (docs/contact-patches.md, "
                      "\"Two-point contact in the squeal model\"; native wheel and rail blocks). null: one contact")

CONTACT_SCHEMA = Section({
    "title": Field("str", required=True, doc="what the scenario is"),
    "source": Field("str", required=True, doc="where its parameters come from (thesis table, section)"),
    "description": Field("str", default="", doc="free text"),
    "kind": Field("str", default="contact", choices=("contact",), doc="scenario kind"),
    "curving": Section({
        "scenario": Field("str", required=True, doc="the curving scenario file (absolute, as the study read it)"),
        "overrides": Section({}, open=True, doc="the overrides the study gave that curving (PATH: VALUE), "
                                                "curve.friction apart"),
        "contact": Field("str", required=True, choices=tuple(name for name, _w, _s in CONTACTS),
                         doc="which contact of the leading bogie this case is"),
    }, nullable=True, doc="the steady-state curving this case comes from (written by `cosim bogie-squeal`); "
                          "null: none. Not used by the physics: `cosim mitigate --lever friction` re-solves it "
                          "at each friction, so that the creepages follow"),
    "wheel": Section({
        "definition": Field("str", required=True,
                            doc="modal wheel definition: a shipped file name (`cosim wheels` lists them) or a "
                                "path relative to the scenario (given by --set: relative to the current folder; "
                                "your own wheel: docs/own-wheel.md)"),
        "side": Field("str", default="right", choices=("right", "left"),
                      doc="left mirrors the right-hand definition"),
        "contact_position_m": POSITION,
        "damping_factor": Field("float", default=1.0, minimum=1e-3, maximum=1e4,
                                doc="damping treatment: factor on the flexible modes' damping ratios (1e-3 to "
                                    "1e4: beyond, every ratio is ~0 or over-critical)"),
        "damping_cap": Field("float", nullable=True, minimum=0.0, maximum=1.0, exclusive_minimum=True,
                             exclusive_maximum=True, doc="treated ratios are not raised above this"),
        "damping_applies_to": Field("str", default="flexible", choices=("flexible", "all"),
                                    doc="modes the damping factor acts on (flexible: not rigid, not axle)"),
        "flexible_modeshape_factor": Field("float", default=1.0, minimum=0, exclusive_minimum=True, maximum=10,
                                           doc="sensitivity studies: flexible modes' modeshapes times this"),
        "fmu": Field("str", nullable=True, default=None,
                     doc="an FMU file to use as the wheel block instead of the one built from the definition "
                         "(relative to the scenario; given by --set: to the current folder)"),
        "fmu_parameters": Section({}, open=True, doc="parameter values for that FMU, by its variable names"),
        "fmu_variables": Section({}, open=True,
                                 doc="role -> the FMU's variable name (roles of docs/fmu-interface.md), for FMUs "
                                     "with their own names; units are converted from the FMU's declarations"),
    }, required=True, doc="the wheel"),
    "rail": Section({
        "definition": Field("str", nullable=True, default=None,
                            doc="rail definition (kind rational or modal), as wheel.definition; null = rigid rail"),
        "contact_position_m": POSITION,
        "fmu": Field("str", nullable=True, default=None,
                     doc="an FMU file to use as the rail block instead of the one built from the definition"),
        "fmu_parameters": Section({}, open=True, doc="parameter values for that FMU"),
        "fmu_variables": Section({}, open=True, doc="role -> the FMU's variable name"),
    }, doc="the rail"),
    "contact": Section({
        "normal_load_N": NORMAL_LOAD,
        "rolling_speed_m_s": Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=150.0,
                                   unit="m/s", doc="rolling speed V0 (at most 150 m/s: the rail speed record is "
                                                   "160 m/s)"),
        "semi_axes_m": SEMI_AXES,
        "hertz_stiffness_N_m": HERTZ_STIFFNESS,
        "contact_angle_deg": CONTACT_ANGLE,
        "creepages": CREEPAGES,
        "friction": Section({
            "mu0": Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=2,
                         doc="Coulomb coefficient"),
            "falling_ratio": Field("float", default=0.0, minimum=0, maximum=1, exclusive_maximum=True,
                                   doc="lambda of Eq 2.29"),
            "saturation_coefficient": Field("float", default=0.005, minimum=0, exclusive_minimum=True, maximum=1.0,
                                            doc="kappa of Eq 2.28 (a creepage: at most 1)"),
            "variant": Field("str", default="weighting", choices=("weighting", "local", "none"),
                             doc="how the falling law enters (docs/friction.md)"),
            "spin_in_resultant": Field("bool", default=False,
                                       doc="include sqrt(ab) gamma6 in |gamma| of the weighting"),
        }, required=True, doc="falling friction law (Eqs 2.28-2.29)"),
        "material": Section({
            "shear_modulus_Pa": Field("float", default=7.9e10, minimum=1e6, maximum=1e12, unit="Pa",
                                      doc="1 MPa (rubber) to 1 TPa (beyond diamond)"),
            "poisson_ratio": Field("float", default=0.27, minimum=0, maximum=0.5),
            "youngs_modulus_Pa": Field("float", nullable=True, minimum=1e6, maximum=3e12, unit="Pa",
                                       doc="for the Hertz stiffness; null = 2 G (1 + nu)"),
        }, doc="steel (defaults of Table C-1: G = 79 GPa, nu = 0.27)"),
        "fastsim": Section({
            "nx": Field("int", default=30, minimum=2, maximum=1000, doc="cells along the rolling direction"),
            "ny": Field("int", default=20, minimum=2, maximum=1000, doc="strips across"),
            "bound": Field("str", default="parabolic", choices=("parabolic", "elliptic")),
        }, doc="FASTSIM grid and traction bound"),
        "creep_model": Field("str", default="fastsim", choices=("fastsim", "shen_hedrick_elkins")),
        "creep_coefficients": Section({
            "C11": Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=100.0,
                         doc="Kalker's table: 2.5 to 20"),
            "C22": Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=100.0),
            "C23": Field("float", required=True, minimum=0, exclusive_minimum=True, maximum=100.0),
            "C33": Field("float", nullable=True, minimum=0, exclusive_minimum=True, maximum=100.0),
        }, nullable=True, doc="Kalker's coefficients to use instead of the table (e.g. those of Table C-1); "
                              "null = Kalker's table for the ellipse and Poisson's ratio"),
        "slip_rule": Field("str", default="bound_scaling", choices=("bound_scaling", "directional"),
                           doc="FASTSIM slip rule (docs/friction.md)"),
        "ellipse_scaling": Field("str", default="hertz", choices=("hertz", "fixed"),
                                 doc="semi-axes follow the load as N^(1/3), or stay fixed"),
        "second_patch": SECOND_PATCH,
    }, required=True, doc="the contact"),
    "frequency": Section({
        "range_hz": Field("floats", default=[0.0, 5000.0], length=2, minimum=0, maximum=1e5, unit="Hz",
                          doc="at most 100 kHz: five times the audible range"),
    }, doc="frequency-domain settings"),
    "time_domain": Section({
        "duration_s": Field("float", default=1.0, minimum=0, exclusive_minimum=True, maximum=100.0, unit="s",
                            doc="simulated time of a run `until: duration`"),
        "until": Field("str", default="duration", choices=("duration", "limit_cycle"),
                       doc="duration: run duration_s; limit_cycle: run until the vibration has saturated (its "
                           "amplitude steady to limit_cycle.tolerance over the spectrum's last_s, from which the "
                           "levels are taken) or died out, at most max_duration_s"),
        "max_duration_s": Field("float", default=10.0, minimum=0, exclusive_minimum=True, maximum=100.0, unit="s",
                                doc="the longest run `until: limit_cycle` (at most 100 s, as duration_s)"),
        "time_step_s": Field("float", default=1.0e-5, minimum=1e-8, maximum=1e-3, unit="s",
                             doc="RK4 step (Case 1: the amplitude is 5 % low at 2e-5 s, converged to 1e-5 at 1e-5 s)"),
        "output_interval_s": Field("float", default=5.0e-5, minimum=1e-8, maximum=0.1, unit="s",
                                   doc="recording interval (a multiple of the step for RK4)"),
        "integrator": Field("str", default="rk4", choices=("rk4", "RK45", "DOP853", "Radau", "BDF", "LSODA")),
        "rtol": Field("float", default=1e-7, minimum=1e-14, maximum=1e-2, doc="adaptive integrators only"),
        "atol": Field("float", default=1e-12, minimum=1e-20, maximum=1.0, doc="adaptive integrators only"),
        "blocks": Field("any", default="fmu",
                        doc="fmu: the FMUs (built into the user's cache folder); native: the native blocks (the fast "
                            "path); or per block, e.g. {wheel: fmu, rail: native, contact: native} (a third-party "
                            "wheel FMU with our fast rail and contact)"),
        "start": Field("str", default="pulse", choices=("pulse", "after_linear_growth"),
                       doc="pulse: the steady state kicked by the disturbance pulse (the thesis' runs); "
                           "after_linear_growth: that pulse run started where its linear growth has brought the "
                           "first unstable mode to start_sliding_fraction of the steady sliding, the state from the "
                           "linearised loop (a network study's default; cosim/analyses/run_start.py)"),
        "start_sliding_fraction": Field("float", default=0.05, minimum=1e-6, maximum=0.5,
                                        doc="start: after_linear_growth: the sliding-velocity amplitude the first "
                                            "unstable mode has at the start, a fraction of the steady |gamma0| V0 "
                                            "(at most a half: inside the linear range of the creep curve)"),
        "disturbance": Section({
            "target": Field("str", default="wheel.force_lateral", doc="input that receives the force pulse"),
            "value": Field("float", default=100.0, minimum=-1e6, maximum=1e6, unit="N",
                           doc="pulse height (at most 1 MN either way, as the normal load)"),
            "start_s": Field("float", default=0.0, minimum=0.0, maximum=100.0, unit="s",
                             doc="at most the longest run (100 s)"),
            "duration_s": Field("float", default=1.0e-4, minimum=0.0, exclusive_minimum=True, maximum=100.0,
                                unit="s"),
        }, doc="a short force pulse that starts the self-excited vibration from the steady state"),
        "initial_conditions": ListOf(Section({
            "lateral_displacement_m": Field("float", default=0.0, minimum=-0.1, maximum=0.1, unit="m",
                                            doc="within 0.1 m, the flangeway"),
            "lateral_creepage": Field("float", required=True, minimum=-1.0, maximum=1.0,
                                      doc="total lateral creepage at t = 0"),
        }), max_items=100, doc="phase-plane runs from given initial states (single-mode wheel, Figures 4-5 to 4-8)"),
        "limit_cycle": Section({
            "window_s": Field("float", default=0.02, minimum=1e-4, maximum=100.0, unit="s",
                              doc="0.1 ms (two samples) to the longest run"),
            "windows": Field("int", default=5, minimum=2, maximum=1000),
            "tolerance": Field("float", default=0.02, minimum=0, exclusive_minimum=True, maximum=1.0),
            "max_modulation": Field("float", default=0.25, minimum=0.0, maximum=1.0,
                                    doc="a run until: limit_cycle also stops on a modulated limit cycle (a beat, a "
                                        "slow wander): window peaks within this of their mean, and their means over "
                                        "three blocks of half the spectrum's last_s within the tolerance; 0: only "
                                        "a steady amplitude stops it"),
        }, doc="steady amplitude: the half peak-to-peak values of consecutive windows within the tolerance of "
               "their mean (windows of them for the detector's onset; over the spectrum's last_s to stop a run "
               "until: limit_cycle)"),
        "max_velocity_m_s": Field("float", default=50.0, minimum=0, exclusive_minimum=True, maximum=1e3, unit="m/s",
                                  doc="divergence guard: a structure velocity beyond this stops the run (at "
                                      "most 1 km/s, well past any vibration)"),
        "spectrum": Section({
            "last_s": Field("float", default=0.5, minimum=1e-4, maximum=100.0, unit="s",
                            doc="0.1 ms to the longest run"),
            "window_s": Field("float", default=0.25, minimum=1e-4, maximum=100.0, unit="s",
                              doc="0.1 ms to the longest run"),
        }, doc="spectra of the last part of the run, rectangular windows (Section 5.7.2.1)"),
    }, doc="time-domain settings of `cosim run`"),
    "acoustics": Section({
        "distance_m": Field("float", default=7.5, minimum=0.01, maximum=1e4, unit="m",
                            doc="receiver distance (7.5 m; 1 m for the twin-disc rig; 1 cm to 10 km)"),
        "angle_deg": Field("float", default=0.0, minimum=-90, maximum=90, unit="deg",
                           doc="receiver direction from the axle axis (dipole directivity of axial modes)"),
        "directivity": Field("bool", default=True,
                             doc="true: dipole directivity 10 lg(3 cos^2 angle) for axial modes (Eq G.20); false: "
                                 "point source without directivity (the thesis' parametric and bogie studies, "
                                 "Section 5.7.2.3)"),
        "wheel_radius_m": Field("float", default=0.42, minimum=0.01, maximum=5.0, unit="m",
                                doc="1 cm (a model) to 5 m"),
        "hub_radius_m": Field("float", default=0.10, minimum=0, maximum=5.0, unit="m"),
        "tyre_width_m": Field("float", default=0.135, minimum=1e-3, maximum=1.0, unit="m"),
        "axial_mean_square_ratio": Field("float", default=0.5, minimum=0, exclusive_minimum=True, maximum=10,
                                         doc="web/tyre mean-square axial velocity over the contact's (Eq G.6)"),
        "radial_mean_square_ratio": Field("float", default=1.0, minimum=0, exclusive_minimum=True, maximum=10,
                                          doc="tread mean-square radial velocity over the contact's (Eq G.8)"),
        "radiation_ratio": Field("str", default="approximate", choices=("approximate", "unity", "late_onset"),
                                 doc="radiation-ratio model (components/acoustics/radiation.py): the approximation; 1 "
                                     "for every mode (upper bound); the approximation an octave later"),
        "pass_by": Section({
            "enabled": Field("bool", default=False, doc="write sound_passby.wav: the limit cycle passing the "
                                                        "receiver at the rolling speed (Doppler, spreading)"),
            "duration_s": Field("float", default=8.0, minimum=0.5, maximum=120.0, unit="s",
                                doc="length of the pass-by, the closest approach in the middle"),
        }, doc="a pass-by heard at the receiver distance (docs/sound.md)"),
    }, doc="wheel sound radiation (Appendix G)"),
    "curve": Section({
        "direction": Field("str", default="lateral", choices=("longitudinal", "lateral", "spin")),
        "max_creepage": Field("float", nullable=True, minimum=0, exclusive_minimum=True, maximum=100.0,
                              doc="upper end of the creepage axis (default 0.03, 3/m for spin; at most 100, the "
                                  "largest spin creepage in 1/m)"),
        "points": Field("int", default=601, minimum=11, maximum=100000),
    }, doc="settings of `cosim friction`, the friction characteristic"),
    "variants": ListOf(Section({
        "name": Field("str", required=True),
        "set": Section({}, open=True, doc="overrides PATH: VALUE"),
    }), max_items=1000, doc="named variants (e.g. damping factors of Case 12), each a set of overrides"),
})


if TYPE_CHECKING:
    from cosim.input.records import ContactSettings  # its fields, for type checkers (records.pyi)
else:
    ContactSettings = record_class(CONTACT_SCHEMA, "ContactSettings", __name__)


def _section(name: str, doc: str | None = None) -> property:
    """A Scenario attribute that is the typed ``name`` section of its settings."""
    return property(lambda self: getattr(self.settings, name), doc=doc or f"the scenario's ``{name}`` section")


class PatchSettings(NamedTuple):
    """One contact patch of a scenario: the main contact's fields, or those of ``contact.second_patch``."""

    normal_load_N: float
    semi_axes_m: object
    hertz_stiffness_N_m: float | None
    contact_angle_deg: float
    creepages: object
    wheel_position: object
    rail_position: object


@dataclass(frozen=True)
class Scenario:
    """A validated contact scenario. Its fields are typed records of CONTACT_SCHEMA:
    ``sc.contact.friction.mu0``, ``sc.wheel.definition``, ``sc.time_domain.duration_s``
    (``sc.data`` is the same as plain data, for writing and hashing).

    A Scenario does not change: overrides give a new one (:meth:`with_overrides`, :meth:`variant`).
    Its wheel and rail definitions are read once, on loading (and shared with the scenarios its
    overrides give, while the files are unchanged); the wheel and rail at the contact are built on
    first use and kept. A Scenario pickles with them (a worker needs no definition files)."""

    data: dict
    path: Path | None
    text: str
    _doc: YamlDocument | None = field(default=None, repr=False, compare=False)
    _definitions: dict = field(default_factory=dict, repr=False, compare=False)   # {body: overrides.Definition}
    settings: ContactSettings = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "settings", typed(CONTACT_SCHEMA, self.data, ContactSettings))

    # ---- the fields, typed (the sections of ``settings``) ----------------------------------
    wheel = _section("wheel")
    rail = _section("rail")
    contact = _section("contact")
    frequency = _section("frequency")
    time_domain = _section("time_domain")
    acoustics = _section("acoustics")
    friction_curve = _section("curve", "the settings of `cosim friction` (the scenario's ``curve`` section)")
    variants = _section("variants")

    # ---- loading -----------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path, overrides: dict | None = None, origin="--set") -> Scenario:
        """The scenario of file ``path`` with ``overrides`` {PATH: VALUE}; an error in an overridden field
        names the override as ``origin`` (cosim.input.overrides.apply_overrides). A path given in an
        override is taken as the scenario's own (relative to it): the command line's are made the user's
        first (cosim.input.overrides.user_overrides)."""
        doc = read_yaml(path)
        return cls._from_doc(doc, Path(path), overrides, origin=origin)

    @classmethod
    def from_text(cls, text: str, name: str = "<scenario>", base_dir: str | Path | None = None,
                  overrides: dict | None = None) -> Scenario:
        doc = read_yaml_text(text, name)
        return cls._from_doc(doc, Path(base_dir or ".") / name, overrides)

    @classmethod
    def _from_doc(cls, doc: YamlDocument, path: Path, overrides: dict | None, known=(), origin="--set") -> Scenario:
        doc = apply_overrides(doc, overrides, origin)
        if doc.data.get("kind") == "curving":
            raise doc.error(("kind",), "this is a curving scenario: run it with `cosim curving FILE`")
        data = validate(doc, CONTACT_SCHEMA)
        fr = data["frequency"]["range_hz"]
        if not fr[1] > fr[0]:
            raise doc.error(("frequency", "range_hz"), f"must be an increasing pair (got {fr})")
        try:
            kinds = block_kinds(data["time_domain"]["blocks"])
        except ValueError as exc:
            raise doc.error(("time_domain", "blocks"), str(exc)) from None
        for body in ("wheel", "rail"):
            if data[body]["fmu"] is not None and kinds[body] == "native":
                raise doc.error(("time_domain", "blocks"), f"{body}.fmu names an FMU: the {body} block must be fmu")
        if data["contact"]["second_patch"] is not None:
            for body in ("wheel", "rail"):
                if data[body]["fmu"] is not None:
                    raise doc.error(("contact", "second_patch"), f"a second patch needs the {body} definition: "
                                    f"{body}.fmu names an FMU, which has one contact point")
        definitions = read_definitions(doc, data, path.parent, known)
        sc = cls(data, path, safe_dump_text(doc.data, sort_keys=False), doc, definitions)
        for i in range(len(sc.patches())):
            sc.contact_model(i)              # the contact's own checks
        return sc

    @property
    def document(self) -> dict:
        """The YAML data as the file has it, with the overrides applied (before defaults are filled in)."""
        return self._doc.data

    @property
    def base_dir(self) -> Path:
        return self.path.parent if self.path is not None else Path(".")

    @property
    def title(self) -> str:
        return self.settings.title

    def with_overrides(self, overrides: dict, origin=None) -> Scenario:
        """A new scenario: this one with more ``PATH: VALUE`` overrides applied (checked as on loading; an
        error names the override as ``origin``, by default the field's line in the file); this one is
        unchanged."""
        return Scenario._from_doc(self._doc, self.path, dict(overrides), tuple(self._definitions.values()), origin)

    def variant(self, name: str) -> Scenario:
        """A new scenario: this one with the overrides of one named variant applied."""
        for i, v in enumerate(self.variants):
            if v.name == name:          # an error names the variant's line
                return self.with_overrides(v.set, given_at(self._doc, ("variants", i, "set")))
        names = [v.name for v in self.variants]
        raise InputError(f"no variant {short_repr(name)} (known: {', '.join(names) or 'none'})",
                         file=str(self.path), field="variants")

    # ---- building blocks ---------------------------------------------------------------
    def patches(self) -> tuple:
        """The contact patches of the squeal model: (main,), or (main, second) with ``contact.second_patch``;
        each a :class:`PatchSettings`."""
        c, w, r = self.contact, self.wheel, self.rail
        main = PatchSettings(c.normal_load_N, c.semi_axes_m, c.hertz_stiffness_N_m, c.contact_angle_deg, c.creepages,
                             w.contact_position_m, r.contact_position_m)
        p = c.second_patch
        if p is None:
            return (main,)
        return main, PatchSettings(p.normal_load_N, p.semi_axes_m, p.hertz_stiffness_N_m, p.contact_angle_deg,
                                   p.creepages, p.wheel_contact_position_m, p.rail_contact_position_m)

    def contact_model(self, patch: int = 0) -> ContactModel:
        """The contact model of the main patch (or of patch ``patch`` of :meth:`patches`)."""
        c = self.contact
        pc = self.patches()[patch]
        f = c.friction
        cc = c.creep_coefficients
        override = None
        if cc is not None:
            override = (cc.C11, cc.C22, cc.C23) + ((cc.C33,) if cc.C33 is not None else ())
        try:
            friction = FallingFriction(f.mu0, f.falling_ratio, f.saturation_coefficient, f.variant,
                                       f.spin_in_resultant)
            return ContactModel((pc.semi_axes_m.a, pc.semi_axes_m.b), pc.normal_load_N, friction,
                                shear_modulus=c.material.shear_modulus_Pa, poisson=c.material.poisson_ratio,
                                nx=c.fastsim.nx, ny=c.fastsim.ny, bound=c.fastsim.bound,
                                creep_model=c.creep_model, ellipse_scaling=c.ellipse_scaling,
                                slip_rule=c.slip_rule, creep_coefficients_override=override)
        except ValueError as exc:
            raise self._doc.error(("contact",) if patch == 0 else ("contact", "second_patch"), str(exc)) from None

    def steady_creepages(self, patch: int = 0) -> tuple[float, float, float]:
        g = self.patches()[patch].creepages
        return (g.longitudinal, g.lateral, g.spin_per_m)

    def _definition(self, body: str):
        """The structure of the ``body`` definition as read on loading, or None (overrides.definition_structure)."""
        return definition_structure(self._definitions.get(body), getattr(self.settings, body).definition,
                                    self.base_dir)

    def _wheel_at(self, patch: PatchSettings) -> ModalStructure:
        w = self.wheel
        s = self._definition("wheel")
        if not isinstance(s, ModalStructure):
            raise self._doc.error(("wheel", "definition"), "a wheel must be a modal definition (kind: modal)")
        return prepare_wheel(s, side=w.side, lateral_offset=patch.wheel_position.lateral,
                             vertical_offset=patch.wheel_position.vertical,
                             contact_angle_deg=patch.contact_angle_deg,
                             damping_factor=w.damping_factor, damping_cap=w.damping_cap,
                             damping_applies_to=w.damping_applies_to,
                             flexible_modeshape_factor=w.flexible_modeshape_factor)

    def _rail_at(self, patch: PatchSettings):
        s = self._definition("rail")
        if s is None:
            return None
        ang = math.radians(patch.contact_angle_deg)
        pos = patch.rail_position
        if pos.lateral or pos.vertical or ang:
            s = s.at_contact(pos.lateral, pos.vertical, ang)
        return s

    @cached_property
    def _structures(self) -> tuple:
        """((wheel, rail) at each patch), built once."""
        return tuple((self._wheel_at(p), self._rail_at(p)) for p in self.patches())

    def wheel_structure(self, patch: int = 0) -> ModalStructure:
        """The wheel at the contact (at patch ``patch`` of :meth:`patches`): the definition mirrored, moved and
        damped as the scenario says (built once per scenario)."""
        return self._structures[patch][0]

    def rail_structure(self, patch: int = 0):
        """The rail at the contact (at patch ``patch``), or None for a rigid rail (built once per scenario)."""
        return self._structures[patch][1]

    def block_kinds(self, override=None) -> dict:
        """{role: "fmu" | "native"}: ``override`` (e.g. --native) or the scenario's time_domain.blocks."""
        return block_kinds(override if override is not None else self.time_domain.blocks)

    def input_error(self, path: tuple, message: str) -> InputError:
        """An input error at field ``path`` of this scenario (its file and line)."""
        return self._doc.error(path, message)

    def fmu_file(self, body: str):
        """The FMU file a scenario names for the wheel or rail, or None (then it is built)."""
        p = getattr(self.settings, body).fmu
        if p is None:
            return None
        return file_path(self._doc, (body, "fmu"), p, self.base_dir, "FMU file")

    def hertz_stiffness(self, patch: int = 0) -> float:
        """k_H from the scenario, or from the ellipse at N0 (Hertz, Appendix B), of the main patch (or of patch
        ``patch``)."""
        c = self.contact
        pc = self.patches()[patch]
        if pc.hertz_stiffness_N_m is not None:
            return pc.hertz_stiffness_N_m
        m = c.material
        e = m.youngs_modulus_Pa or 2.0 * m.shear_modulus_Pa * (1.0 + m.poisson_ratio)
        return hertz_stiffness_from_ellipse(pc.semi_axes_m.a, pc.semi_axes_m.b, pc.normal_load_N, e, m.poisson_ratio)


__all__ = ["POSITION", "SECOND_PATCH", "CONTACT_SCHEMA", "PatchSettings",
           "BLOCK_ROLES", "BLOCK_KINDS", "block_kinds", "describe_blocks",
           "apply_overrides", "Scenario"]
