"""Curving scenarios (kind: curving): one vehicle on one curve, for `cosim curving SCENARIO.yaml`.

The fields are documented in docs/scenarios.md (generated from CURVING_SCHEMA). Measured profiles
(track.wheel_profile / track.rail_profile, CSV, MiniProf or SIMPACK files relative to the scenario
file) are read and checked when the scenario is loaded; the loaded scenario carries their points (plain arrays), so
that a run elsewhere (a Dask worker) needs the data, not the files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from components.geometry.measured_profiles import DEFAULT_SMOOTHING_MM, as_rail, as_wheel, read_profile_csv
from components.io.schema import Field, Section, record_class, set_path, typed, validate, validate_at
from components.io.yamlio import YamlDocument, read_yaml
from cosim.input.scenario import apply_overrides

CURVING_SCHEMA = Section({
    "title": Field("str", required=True, doc="what the scenario is"),
    "source": Field("str", required=True, doc="where its parameters come from (thesis table, section)"),
    "description": Field("str", default="", doc="free text"),
    "kind": Field("str", required=True, choices=("curving",), doc="scenario kind: curving"),
    "vehicle": Section({
        "parameters": Field("str", default="class158", choices=("class158", "wickens"),
                            doc="column of Table D-1 (components/data/vehicle_parameters.yaml)"),
        "overrides": Section({}, open=True, doc="parameter -> value (SI), e.g. the blanks of the Wickens column"),
    }, doc="the 17-DOF vehicle"),
    "curve": Section({
        "radius_m": Field("float", required=True, minimum=10.0, maximum=1e5, unit="m",
                          doc="curve radius (right-hand curve; at most 100 km, practically straight)"),
        "speed_m_s": Field("float", required=True, minimum=0.0, exclusive_minimum=True, maximum=100.0, unit="m/s",
                           doc="vehicle speed (at most 100 m/s)"),
        "cant_deg": Field("float", default=0.0, minimum=-10.0, maximum=10.0, unit="deg", doc="track cant"),
        "friction": Field("float", default=0.3, minimum=0.0, exclusive_minimum=True, maximum=1.0,
                          doc="Coulomb friction coefficient mu0 (FASTSIM, no falling law)"),
    }, required=True, doc="the curve"),
    "track": Section({
        "rail_inclination": Field("float", default=20.0, minimum=5.0, maximum=100.0,
                                  doc="rail inclination 1:N (20 in the thesis, 40 common)"),
        "wheel_profile": Field("str", nullable=True, default=None,
                               doc="measured wheel profile, a CSV, MiniProf .whl or SIMPACK .prw file relative "
                                   "to this file (formats and conventions: docs/contact-geometry.md, Measured "
                                   "profiles); null: S1002"),
        "rail_profile": Field("str", nullable=True, default=None,
                              doc="measured rail head profile, a CSV, MiniProf .ban or SIMPACK .prr file relative "
                                  "to this file; null: UIC 60"),
        "profile_smoothing_mm": Field("float", default=DEFAULT_SMOOTHING_MM, minimum=1.0, maximum=100.0, unit="mm",
                                      doc="cut-off wavelength of the smoothing spline of the measured profiles"),
    }, doc="profiles: S1002 wheel on UIC 60 unless measured ones are given"),
    "contact": Section({
        "model": Field("str", default="non_hertzian", choices=("hertz", "non_hertzian"),
                       doc="non_hertzian: the contact patches of the profiles, tread and flange together "
                           "(two-point contact; docs/contact-patches.md, Curving with the patches); hertz: one "
                           "Hertz ellipse per wheel at the rigid contact point (Hertz-validity flags)"),
    }, doc="wheel/rail contact model"),
    "integration": Section({
        "settle_s": Field("float", default=0.5, minimum=0.0, exclusive_minimum=True, maximum=60.0, unit="s",
                          doc="solver rk4 (and Newton's fallback): RK4 from rest before the Newton iteration to "
                              "the steady state"),
        "solver": Field("str", default="newton", choices=("newton", "rk4"),
                        doc="newton: Newton's iteration on Eq 3.21 from the track centre, continued in the curve "
                            "if needed, the RK4 path only as a fallback, said in the summary (no history; well "
                            "under a second); rk4: RK4 from rest for settle_s, then Newton's iteration (Section "
                            "3.4), with the settling history plotted (Figures 3-17 and 3-20; a bogie study's "
                            "curvings, for Figure 3-21). Both give the same steady state (docs/network.md)"),
    }, doc="solution"),
})


if TYPE_CHECKING:
    from cosim.input.records import CurvingFields  # its fields, for type checkers (records.pyi)
else:
    CurvingFields = record_class(CURVING_SCHEMA, "CurvingFields", __name__)


@dataclass(frozen=True)
class CurvingScenario(CurvingFields):
    """A validated curving scenario: the fields of CURVING_SCHEMA as attributes
    (``cur.curve.radius_m``), and the measured profiles' points (None for the nominal profiles), read
    from the files when the scenario is loaded, so that a worker elsewhere needs no file."""

    wheel_profile_points: object = None
    rail_profile_points: object = None


#: physical ranges of the vehicle parameters of Table D-1 by the ending of their names (the rest are lengths)
VEHICLE_PARAMETER_RANGES = (
    ("_mass", Field("float", minimum=0.0, exclusive_minimum=True, maximum=1e6, unit="kg")),
    ("_inertia", Field("float", minimum=0.0, exclusive_minimum=True, maximum=1e8, unit="kg m^2")),
    ("_stiffness", Field("float", minimum=0.0, maximum=1e10, unit="N/m or N m/rad")),
    ("_damping", Field("float", minimum=0.0, maximum=1e9, unit="N s/m or N m s/rad")),
    ("", Field("float", minimum=-50.0, maximum=50.0, unit="m")),
)


def _check_vehicle_overrides(doc, vehicle: str, overrides: dict) -> None:
    """vehicle.overrides: known parameters of Table D-1, each a number in its physical range."""
    import difflib

    from components.structures.definitions import read_shipped

    known = read_shipped("vehicle_parameters.yaml")["vehicles"][vehicle]
    for name, value in overrides.items():
        path = ("vehicle", "overrides", name)
        if name not in known:
            close = difflib.get_close_matches(str(name), list(known), n=3)
            raise doc.error(path, "not a parameter of Table D-1" + (f"; did you mean {', '.join(close)}?" if close
                                                                   else f" (known: {', '.join(known)})"))
        spec = next(f for end, f in VEHICLE_PARAMETER_RANGES if str(name).endswith(end))
        validate_at(doc, path, spec, value)


def _profile_points(doc, track: dict, base: Path) -> dict:
    """The measured profiles' points of a curving scenario's track section ({wheel,rail}_profile_points, None for
    the nominal profiles), the files relative to ``base``; read, checked (a folded profile is refused)."""
    points = {}
    for kind, build in (("wheel", as_wheel), ("rail", as_rail)):
        name = track[f"{kind}_profile"]
        points[f"{kind}_profile_points"] = None
        if name is not None:
            p = base / name
            if not p.is_file():
                raise doc.error(("track", f"{kind}_profile"), f"profile file not found: {name} (relative to "
                                f"{'the scenario file' if doc.file != OPTIONS else 'the current folder'})")
            points[f"{kind}_profile_points"] = read_profile_csv(p, kind)
            build(points[f"{kind}_profile_points"], track["profile_smoothing_mm"])   # refuses a folded profile
    return points


def load_curving(path, overrides: dict | None = None) -> CurvingScenario:
    """A validated curving scenario; measured profiles read, checked and kept as points."""

    doc = apply_overrides(read_yaml(path), overrides)
    data = validate(doc, CURVING_SCHEMA)
    _check_vehicle_overrides(doc, data["vehicle"]["parameters"], data["vehicle"]["overrides"])
    return typed(CURVING_SCHEMA, data, CurvingScenario, **_profile_points(doc, data["track"], Path(path).parent))


#: the "file" of a curving scenario made from field values (error messages name it)
OPTIONS = "command-line options"


def curving_document(fields: dict, source: str = OPTIONS) -> dict:
    """The validated fields of a curving scenario (a mapping, as a file of these fields would hold it) from
    field values {dotted path: value} (``{"curve.radius_m": 150.0, "curve.speed_m_s": 6.0}``), the schema's
    defaults for the rest; measured profiles (track.wheel_profile, track.rail_profile) are made absolute,
    relative to the current folder, so that the mapping written anywhere is the same scenario. Its title
    names the vehicle and the curve."""
    data = {"title": "", "source": source, "kind": "curving"}
    for path, value in fields.items():
        set_path(data, path, value)
    doc = YamlDocument(data, {}, source)
    data = validate(doc, CURVING_SCHEMA)
    _check_vehicle_overrides(doc, data["vehicle"]["parameters"], data["vehicle"]["overrides"])
    track = data["track"]
    for kind in ("wheel", "rail"):
        if track[f"{kind}_profile"] is not None:
            track[f"{kind}_profile"] = str(Path(track[f"{kind}_profile"]).resolve())
    curve = data["curve"]
    data["title"] = data["title"] or (f"Steady-state curving, {data['vehicle']['parameters']}, "
                                      f"R {curve['radius_m']:g} m, {curve['speed_m_s']:g} m/s")
    return data


def curving_from_fields(fields: dict, source: str = OPTIONS) -> CurvingScenario:
    """The validated curving scenario of field values (`cosim curving` without a scenario file): what a file with
    just these fields gives (:func:`curving_document`), measured profiles read as from a file."""
    data = curving_document(fields, source)
    doc = YamlDocument(data, {}, source)
    return typed(CURVING_SCHEMA, data, CurvingScenario, **_profile_points(doc, data["track"], Path.cwd()))


__all__ = ["CURVING_SCHEMA", "VEHICLE_PARAMETER_RANGES", "CurvingScenario", "load_curving", "OPTIONS",
           "curving_document", "curving_from_fields"]
