"""The Python API (docs/python-api.md): the commands as functions that return typed results (cosim/api_results.py).

``import cosim`` exposes these functions; each loads its analysis when called (so that importing the package
loads none, cosim/__init__.py). Every function writes the same results folder as its command and returns the
answer as a frozen dataclass: the verdict, frequencies, levels, the folder, and the summary it was read from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from cosim.api_results import (
    BogieMitigationResult,
    BogieResult,
    CurvingResult,
    MitigationResult,
    Result,
    RunResult,
    StabilityResult,
)

if TYPE_CHECKING:
    from cosim.input.bogie import BogieStudy
    from cosim.input.curving import CurvingScenario
    from cosim.input.scenario import Scenario

#: what error messages name as the "file" of a curve made by :func:`curve`
CURVE_SOURCE = "cosim.curve()"


def _shipped_path(name: str) -> Path:
    from components.io.errors import InputError
    from scenarios import shipped_scenario, shipped_scenario_names

    path = shipped_scenario(name)
    if path is None:
        raise InputError(f"no shipped scenario {name!r}; the shipped ones: {', '.join(shipped_scenario_names())}",
                         field="name")
    return path


def _file(path_or_name) -> Path:
    """A scenario file: a path that exists, else a shipped scenario by name."""
    p = Path(path_or_name)
    return p if p.is_file() else _shipped_path(str(path_or_name))


def shipped(name: str, overrides: Mapping | None = None) -> Scenario:
    """A contact scenario shipped with the package, by name (``cosim scenarios`` lists them), with ``overrides``
    ({dotted field: value}, checked as on loading) applied; a file they name (``wheel.definition``, ...) is
    relative to the current folder, as with ``--set``."""
    from cosim.input.overrides import user_overrides
    from cosim.input.scenario import Scenario

    return Scenario.load(_shipped_path(name), overrides=user_overrides(dict(overrides)) if overrides else None,
                         origin="overrides")


def _scenario(scenario) -> Scenario:
    from cosim.input.scenario import Scenario

    return scenario if isinstance(scenario, Scenario) else Scenario.load(_file(scenario))


def run(scenario: Scenario | str | Path, out_dir, **options) -> RunResult:
    """The time-domain co-simulation (`cosim run`) of a scenario (or a scenario file, or a shipped name) into
    ``out_dir``; ``options`` those of cosim.analyses.time_domain.run_time_domain (duration, until,
    max_duration, blocks "native" | "fmu", quiet, plots, ...)."""
    from cosim.analyses.time_domain import run_time_domain

    return RunResult.of(run_time_domain(_scenario(scenario), out_dir, **options), out_dir)


def stability(scenario: Scenario | str | Path, out_dir, **options) -> StabilityResult:
    """The frequency-domain stability analysis (`cosim stability`) into ``out_dir``; ``options`` those of
    cosim.analyses.stability.run_stability (plots, density)."""
    from cosim.analyses.stability import run_stability

    return StabilityResult.of(run_stability(_scenario(scenario), out_dir, **options), out_dir)


def friction_characteristic(scenario: Scenario | str | Path, out_dir, **options) -> Result:
    """The friction characteristic (steady creep/friction curves) of a scenario's contact (`cosim friction`)."""
    from cosim.analyses.friction_characteristic import run_friction_characteristic

    return Result(run_friction_characteristic(_scenario(scenario), out_dir, **options), Path(out_dir))


@dataclass(frozen=True)
class Curve:
    """A curve given by its fields (:func:`curve`): ``fields`` {dotted field of the curving scenario: value}
    as given, ``document`` the validated curving scenario they make (the schema's defaults for the rest)."""

    fields: Mapping
    document: Mapping

    def scenario(self) -> CurvingScenario:
        """The curving scenario (cosim.input.curving), measured profiles read."""
        from cosim.input.curving import curving_from_fields

        return curving_from_fields(dict(self.fields), CURVE_SOURCE)


def curve(radius: float, speed: float, **options) -> Curve:
    """A curve without a scenario file, as `cosim curving --radius R --speed V ...` makes it: ``radius`` [m],
    ``speed`` [m/s] and any of cant_deg, friction, vehicle ("class158" | "wickens"), rail_inclination (1:N),
    wheel_profile, rail_profile (profile files), settle [s], solver ("newton" | "rk4"), contact_model ("hertz" |
    "non_hertzian"); the others
    take the curving scenario's defaults (docs/scenarios.md)."""
    from cosim.input.curve_study import CURVE_FIELDS
    from cosim.input.curving import curving_document

    unknown = sorted(set(options) - set(CURVE_FIELDS))
    if unknown:
        raise TypeError(f"curve() got unknown option(s) {', '.join(unknown)}; its options: {', '.join(CURVE_FIELDS)}")
    given = {"radius": radius, "speed": speed, **options}
    fields = {CURVE_FIELDS[k]: v for k, v in given.items() if v is not None}
    return Curve(fields, curving_document(fields, CURVE_SOURCE))


def curving(curve_or_scenario: Curve | CurvingScenario | str | Path, out_dir) -> CurvingResult:
    """The steady-state curving (`cosim curving`) of a :func:`curve`, a curving scenario or its file into
    ``out_dir``; cosim.analyses.curving.NoEquilibrium when the Newton iteration finds no steady state."""
    from cosim.analyses.curving import run_curving
    from cosim.input.curving import CurvingScenario, load_curving

    c = curve_or_scenario
    if isinstance(c, Curve):
        c = c.scenario()
    elif not isinstance(c, CurvingScenario):
        c = load_curving(_file(c))
    return CurvingResult.of(run_curving(c, out_dir), out_dir)


def _study(study, out: Path, overrides, made_by: str, contacts_from: str | None = None) -> BogieStudy:
    """A bogie study: as given, of a file (a study or a curving scenario), or of a curve (the shipped Class 158
    study on it, written into ``out``, cosim/input/curve_study.py)."""
    from cosim.input.bogie import BogieStudy, load_bogie_squeal
    from cosim.input.curve_study import write_curve_study

    if isinstance(study, BogieStudy):
        return study
    if isinstance(study, Curve):
        out.mkdir(parents=True, exist_ok=True)
        path = write_curve_study(dict(study.document), out, made_by)
    else:
        path = _file(study)
    return load_bogie_squeal(path, dict(overrides or {}), contacts_from=contacts_from)


def bogie_squeal(study: Curve | BogieStudy | str | Path, out_dir, *, overrides: Mapping | None = None,
                 contacts_from: str | None = None, scheduler: str | None = None, workers: int | None = None,
                 quiet: bool = True) -> BogieResult:
    """The squeal of the four wheels of the leading bogie (`cosim bogie-squeal`) on Dask into ``out_dir``: of a
    :func:`curve` (the shipped Class 158 study on it), a bogie study or its file, or a curving scenario file;
    ``overrides`` of the study's fields (e.g. {"contacts": ["leading_inner"]}); re-running resumes."""
    from cosim.studies.bogie_squeal import run_bogie_squeal

    out = Path(out_dir)
    s = _study(study, out, overrides, "cosim.bogie_squeal(cosim.curve(...))", contacts_from)
    return BogieResult.of(run_bogie_squeal(s, out, scheduler=scheduler, workers=workers, quiet=quiet), out)


def _is_contact_scenario(target) -> bool:
    from components.io.yamlio import read_yaml
    from cosim.input.bogie import BogieStudy
    from cosim.input.scenario import Scenario

    if isinstance(target, Scenario):
        return True
    if isinstance(target, Curve | BogieStudy):
        return False
    path = _file(target)
    return path.suffix not in (".yaml", ".yml") or (read_yaml(path).data or {}).get("kind") not in ("bogie_squeal",
                                                                                                   "curving")


def mitigate(target, lever: str, out_dir, *, value_range=None, confirm: bool = True,
             overrides: Mapping | None = None, scheduler: str | None = None, workers: int | None = None,
             quiet: bool = True) -> MitigationResult | BogieMitigationResult:
    """The least change of ``lever`` ("damping" | "friction") that stops a contact squealing (`cosim mitigate`),
    into ``out_dir``: of a contact scenario (or its file) a MitigationResult; of a :func:`curve`, a bogie study
    or a curving scenario file, every wheel of the leading bogie on Dask, a BogieMitigationResult.
    ``value_range`` (low, high) of the lever; ``confirm``: the audible-squeal threshold in the time domain too."""
    out = Path(out_dir)
    if _is_contact_scenario(target):
        from cosim.input.overrides import user_overrides
        from cosim.studies.mitigation import run_mitigation

        sc = _scenario(target)
        sc = sc.with_overrides(user_overrides(dict(overrides)), origin="overrides") if overrides else sc
        return MitigationResult.of(run_mitigation(sc, lever, out, value_range=value_range, confirm=confirm,
                                                  quiet=quiet), out)
    from cosim.studies.bogie_mitigation import run_bogie_mitigation

    s = _study(target, out, overrides, "cosim.mitigate(cosim.curve(...))")
    return BogieMitigationResult.of(run_bogie_mitigation(s, lever, out, value_range=value_range, scheduler=scheduler,
                                                         workers=workers, quiet=quiet, confirm=confirm), out)


__all__ = ["CURVE_SOURCE", "shipped", "run", "stability", "friction_characteristic", "Curve", "curve", "curving",
           "bogie_squeal", "mitigate"]
