"""Network studies (kind: network) for `cosim network LINE.yaml` (issue 28; docs/network.md).

A line file names a CSV of the line's curves, the vehicle, the operating speeds (each curve's line speed,
a fraction of it, or fixed speeds, with weights), the friction states (mu0 with probabilities, e.g. dry /
humid / wet) and the squeal model of the bogie study (cosim/input/bogie.py: the same criterion). Every curve
is run at every speed and friction, the four wheels of the leading bogie each a squeal case.

The curves' CSV: a header row, then one curve per row; blank lines and lines starting with # are skipped.
    curve_id                    required, unique (up to 64 characters)
    radius_m, cant_deg          required; the bounds of a curving scenario's curve.radius_m / curve.cant_deg
    speed_m_s                   the line speed (required where an operating speed is a fraction of it)
    speed_min_m_s, speed_max_m_s   the range of the curve's speeds, both or neither (required where an operating
                                speed is a fraction of the range, ``range_fraction``)
    rail_inclination            1:N (default the line file's track.rail_inclination)
    wheel_profile, rail_profile measured profile CSV files, relative to the curves' CSV (default the line's)
    length_m                    the curve's length (m, reported only)
Every value is checked as the curving scenario checks its field; an error names the file, the line and the
column (exit 2).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from components.io.errors import InputError
from components.io.schema import Field, ListOf, Section, check_value, field_at, record_class, typed, validate
from components.io.yamlio import check_regular_file, read_yaml
from cosim.input.bogie import CONTACT_NAMES, SQUEAL
from cosim.input.curving import CURVING_SCHEMA
from cosim.input.scenario import apply_overrides

#: at most this many curves in a line's CSV, this many bytes in it, and this many operating cases
#: (curves x speeds x frictions) in one study
MAX_CURVES = 5000
MAX_CSV_BYTES = 5 * 2 ** 20
MAX_OPERATING_CASES = 20000
CURVE_ID_CHARS = 64

#: the bogie study's squeal section with a network's defaults: compact case folders, no time domain where stable
NETWORK_SQUEAL = Section({
    **SQUEAL.fields,
    "case_outputs": replace(SQUEAL.fields["case_outputs"], default="summary",
                            doc="summary (default for a network): summary.json alone per contact case (verdict, "
                                "frequency, level); compact: with its NPZ arrays (eigenloci, signals); full: with "
                                "their plots and reports"),
    "skip_stable_time_domain": replace(SQUEAL.fields["skip_stable_time_domain"], default=True,
                                       doc="skip a contact's time domain where the frequency domain finds no "
                                           "unstable mode (recorded as skipped, with why); the verdict is then "
                                           "the frequency domain's: no squeal"),
    "run_start": replace(SQUEAL.fields["run_start"], default="after_linear_growth",
                         doc="how each contact's time domain starts: after_linear_growth (default for a network), the "
                             "pulse run from where its linear growth has brought the first unstable mode to 5 % of "
                             "the steady sliding, which skips seconds of linear growth; pulse, the thesis' force "
                             "pulse at t = 0 (cosim/analyses/run_start.py)"),
}, doc="the squeal model of each contact (the bogie study's, Section 7.3.1)")

NETWORK_SCHEMA = Section({
    "title": Field("str", required=True, doc="what the study is"),
    "source": Field("str", required=True, doc="where the line's data come from"),
    "description": Field("str", default="", doc="free text"),
    "kind": Field("str", required=True, choices=("network",), doc="scenario kind: network"),
    "curves": Field("str", required=True, doc="the CSV of the line's curves (module doc of cosim/input/network.py: "
                                              "curve_id, radius_m, cant_deg, optional speed_m_s, "
                                              "rail_inclination, wheel_profile, rail_profile, length_m), "
                                              "relative to this file"),
    "vehicle": Section({
        "parameters": CURVING_SCHEMA.fields["vehicle"].fields["parameters"],
    }, doc="the vehicle of every curve"),
    "track": Section({
        "rail_inclination": CURVING_SCHEMA.fields["track"].fields["rail_inclination"],
        "wheel_profile": Field("str", nullable=True, default=None,
                               doc="measured wheel profile (CSV, .whl, .prw) of every curve without its own, "
                                   "relative to this file; null: S1002"),
        "rail_profile": Field("str", nullable=True, default=None,
                              doc="measured rail profile (CSV, .ban, .prr) of every curve without its own, relative "
                                  "to this file; null: UIC 60"),
    }, doc="the track of every curve without its own values in the CSV"),
    "speeds": ListOf(Section({
        "line_speed_fraction": Field("float", nullable=True, default=None, minimum=0.0, exclusive_minimum=True,
                                     maximum=1.5, doc="this fraction of each curve's line speed (speed_m_s)"),
        "speed_m_s": Field("float", nullable=True, default=None, minimum=0.0, exclusive_minimum=True,
                           maximum=100.0, unit="m/s", doc="or this speed on every curve"),
        "range_fraction": Field("float", nullable=True, default=None, minimum=0.0, maximum=1.0,
                                doc="or this fraction of each curve's speed range: speed_min_m_s + f (speed_max_m_s "
                                    "- speed_min_m_s), columns of the curves' CSV"),
        "weight": Field("float", default=1.0, minimum=0.0, exclusive_minimum=True, maximum=1e6,
                        doc="the share of the traffic at this speed (normalised over the speeds)"),
    }), default=[{"line_speed_fraction": 1.0, "speed_m_s": None, "range_fraction": None, "weight": 1.0}], max_items=20,
        doc="the operating speeds (default: each curve's line speed); each sets one of line_speed_fraction, "
            "speed_m_s and range_fraction"),
    "frictions": ListOf(Section({
        "name": Field("str", required=True, doc="e.g. dry, humid, wet"),
        "mu0": Field("float", required=True, minimum=0.0, exclusive_minimum=True, maximum=1.0,
                     doc="Coulomb friction coefficient of the curving and the squeal model"),
        "probability": Field("float", required=True, minimum=0.0, maximum=1.0,
                             doc="how often the line is in this state (the probabilities sum to 1)"),
    }), required=True, max_items=20, doc="the friction states"),
    "contacts": ListOf(Field("str", choices=CONTACT_NAMES), default=list(CONTACT_NAMES),
                       doc="the contacts of the leading bogie to analyse"),
    "contact_model": Field("str", default="non_hertzian", choices=("hertz", "non_hertzian"),
                           doc="the curving's contact model (as a bogie study's contact_model)"),
    "squeal": NETWORK_SQUEAL,
    "mitigation": Field("bool", default=False,
                        doc="also find, per squealing curve, the value of each of mitigation_levers that stops it "
                            "(cosim/studies/network_mitigation.py: the threshold of `cosim mitigate` on each "
                            "squealing wheel case, frequency domain)"),
    "mitigation_levers": ListOf(Field("str", choices=("damping", "falling_ratio", "friction")),
                                default=["damping", "falling_ratio"], max_items=3,
                                doc="with mitigation: damping (the wheels' damping factor), falling_ratio (a "
                                    "friction modifier), friction (a lower mu0, its curving re-solved: slow)"),
})

#: the CSV's columns: their check (the curving scenario's field where there is one) and whether required
_NUMERIC_COLUMNS = {
    "radius_m": (field_at(CURVING_SCHEMA, "curve.radius_m"), True),
    "cant_deg": (Field("float", required=True, minimum=-10.0, maximum=10.0, unit="deg"), True),
    "speed_m_s": (field_at(CURVING_SCHEMA, "curve.speed_m_s"), False),
    "speed_min_m_s": (field_at(CURVING_SCHEMA, "curve.speed_m_s"), False),
    "speed_max_m_s": (field_at(CURVING_SCHEMA, "curve.speed_m_s"), False),
    "rail_inclination": (field_at(CURVING_SCHEMA, "track.rail_inclination"), False),
    "length_m": (Field("float", minimum=0.0, exclusive_minimum=True, maximum=1e5, unit="m"), False),
}
COLUMNS = ("curve_id", *_NUMERIC_COLUMNS, "wheel_profile", "rail_profile")


@dataclass(frozen=True)
class Curve:
    """One curve of the line (SI; profiles as absolute paths, None for the nominal ones)."""
    curve_id: str
    radius_m: float
    cant_deg: float
    line_speed_m_s: float | None
    speed_range_m_s: tuple | None     # (min, max) of its speeds, or None
    rail_inclination: float
    wheel_profile: str | None
    rail_profile: str | None
    length_m: float | None
    line: int                        # its line in the CSV


if TYPE_CHECKING:
    from cosim.input.records import NetworkFields  # its fields, for type checkers (records.pyi)
else:
    NetworkFields = record_class(NETWORK_SCHEMA, "NetworkFields", __name__)


@dataclass(frozen=True)
class NetworkStudy(NetworkFields):
    """A validated network study: the fields of NETWORK_SCHEMA as attributes, and the curves of its CSV."""

    file: str = ""
    curves_file: str = ""
    line_curves: tuple = ()


def _profile(value: str | None, base: Path, where: str, **error) -> str | None:
    if value is None or value == "":
        return None
    p = (base / value).resolve()
    if not p.is_file():
        raise InputError(f"{where}: profile file not found: {value} (relative to {base})", **error)
    return str(p)


def read_curves(path, *, rail_inclination: float, wheel_profile: str | None, rail_profile: str | None) -> tuple:
    """The curves of a line's CSV (module doc), checked; the defaults of the line file for the optional columns."""
    path = Path(path)
    try:
        check_regular_file(path, MAX_CSV_BYTES)
        text = path.read_bytes().decode("utf-8-sig")
    except InputError as exc:
        raise InputError(f"the curves' CSV: {exc.reason}", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the curves' CSV ({type(exc).__name__}: {exc})", file=str(path)) from None
    rows = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise InputError("the curves' CSV is empty: a header row (curve_id,radius_m,cant_deg,...) and one row per "
                         "curve", file=str(path))
    header_line, header = rows[0][0], [h.strip() for h in next(csv.reader([rows[0][1]]))]
    unknown = [h for h in header if h not in COLUMNS]
    if unknown:
        raise InputError(f"unknown column {unknown[0]!r}; the columns are {', '.join(COLUMNS)}", file=str(path),
                         line=header_line, field=unknown[0])
    if len(set(header)) != len(header):
        raise InputError("a column is named twice in the header", file=str(path), line=header_line)
    for name in ("curve_id", *(c for c, (_s, req) in _NUMERIC_COLUMNS.items() if req)):
        if name not in header:
            raise InputError(f"missing column {name!r}", file=str(path), line=header_line, field=name)
    if len(rows) - 1 > MAX_CURVES:
        raise InputError(f"{len(rows) - 1} curves, more than {MAX_CURVES}", file=str(path))
    curves, seen = [], {}
    for n, line in rows[1:]:
        cells = [c.strip() for c in next(csv.reader(io.StringIO(line)))]
        if len(cells) != len(header):
            raise InputError(f"{len(cells)} values, the header has {len(header)} columns", file=str(path), line=n)
        row = dict(zip(header, cells, strict=True))
        where = dict(file=str(path), line=n)
        cid = row["curve_id"]
        if not cid or len(cid) > CURVE_ID_CHARS or not cid.isprintable():
            raise InputError(f"curve_id must be 1 to {CURVE_ID_CHARS} printable characters (got {cid!r})",
                             field="curve_id", **where)
        if cid in seen:
            raise InputError(f"curve_id {cid!r} is given twice (also on line {seen[cid]})", field="curve_id",
                             **where)
        seen[cid] = n
        values = {}
        for name, (spec, required) in _NUMERIC_COLUMNS.items():
            cell = row.get(name, "")
            if cell == "":
                if required:
                    raise InputError(f"{name} is required", field=name, **where)
                values[name] = None
                continue
            try:
                number = float(cell)
            except ValueError:
                raise InputError(f"{name} must be a number (got {cell[:40]!r})", field=name, **where) from None
            try:
                values[name] = float(check_value(spec, number, name))
            except InputError as exc:
                raise InputError(exc.reason, field=name, **where) from None
        low, high = values["speed_min_m_s"], values["speed_max_m_s"]
        if (low is None) != (high is None):
            name = "speed_max_m_s" if high is None else "speed_min_m_s"
            raise InputError(f"{name} is missing: a speed range needs both speed_min_m_s and speed_max_m_s",
                             field=name, **where)
        if low is not None and low > high:
            raise InputError(f"the speed range must not fall (speed_min_m_s {low:g} > speed_max_m_s {high:g})",
                             field="speed_max_m_s", **where)
        base = path.parent
        curves.append(Curve(
            curve_id=cid, radius_m=values["radius_m"], cant_deg=values["cant_deg"], line_speed_m_s=values["speed_m_s"],
            speed_range_m_s=None if low is None else (low, high),
            rail_inclination=rail_inclination if values["rail_inclination"] is None else values["rail_inclination"],
            wheel_profile=_profile(row.get("wheel_profile"), base, "wheel_profile", field="wheel_profile", **where)
            or wheel_profile,
            rail_profile=_profile(row.get("rail_profile"), base, "rail_profile", field="rail_profile", **where)
            or rail_profile,
            length_m=values["length_m"], line=n))
    if not curves:
        raise InputError("the curves' CSV has a header but no curve", file=str(path), line=header_line)
    return tuple(curves)


def load_network(path, overrides: dict | None = None) -> NetworkStudy:
    """A validated network study with its curves read and checked."""
    path = Path(path)
    doc = apply_overrides(read_yaml(path), overrides)
    d = validate(doc, NETWORK_SCHEMA)
    if not d["frictions"]:
        raise doc.error(("frictions",), "must name at least one friction state")
    total = sum(f["probability"] for f in d["frictions"])
    if abs(total - 1.0) > 1e-6:
        raise doc.error(("frictions",), f"the probabilities must sum to 1 (they sum to {total:.6g})")
    names = [f["name"] for f in d["frictions"]]
    if len(set(names)) != len(names):
        raise doc.error(("frictions",), "the friction states' names must be unique")
    if not d["speeds"]:
        raise doc.error(("speeds",), "must name at least one operating speed")
    for i, s in enumerate(d["speeds"]):
        if sum(s[k] is not None for k in ("line_speed_fraction", "speed_m_s", "range_fraction")) != 1:
            raise doc.error(("speeds", i), "set exactly one of line_speed_fraction, speed_m_s and range_fraction")
    if not d["contacts"]:
        raise doc.error(("contacts",), "must name at least one contact")
    track = d["track"]
    profiles = {k: _profile(track[k], path.parent, k, file=str(path), field=f"track.{k}")
                for k in ("wheel_profile", "rail_profile")}
    curves_file = (path.parent / d["curves"]).resolve()
    if not curves_file.exists():
        raise doc.error(("curves",), f"curves' CSV not found: {d['curves']}")
    curves = read_curves(curves_file, rail_inclination=track["rail_inclination"], **profiles)
    if any(s["line_speed_fraction"] is not None for s in d["speeds"]):
        missing = [c for c in curves if c.line_speed_m_s is None]
        if missing:
            raise InputError("speed_m_s (the line speed) is required: an operating speed is a fraction of it",
                             file=str(curves_file), line=missing[0].line, field="speed_m_s")
    if any(s["range_fraction"] is not None for s in d["speeds"]):
        missing = [c for c in curves if c.speed_range_m_s is None]
        if missing:
            raise InputError("speed_min_m_s and speed_max_m_s (the speed range) are required: an operating speed is "
                             "a fraction of it", file=str(curves_file), line=missing[0].line, field="speed_min_m_s")
    for c in curves:
        for s in d["speeds"]:
            v = _speed(c, s["speed_m_s"], s["line_speed_fraction"], s["range_fraction"])
            if not 0.0 < v <= 100.0 or not math.isfinite(v):
                raise InputError(f"curve {c.curve_id}: an operating speed of {v:g} m/s is outside (0, 100] m/s",
                                 file=str(curves_file), line=c.line, field="speed_m_s")
    n_cases = len(curves) * len(d["speeds"]) * len(d["frictions"])
    if n_cases > MAX_OPERATING_CASES:
        raise InputError(f"{n_cases} operating cases (curves x speeds x frictions), more than {MAX_OPERATING_CASES}",
                         file=str(path))
    return typed(NETWORK_SCHEMA, d, NetworkStudy, file=str(path), curves_file=str(curves_file), line_curves=curves)


def _speed(curve: Curve, speed_m_s, line_speed_fraction, range_fraction) -> float:
    if speed_m_s is not None:
        return float(speed_m_s)
    if line_speed_fraction is not None:
        return float(line_speed_fraction * curve.line_speed_m_s)
    low, high = curve.speed_range_m_s
    return float(low + range_fraction * (high - low))


def operating_speed(curve: Curve, speed) -> float:
    """The speed (m/s) of an operating speed entry (``study.speeds[i]``) on ``curve``."""
    return _speed(curve, speed.speed_m_s, speed.line_speed_fraction, speed.range_fraction)


__all__ = ["MAX_CURVES", "MAX_CSV_BYTES", "MAX_OPERATING_CASES", "NETWORK_SQUEAL", "NETWORK_SCHEMA", "COLUMNS",
           "Curve", "NetworkStudy", "read_curves", "load_network", "operating_speed"]
