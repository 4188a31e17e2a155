"""Load and validate component definition files (YAML in ``components/data/`` or the user's own).

Every problem raises :class:`components.io.errors.DefinitionError` naming the file, the line and the
field, e.g. ``my_wheel.yaml:31: modes[3].modal_mass_kg: must be greater than 0 (got -1.0)``.
"""

from __future__ import annotations

import copy
import hashlib
import textwrap
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from components.io.errors import DefinitionError, short_repr
from components.io.schema import Field, ListOf, Section, validate
from components.io.shipped import DATA_DIR
from components.io.yamlio import YamlDocument, read_text_file, read_yaml, read_yaml_text
from components.structures.modal import ModalStructure
from components.structures.rail import DIRECTION_KEYS, RationalRail, rational_rail_from_coefficients

KINDS = ("modal", "rational")


def resolve_definition_path(path: str | Path, base_dir: str | Path | None = None) -> Path:
    """A definition path as written in a scenario: relative to the scenario, or a bare file name
    of the shipped data folder (``class158_wheel_right.yaml``)."""
    p = Path(path)
    if p.is_absolute():
        return p
    if base_dir is not None and (Path(base_dir) / p).exists():
        return Path(base_dir) / p
    if (DATA_DIR / p).exists():
        return DATA_DIR / p
    return (Path(base_dir) / p) if base_dir is not None else p


MODE_KINDS = ("rigid", "axle", "flexible")

MODE = Section({
    "id": Field("any", nullable=True, doc="the mode's number in the source table (null: none)"),
    "label": Field("str", nullable=True, doc="e.g. (0, 2, a) or rigid; default: mode N"),
    "kind": Field("str", nullable=True, choices=MODE_KINDS,
                  doc="rigid, axle or flexible; default from the label (rigid, axle) else flexible"),
    "frequency_hz": Field("float", required=True, minimum=0.0, exclusive_minimum=True, maximum=1e5, unit="Hz",
                          doc="at most 100 kHz, five times the audible range"),
    "modal_mass_kg": Field("float", required=True, minimum=1e-6, maximum=1e8, unit="kg",
                           doc="1 mg to 100 000 t: the shipped modes have 0.4 kg to 1250 kg"),
    "damping_ratio": Field("float", required=True, minimum=0.0, maximum=1.0, exclusive_minimum=True,
                           exclusive_maximum=True),
    "modeshape": Field("floats", required=True, length=6, minimum=-1e3, maximum=1e3,
                       doc="translations along 1, 2, 3 and rotations about 1, 2, 3 at the contact (within "
                           "1000: mass-normalised at the contact they are about 1)"),
}, allow_extra=True, doc="one mode")

MODAL_SCHEMA = Section({
    "kind": Field("str", required=True, choices=KINDS),
    "name": Field("str", nullable=True, doc="default: the file name"),
    "title": Field("str", default=""),
    "source": Field("str", default=""),
    "side": Field("str", default="right", choices=("right", "left")),
    "modes": ListOf(MODE, required=True, max_items=1000, doc="the modes (Eqs 5.3-5.6; the full FE wheel has 44)"),
}, allow_extra=True, doc="a modal wheel or rail (kind: modal)")

RATIONAL_DIRECTION = Section({
    "denominator": Field("floats", required=True, max_items=64,
                         doc="a1 ... am of s^m + a1 s^(m-1) + ... + am (order at most 64; the UIC 60 fit has 11)"),
    "numerator": Field("floats", required=True, max_items=64, doc="b1 ... bm"),
}, allow_extra=True)

RATIONAL_SCHEMA = Section({
    "kind": Field("str", required=True, choices=KINDS),
    "name": Field("str", nullable=True, doc="default: the file name"),
    "title": Field("str", default=""),
    "source": Field("str", default=""),
    "directions": Section({k: Section(RATIONAL_DIRECTION.fields, required=True, allow_extra=True)
                           for k in DIRECTION_KEYS}, required=True, doc="point mobilities per direction"),
}, allow_extra=True, doc="a rail as rational point mobilities (kind: rational, Appendix L)")


def _fail(doc, path, message):
    return doc.error(path, message, cls=DefinitionError)


def _modal(doc: YamlDocument) -> ModalStructure:
    d = validate(doc, MODAL_SCHEMA, error_class=DefinitionError)
    if not d["modes"]:
        raise _fail(doc, ("modes",), "must be a non-empty list of modes")
    labels, kinds = [], []
    for i, mode in enumerate(d["modes"]):
        label = mode["label"] if mode["label"] is not None else f"mode {i + 1}"
        labels.append(label)
        kinds.append(mode["kind"] or ("rigid" if label == "rigid" else "axle" if label == "axle" else "flexible"))
    col = {k: np.array([m[k] for m in d["modes"]], dtype=float)
           for k in ("frequency_hz", "damping_ratio", "modal_mass_kg")}
    phi = np.array([m["modeshape"] for m in d["modes"]], dtype=float).T
    return ModalStructure(col["frequency_hz"], col["damping_ratio"], col["modal_mass_kg"], phi, tuple(labels),
                          tuple(m["id"] for m in d["modes"]), tuple(kinds),
                          name=str(d["name"] or Path(doc.file).stem), side=d["side"], source=d["source"],
                          meta={"title": d["title"], "file": doc.file})


def _rational(doc: YamlDocument) -> RationalRail:
    d = validate(doc, RATIONAL_SCHEMA, error_class=DefinitionError)
    coeffs = {}
    for key in DIRECTION_KEYS:
        e = d["directions"][key]
        den, num = np.array(e["denominator"], dtype=float), np.array(e["numerator"], dtype=float)
        if len(den) == 0 or len(num) != len(den):
            raise _fail(doc, ("directions", key, "numerator"), "needs as many coefficients as the denominator "
                        f"(strictly proper, got {len(num)} and {len(den)})")
        coeffs[key] = {"denominator": den, "numerator": num}
    rail = rational_rail_from_coefficients(coeffs, name=str(d["name"] or Path(doc.file).stem), source=d["source"],
                                           meta={"title": d["title"], "file": doc.file})
    for key in DIRECTION_KEYS:
        poles = rail.functions[key].poles_residues()[0]
        if np.any(poles.real >= 0):
            raise _fail(doc, ("directions", key, "denominator"),
                        "has poles in the right half-plane: the equivalent system is unstable")
    return rail


#: the definitions a process has parsed, {(resolved path, SHA-256 of the text): structure}: a study's worker loads
#: the same wheel and rail for every case, and parsing the Class 158 wheel's YAML takes about 0.1 s
_PARSED: dict = {}
_PARSED_MAX = 64


def load_structure(path: str | Path) -> ModalStructure | RationalRail:
    """Load a wheel or rail definition (``kind: modal`` or ``kind: rational``). A file read before in this
    process with the same content (keyed by its SHA-256, so an edited file is read again) is not parsed again:
    a fresh copy of its structure is returned."""
    text = read_text_file(path)
    key = (str(Path(path).resolve()), hashlib.sha256(text.encode("utf-8")).hexdigest())
    if key not in _PARSED:
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.pop(next(iter(_PARSED)))
        _PARSED[key] = _parse_structure(read_yaml_text(text, str(path)))
    return copy.deepcopy(_PARSED[key])


def _parse_structure(doc: YamlDocument) -> ModalStructure | RationalRail:
    if not isinstance(doc.data, dict):
        raise _fail(doc, (), "must be a mapping with a 'kind' field")
    kind = doc.data.get("kind")
    if kind == "modal":
        return _modal(doc)
    if kind == "rational":
        return _rational(doc)
    if kind is None:
        raise _fail(doc, ("kind",), "missing field")
    raise _fail(doc, ("kind",), f"must be one of {', '.join(KINDS)} (got {short_repr(kind)})")


def load_shipped(name: str):
    """A shipped definition by file name, e.g. ``load_shipped('class158_wheel_right.yaml')``."""
    return load_structure(DATA_DIR / name)


def read_shipped(name: str) -> dict:
    """The data of a shipped data file (components/data) as plain YAML, e.g. the thesis' curving
    results; for structures use :func:`load_shipped`. Parsed once per process (the package's own files; a
    network study reads them for every curving), a fresh copy for every caller."""
    return copy.deepcopy(_parsed_shipped(name))


@lru_cache(maxsize=32)
def _parsed_shipped(name: str) -> dict:
    return read_yaml(DATA_DIR / name).data


# ---- an editable copy (`cosim wheels export`) ----------------------------------------------------

#: the keys of a shipped file that say how it was generated: not written into an editable copy
_GENERATED_KEYS = ("converted_from",)
#: what each field of a definition is, written above it in an editable copy
_TOP_NOTES = {
    "kind": "modal: a wheel (or a rail) by its modes at the contact; rational: a rail by its point mobilities",
    "name": "shown in reports and plots: give your own wheel its own name (null: the file name)",
    "title": "what it is (free text)",
    "source": "where its values come from (free text)",
    "side": "the hand the modeshapes are given for (right, left): a scenario's wheel.side of the other hand "
            "mirrors them",
}
#: the fields of a mode: explained above ``modes``, and their units beside each
_MODE_FIELDS = {
    "id": ("the mode's number in the source table (any value, or null)", "number in the source table"),
    "label": ("(n,m): n nodal diameters, m = 0, 1 nodal circles (out-of-plane, axial modes), m = r radial, "
              "m = c circumferential; rigid: the wheelset on its suspension; axle: axle bending", ""),
    "kind": ("rigid, axle or flexible: wheel.damping_factor acts on the flexible modes", "rigid | axle | flexible"),
    "frequency_hz": ("natural frequency f [Hz]", "Hz"),
    "modal_mass_kg": ("modal mass M [kg] belonging to the modeshape (mass-normalised: modeshape / sqrt(M), "
                      "Eq J.4)", "kg"),
    "damping_ratio": ("modal damping ratio zeta [-], 0 < zeta < 1 (0.0001 is 0.01 % of critical)", "zeta [-]"),
    "modeshape": ("at the contact, in the contact frame: translations along 1 (rolling), 2 (lateral), 3 "
                  "(normal) [-] and rotations about 1, 2, 3 [rad/m]", "u1 u2 u3 [-], r1 r2 r3 [rad/m]"),
}
_DIRECTION_NOTES = {"longitudinal": "direction 1 (rolling), mobility in m/(N s)",
                    "lateral": "direction 2, mobility in m/(N s)", "vertical": "direction 3 (normal), m/(N s)",
                    "spin": "direction 6 (rotation about the normal), rad/(N m s)"}
_COMMENT_COLUMN = 44


def mode_label_meaning(label) -> str:
    """What a mode label of Table H-1 says: (n, m) with n nodal diameters and m = 0, 1 nodal circles (an
    out-of-plane, axial mode), m = r a radial, m = c a circumferential mode; rigid, axle."""
    text = str(label).replace(" ", "")
    if text == "rigid":
        return "rigid-body mode of the wheelset on its suspension"
    if text == "axle":
        return "axle bending mode"
    parts = text[1:-1].split(",") if text.startswith("(") and text.endswith(")") else []
    if len(parts) < 2 or not parts[0].isdigit():
        return "your own label (free text)"
    n, m = parts[0], parts[1]
    diameters = f"{n} nodal diameter{'' if n == '1' else 's'}"
    if m.isdigit():
        return f"{diameters}, {m} nodal circle{'' if m == '1' else 's'}: out-of-plane (axial) mode"
    kinds = {"r": "radial", "c": "circumferential"}
    return f"{diameters}: {kinds.get(m, 'other')} mode"


def _flow(value) -> str:
    """``value`` as one line of YAML (flow style), read back to the same value."""
    text = yaml.safe_dump(value, default_flow_style=True, width=float("inf"), allow_unicode=True, sort_keys=False)
    return text.removesuffix("\n").removesuffix("\n...").strip()


def _line(indent: str, key: str, value, note: str = "") -> str:
    text = f"{indent}{key}: {_flow(value)}"
    return f"{text:<{_COMMENT_COLUMN}} # {note}" if note else text


def _extra_lines(data: dict, known, indent: str = "") -> list[str]:
    """The keys a definition keeps as documentation (frame, units, notes, ...), as YAML."""
    extra = {k: v for k, v in data.items() if k not in known and k not in _GENERATED_KEYS}
    if not extra:
        return []
    out = []
    for k, v in extra.items():           # short lists and mappings in flow style, as the shipped files
        text = yaml.safe_dump({k: v}, sort_keys=False, width=110, allow_unicode=True, default_flow_style=None)
        out += [indent + t for t in text.splitlines()] if isinstance(v, dict | list) else [_line(indent, k, v)]
    return out


def _header(data: dict, shipped_name: str) -> list[str]:
    body = "wheel" if data.get("kind") == "modal" and "rail" not in shipped_name else "rail"
    return [f"# A copy of the definition {shipped_name}.yaml ({data.get('source') or 'no source given'}),",
            f"# written by `cosim wheels export {shipped_name}`: yours to edit. A scenario uses it with",
            f"#   {body}: {{definition: my_{body}.yaml}}    (a path relative to the scenario),",
            f"# a command with  --set {body}.definition=my_{body}.yaml  (relative to the current folder).",
            "# Every field is checked on loading (docs/scenarios.md, \"Wheel and rail definitions\"); scaling the",
            "# frequencies, changing the damping, adding a mode: docs/own-wheel.md. Keys without a comment",
            "# (frame, units, notes, ...) are kept as documentation and not read.", ""]


def _comment(text: str, indent: str = "", first: str = "", hang: str = "") -> list[str]:
    """``text`` as comment lines of at most about 110 characters (the first one indented by ``first`` after
    the ``#``, the others by ``hang``)."""
    return [f"{indent}# {t}" for t in textwrap.wrap(text, 108 - len(indent), initial_indent=first,
                                                    subsequent_indent=hang)]


def export_definition(path: str | Path) -> str:
    """An editable copy of the definition file ``path`` as YAML text: no "generated" header, a comment on
    each field (units; what a mode's label means); :func:`load_structure` reads it back to the same structure."""
    path = Path(path)
    load_structure(path)                          # a valid definition only
    data = read_yaml(path).data
    top = ("kind", "name", "title", "source") + (("side",) if data["kind"] == "modal" else ())
    lines = _header(data, path.stem)
    for k in (k for k in top if k in data):
        lines += [*_comment(_TOP_NOTES[k]), _line("", k, data[k])]
    lines += _extra_lines(data, (*top, "modes", "directions"))
    if data["kind"] == "modal":
        lines += ["", "# modes: one entry per mode (Eqs 5.3-5.6); add, change or remove any. Their fields:"]
        lines += [c for key, (note, _) in _MODE_FIELDS.items() for c in _comment(f"{key}: {note}", "", "  ", "    ")]
        lines.append("modes:")
        for mode in data["modes"]:
            keys = [k for k in _MODE_FIELDS if k in mode]
            for i, key in enumerate(keys):
                note = mode_label_meaning(mode[key]) if key == "label" else _MODE_FIELDS[key][1]
                lines.append(_line("- " if i == 0 else "  ", key, mode[key], note))
            lines += _extra_lines(mode, _MODE_FIELDS, "  ")
    else:
        lines += ["", "# directions: the point mobility of each direction at the contact,",
                  "#   Y(s) = (b1 s^(m-1) + ... + bm) / (s^m + a1 s^(m-1) + ... + am),",
                  "# with its poles in the left half-plane (an unstable rail is refused)",
                  "directions:"]
        for key, d in data["directions"].items():
            lines.append(f"  {key}:{'':<{_COMMENT_COLUMN - len(key) - 3}} # {_DIRECTION_NOTES.get(key, '')}")
            for part, note in (("denominator", "a1 ... am, a_k in 1/s^k"),
                               ("numerator", "b1 ... bm, as many as the denominator")):
                lines += [*_comment(f"{part}: {note}", "    "), _line("    ", part, d[part])]
            lines += _extra_lines(d, ("denominator", "numerator"), "    ")
    return "\n".join(lines) + "\n"


__all__ = ["KINDS", "resolve_definition_path", "MODE_KINDS", "MODE", "MODAL_SCHEMA", "RATIONAL_DIRECTION",
           "RATIONAL_SCHEMA", "load_structure", "load_shipped", "read_shipped", "mode_label_meaning",
           "export_definition"]
