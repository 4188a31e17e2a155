"""Bogie squeal scenarios (kind: bogie_squeal) for `cosim bogie-squeal FILE` (thesis Sections 7.3-7.5).

A bogie squeal file names curving scenarios (kind: curving), the friction levels to run them at, the
squeal-model settings of the contact cases built from them, and variants (damping treatments,
friction modification) applied to some friction levels. A curving scenario given to
`cosim bogie-squeal` directly is one curve at its own friction, default squeal settings and no
variants. The fields are documented in docs/scenarios.md (generated from BOGIE_SQUEAL_SCHEMA).
"""

from __future__ import annotations

from dataclasses import dataclass
from dataclasses import field as dc_field
from pathlib import Path
from typing import TYPE_CHECKING

from components.curving.vehicle import CONTACTS, curving_results_contacts
from components.io.errors import InputError
from components.io.schema import Field, ListOf, Section, record_class, typed, validate
from components.io.yamlio import YamlDocument, read_yaml
from components.structures.definitions import read_shipped
from cosim.input.curving import load_curving
from cosim.input.scenario import apply_overrides
from cosim.outputs import OUTPUTS

#: a contact squeals when its time-domain SPL at 7.5 m exceeds this (dB(A)) and does not decay (Table 7-4)
DEFAULT_SQUEAL_THRESHOLD_DBA = 80.0
CONTACT_NAMES = tuple(name for name, _wheelset, _side in CONTACTS)

SQUEAL = Section({
    "wheel_definition": Field("str", default="class158_wheel_right.yaml",
                              doc="right-hand modal wheel (outer wheels use its mirror image)"),
    "rail_definition": Field("str", nullable=True, default="uic60_rail.yaml", doc="rail; null = rigid"),
    "falling_ratio": Field("float", default=0.3, minimum=0.0, maximum=1.0, exclusive_maximum=True,
                           doc="lambda of Eq 2.29 (Section 7.3.1: 0.3)"),
    "saturation_coefficient": Field("float", default=0.005, minimum=0.0, exclusive_minimum=True,
                                    doc="kappa of Eq 2.28 (Section 7.3.1: 0.005)"),
    "squeal_threshold_dBA": Field("float", default=DEFAULT_SQUEAL_THRESHOLD_DBA, minimum=-50.0, maximum=200.0,
                                  unit="dB(A)",
                                  doc="a contact squeals when its time-domain SPL at 7.5 m exceeds this "
                                      "and the vibration does not decay (Table 7-4)"),
    "case_outputs": Field("str", default="full", choices=OUTPUTS,
                          doc="full: every contact case with its plots, report and arrays; compact: summary.json "
                              "and NPZ arrays only (large studies, docs/cluster.md); summary: summary.json alone "
                              "(no signals: the largest studies)"),
    "case_sounds": Field("bool", default=False, doc="write sound.wav (docs/sound.md) into the run folder of "
                                                    "every squealing contact case"),
    "skip_stable_time_domain": Field("bool", default=False,
                                     doc="skip a contact's time domain where the frequency domain finds no unstable "
                                         "mode (recorded in its row as skipped, with why); its verdict is then the "
                                         "frequency domain's, no squeal (a network study's default: docs/network.md)"),
    "run_start": Field("str", default="pulse", choices=("pulse", "after_linear_growth"),
                       doc="how each contact's time domain starts (time_domain.start): pulse, the thesis' force "
                           "pulse; after_linear_growth, that pulse run from where its linear growth has brought "
                           "the first unstable mode to 5 % of the steady sliding (a network study's default: "
                           "docs/network.md)"),
    "set": Section({}, open=True, doc="overrides PATH: VALUE on every contact case (fields of a contact "
                                      "scenario, e.g. time_domain.duration_s)"),
}, doc="the squeal model of each contact (Section 7.3.1)")

BOGIE_SQUEAL_SCHEMA = Section({
    "title": Field("str", required=True, doc="what the study is"),
    "source": Field("str", required=True, doc="where its parameters come from"),
    "description": Field("str", default="", doc="free text"),
    "kind": Field("str", required=True, choices=("bogie_squeal",), doc="scenario kind: bogie_squeal"),
    "curves": ListOf(Field("str"), required=True, max_items=1000,
                     doc="curving scenarios (kind: curving), relative to this file"),
    "frictions": Field("floats", default=[0.3, 0.4], minimum=0.0, exclusive_minimum=True, maximum=1.0, max_items=100,
                       doc="Coulomb friction coefficients mu0 at which every curve is run (curving and squeal)"),
    "contacts": ListOf(Field("str", choices=CONTACT_NAMES), default=list(CONTACT_NAMES),
                       doc="the contacts of the leading bogie to analyse"),
    "contacts_from": Field("str", default="curving", choices=("curving", "table"),
                           doc="curving: the contacts of our steady-state curving of each curve; table: the "
                               "contacts (creepages, N, a, b, delta, ly, lz per wheel) read from `contact_table` "
                               "for each curve's radius, speed and friction, so that the squeal half of the "
                               "pipeline runs on given contacts"),
    "contact_model": Field("str", default="non_hertzian", choices=("hertz", "non_hertzian"),
                           doc="contacts_from curving: the curving's contact model (a curving scenario's "
                               "contact.model, docs/contact-patches.md): non_hertzian, the patches of the "
                               "half-space solution on the profiles (two-point contact), each wheel's squeal "
                               "contact its patch of the largest normal force, as its equivalent ellipse, and "
                               "its next most loaded patch as its second patch (contact.second_patch, in the "
                               "stability and the time domain); hertz, one Hertz ellipse per wheel"),
    "curving_histories": Field("bool", default=True,
                               doc="contacts_from curving: run each curving by the RK4 path from rest (its "
                                   "integration.solver rk4), whose settling histories draw Figure 3-21 and each "
                                   "curving's Figures 3-17 and 3-20; false: each curving scenario's own solver "
                                   "(default Newton, well under a second: a network study's choice). The steady "
                                   "states are the same"),
    "plots": Field("bool", default=True,
                   doc="draw squeal_table.png, bogie_example.png and curving_comparison.png; false: the tables and "
                       "the report without them (a network study's choice: it draws its own network.png)"),
    "contact_table": Field("str", nullable=True, default=None,
                           doc="a curving-results file (kind: curving_results, the layout of "
                               "components/data/thesis_curving_results.yaml) relative to this file; null: the "
                               "thesis' Tables 7-1/7-2 shipped with the package"),
    "squeal": SQUEAL,
    "variants": ListOf(Section({
        "name": Field("str", required=True),
        "frictions": Field("floats", nullable=True, minimum=0.0, exclusive_minimum=True, maximum=1.0, max_items=100,
                           doc="friction levels it applies to (null: all)"),
        "set": Section({}, open=True, doc="overrides PATH: VALUE on the contact cases"),
    }), max_items=1000, doc="e.g. wheel damping x10 / x50 (Table 7-5), falling ratio 0.1 (Table 7-6)"),
    "example": Section({
        "curve": Field("str", nullable=True, doc="curving scenario of the bogie example figure "
                                                 "(Figures 7-1/7-2); null: the first curve"),
        "friction": Field("float", nullable=True, minimum=0.0, exclusive_minimum=True, maximum=1.0,
                          doc="its friction level; null: the first"),
    }, doc="the case drawn contact by contact"),
})


@dataclass(frozen=True)
class ContactTable:
    """Tabulated contacts (contacts_from: table): {(R, V, mu0): {contact: row}} and where they come from."""

    source: str
    rows: dict


if TYPE_CHECKING:
    from cosim.input.records import BogieStudyFields  # its fields, for type checkers (records.pyi)
else:
    BogieStudyFields = record_class(BOGIE_SQUEAL_SCHEMA, "BogieStudyFields", __name__)


@dataclass(frozen=True)
class BogieStudy(BogieStudyFields):
    """A validated bogie squeal study: the fields of BOGIE_SQUEAL_SCHEMA as attributes
    (``study.squeal.falling_ratio``), and what the loader derives from the file."""

    file: str = ""
    curve_paths: tuple = ()             # the curving scenarios, absolute
    curve_overrides: dict = dc_field(default_factory=dict)     # --set on a curving scenario run as a study
    contact_rows: ContactTable | None = None


def load_bogie_squeal(path, overrides: dict | None = None, contacts_from: str | None = None) -> BogieStudy:
    """A validated bogie squeal study; a curving scenario becomes a study of that one curve.
    contacts_from ("curving" or "table") overrides the study's field of that name."""

    path = Path(path)
    doc = read_yaml(path)
    kind = doc.data.get("kind") if isinstance(doc.data, dict) else None
    if kind == "curving":
        cur = load_curving(path, overrides)
        study = {"title": f"Bogie squeal: {cur.title}", "source": cur.source, "kind": "bogie_squeal",
                 "curves": [path.name], "frictions": [cur.curve.friction], "contact_model": cur.contact.model}
        if contacts_from is not None:
            study["contacts_from"] = contacts_from
        d = validate(YamlDocument(study, doc.lines, doc.file), BOGIE_SQUEAL_SCHEMA)
        curve_overrides = dict(overrides or {})
    else:
        if kind != "bogie_squeal":
            raise InputError("not a bogie squeal study (kind: bogie_squeal) nor a curving scenario "
                             "(kind: curving)", file=str(path), field="kind")
        d = validate(apply_overrides(doc, {**(overrides or {}), **({"contacts_from": contacts_from}
                                                                   if contacts_from is not None else {})}),
                     BOGIE_SQUEAL_SCHEMA)
        curve_overrides = {}
    if not d["curves"]:
        raise doc.error(("curves",), "must name at least one curving scenario")
    curve_paths = []
    for i, c in enumerate(d["curves"]):
        p = (path.parent / c).resolve()
        if not p.exists():
            raise doc.error(("curves", i), f"curving scenario not found: {c}")
        load_curving(p)      # errors name that file
        curve_paths.append(p)
    ex = d["example"]
    if ex["curve"] is not None and ex["curve"] not in d["curves"]:
        raise doc.error(("example", "curve"), f"must be one of the curves ({', '.join(d['curves'])})")
    if ex["friction"] is not None and ex["friction"] not in d["frictions"]:
        raise doc.error(("example", "friction"), f"must be one of the frictions {d['frictions']}")
    names = [v["name"] for v in d["variants"]]
    if len(set(names)) != len(names) or "base" in names:
        raise doc.error(("variants",), "variant names must be unique and not 'base'")
    rows = _contact_rows(d, path, doc) if d["contacts_from"] == "table" else None
    return typed(BOGIE_SQUEAL_SCHEMA, d, BogieStudy, file=str(path), curve_paths=tuple(curve_paths),
                 curve_overrides=curve_overrides, contact_rows=rows)


def _contact_rows(study: dict, path: Path, doc) -> ContactTable:
    """The contact table, its rows as data: {(R, V, mu0): {contact: row}} (the columns of Tables 7-1/7-2)."""
    if study["contact_table"] is None:
        table, where = read_shipped("thesis_curving_results.yaml"), "the thesis' Tables 7-1/7-2"
    else:
        p = (path.parent / study["contact_table"]).resolve()
        if not p.exists():
            raise doc.error(("contact_table",), f"contact table not found: {study['contact_table']}")
        table, where = read_yaml(p).data, str(p)
    if not isinstance(table, dict) or table.get("kind") != "curving_results":
        raise doc.error(("contact_table",), f"{where} is not a curving-results file (kind: curving_results)")
    return ContactTable(where, curving_results_contacts(table, where))


__all__ = ["DEFAULT_SQUEAL_THRESHOLD_DBA", "CONTACT_NAMES", "SQUEAL", "BOGIE_SQUEAL_SCHEMA", "load_bogie_squeal"]
