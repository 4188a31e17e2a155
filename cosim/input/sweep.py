"""Sweep files for `cosim sweep SWEEP.yaml` (cosim/studies/sweep.py runs them): one base scenario, a grid
of field values and named cases, the analyses of every case and what each case folder keeps."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from components.io.errors import InputError
from components.io.schema import Field, ListOf, Section, record_class, typed, validate
from components.io.yamlio import read_yaml
from cosim.input.bogie import DEFAULT_SQUEAL_THRESHOLD_DBA
from cosim.outputs import OUTPUTS

SWEEP_SCHEMA = Section({
    "title": Field("str", required=True),
    "base": Field("str", required=True, doc="the base scenario, relative to the sweep file"),
    "analyses": Field("any", default=["stability"], doc="list of stability, run, curve"),
    "grid": Section({}, open=True, doc="field path: list of values (all combinations)"),
    "cases": ListOf(Section({"name": Field("str", required=True), "set": Section({}, open=True)}),
                    doc="named cases, each a set of overrides"),
    "set": Section({}, open=True, doc="overrides for every case"),
    "map": Section({"x": Field("str", nullable=True), "y": Field("str", nullable=True)}, doc="squeal-map axes"),
    "case_outputs": Field("str", default="full", choices=OUTPUTS,
                          doc="full: every case folder with its plots, report and arrays (NPZ, CSV, MAT); compact: "
                              "summary.json and NPZ arrays only (large studies: about 1 MB and a few seconds less "
                              "per case, docs/cluster.md)"),
    "case_sounds": Field("bool", default=False, doc="write sound.wav (docs/sound.md) into the run folder of every "
                                                    "squealing case"),
    "squeal_threshold_dBA": Field("float", default=DEFAULT_SQUEAL_THRESHOLD_DBA, unit="dB(A)",
                                  doc="a case with a run squeals above this SPL if it does not decay "
                                      "(cosim/analyses/verdict.py)"),
})
#: the analyses a sweep's cases can run (cosim/studies/executor.py runs them by name)
ANALYSES = ("stability", "run", "curve")


@dataclass(frozen=True)
class Sweep(record_class(SWEEP_SCHEMA, "SweepFields", __name__)):
    """A validated sweep file: the fields of SWEEP_SCHEMA as attributes, the base scenario's path."""

    file: str = ""
    base_path: str = ""


def load_sweep(path: str | Path) -> Sweep:
    doc = read_yaml(path)
    if not isinstance(doc.data, dict):
        raise InputError("a sweep file must be a mapping", file=str(path))
    d = validate(doc, SWEEP_SCHEMA)
    an = d["analyses"]
    if isinstance(an, str):
        an = [an]
    if not isinstance(an, list) or not an or any(a not in ANALYSES for a in an):
        raise doc.error(("analyses",), f"must be a list of {', '.join(ANALYSES)} (got {an!r})")
    d["analyses"] = an
    for k, v in d["grid"].items():
        if not isinstance(v, list) or not v:
            raise doc.error(("grid", k), "must be a non-empty list of values")
    base = Path(path).parent / d["base"]
    if not base.exists():
        raise doc.error(("base",), f"base scenario not found: {d['base']}")
    return typed(SWEEP_SCHEMA, d, Sweep, file=str(path), base_path=str(base.resolve()))


__all__ = ["SWEEP_SCHEMA", "ANALYSES", "Sweep", "load_sweep"]
