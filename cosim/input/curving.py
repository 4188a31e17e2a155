"""Curving scenarios (kind: curving): one vehicle on one curve, for `cosim curving SCENARIO.yaml`.

The fields are documented in docs/scenarios.md (generated from CURVING_SCHEMA). Measured profiles
(track.wheel_profile / track.rail_profile, CSV files relative to the scenario file) are read and
checked when the scenario is loaded; the loaded scenario carries their points (plain arrays), so
that a run elsewhere (a Dask worker) needs the data, not the files."""

from __future__ import annotations

from pathlib import Path

from components.measured_profiles import DEFAULT_SMOOTHING_MM, as_rail, as_wheel, read_profile_csv
from components.yamlio import read_yaml
from cosim.input.scenario import apply_overrides
from cosim.input.schema import Field, Section, validate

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
        "radius_m": Field("float", required=True, minimum=10.0, unit="m", doc="curve radius (right-hand curve)"),
        "speed_m_s": Field("float", required=True, minimum=0.0, exclusive_minimum=True, unit="m/s",
                           doc="vehicle speed"),
        "cant_deg": Field("float", default=0.0, minimum=-10.0, maximum=10.0, unit="deg", doc="track cant"),
        "friction": Field("float", default=0.3, minimum=0.0, exclusive_minimum=True, maximum=1.0,
                          doc="Coulomb friction coefficient mu0 (FASTSIM, no falling law)"),
    }, required=True, doc="the curve"),
    "track": Section({
        "rail_inclination": Field("float", default=20.0, minimum=5.0, maximum=100.0,
                                  doc="rail inclination 1:N (20 in the thesis, 40 common)"),
        "wheel_profile": Field("str", nullable=True, default=None,
                               doc="measured wheel profile, a CSV file relative to this file (format and "
                                   "conventions: docs/contact-geometry.md, Measured profiles); null: S1002"),
        "rail_profile": Field("str", nullable=True, default=None,
                              doc="measured rail head profile, a CSV file relative to this file; null: UIC 60"),
        "profile_smoothing_mm": Field("float", default=DEFAULT_SMOOTHING_MM, minimum=1.0, maximum=100.0, unit="mm",
                                      doc="cut-off wavelength of the smoothing spline of the measured profiles"),
    }, doc="profiles: S1002 wheel on UIC 60 unless measured ones are given"),
    "integration": Section({
        "settle_s": Field("float", default=0.5, minimum=0.0, exclusive_minimum=True, maximum=60.0, unit="s",
                          doc="RK4 from rest before the Newton iteration to the steady state"),
    }, doc="solution"),
})


def load_curving(path, overrides: dict | None = None) -> dict:
    """A validated curving scenario; measured profiles read, checked and kept as points in
    track.wheel_profile_points / track.rail_profile_points (None for the nominal profiles)."""

    doc = apply_overrides(read_yaml(path), overrides)
    data = validate(doc, CURVING_SCHEMA)
    track = data["track"]
    for kind, build in (("wheel", as_wheel), ("rail", as_rail)):
        name = track[f"{kind}_profile"]
        points = None
        if name is not None:
            p = Path(path).parent / name
            if not p.is_file():
                raise doc.error(("track", f"{kind}_profile"), f"profile file not found: {name} (relative to the "
                                                               "scenario file)")
            points = read_profile_csv(p, kind)
            build(points, track["profile_smoothing_mm"])          # a profile that folds back is refused here
        track[f"{kind}_profile_points"] = points
    return data


def curving_arguments(data: dict) -> dict:
    """The keyword arguments of curving_run.run_curving for a validated curving scenario."""
    return dict(vehicle=data["vehicle"]["parameters"], vehicle_overrides=data["vehicle"]["overrides"],
                radius=data["curve"]["radius_m"], speed=data["curve"]["speed_m_s"],
                cant_deg=data["curve"]["cant_deg"], friction=data["curve"]["friction"],
                rail_inclination=1.0 / data["track"]["rail_inclination"],
                settle=data["integration"]["settle_s"], title=data["title"], **profile_arguments(data))


def profile_arguments(data: dict) -> dict:
    """run_curving's profile arguments: the measured profiles' points (not their files) or None."""
    track = data["track"]
    out = {"profile_smoothing_mm": track["profile_smoothing_mm"]}
    for kind in ("wheel", "rail"):
        if track[f"{kind}_profile"] is not None and track.get(f"{kind}_profile_points") is None:
            raise ValueError(f"track.{kind}_profile is not read: load the scenario with load_curving")
        out[f"{kind}_profile"] = track.get(f"{kind}_profile_points")
    return out
