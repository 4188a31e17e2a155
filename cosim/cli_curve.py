"""The commands on one curve: `cosim curving`, `cosim bogie-squeal` and (cosim/cli.py) `cosim mitigate`, each
from a file or from the curve's options (``--radius --speed --cant-deg --friction ...``).

The options stand for the fields of a curving scenario (CURVING_OPTIONS; defaults and domains are the fields',
cosim/input/curving.py). `cosim curving` runs the scenario they make; `cosim bogie-squeal` and `cosim mitigate`
write it as a file into the results folder and run the shipped Class 158 study
(scenarios/bogie_squeal_class158.yaml) on that one curve at that friction, without its variants: the curving,
then the four contacts of the leading bogie, then the verdict per wheel. The study file they run is kept
beside the results (``study.yaml``): `cosim bogie-squeal OUT/study.yaml` runs it again.
"""

from __future__ import annotations

from pathlib import Path

from components.io.errors import InputError
from components.io.yamlio import read_yaml
from cosim.cli_args import (
    AnalysisError,
    Given,
    curving_field,
    number,
    parse_sets,
    results_folder,
    scenario_file,
    subcommand,
    worker_options,
)
from cosim.input.curve_study import CURVE_FIELDS, SHIPPED_STUDY, VEHICLE_NAMES
from cosim.input.curve_study import write_curve_study as write_study

#: the help of the curve's options (``--radius``: keyword ``radius`` of CURVE_FIELDS, cosim/input/curve_study.py)
CURVE_HELP = {
    "vehicle": "vehicle of Table D-1: the Class 158 or the Wickens column",
    "radius": "curve radius [m] (right-hand curve); needed without a scenario",
    "speed": "vehicle speed [m/s]; needed without a scenario",
    "cant_deg": "track cant [deg]",
    "friction": "wheel/rail friction coefficient mu0",
    "rail_inclination": "rail inclination 1:N",
    "wheel_profile": "measured wheel profile, a CSV, MiniProf .whl or SIMPACK .prw file relative to the current "
                     "folder (docs/contact-geometry.md); none: S1002",
    "rail_profile": "measured rail head profile, a CSV, MiniProf .ban or SIMPACK .prr file relative to the current "
                    "folder; none: UIC 60",
    "settle": "seconds of RK4 from rest before the Newton iteration (--solver rk4)",
    "solver": "newton: the steady state by Newton from the track centre; rk4: RK4 from rest first, with the "
              "settling history and its figures (Figures 3-17, 3-20)",
    "contact_model": "contact model: Hertz ellipses or the non-Hertzian patches",
}
#: the options of a curve without a scenario: option -> (field of the curving scenario, help); their defaults and
#: domains are the fields' (cosim/input/curving.py), none is required but the curve's radius and speed
CURVING_OPTIONS = {"--" + key.replace("_", "-"): (field, CURVE_HELP[key]) for key, field in CURVE_FIELDS.items()}
#: what a profile option left out stands for
NOMINAL_PROFILES = {"track.wheel_profile": "S1002", "track.rail_profile": "UIC 60"}
#: older names of options, still accepted
ALIASES = {"--rail-inclination": ("--inclination",)}


def _dest(option: str) -> str:
    return option[2:].replace("-", "_")


def add_curve_options(parser, with_scenario: str) -> None:
    """The curve's options on a command's parser; ``with_scenario``: what an option given with a scenario
    file does (said in its help)."""
    for option, (path, help_) in CURVING_OPTIONS.items():
        spec = curving_field(path)
        if spec.choices:
            kind = {"choices": spec.choices}
        elif spec.kind in ("float", "int"):
            kind = {"type": number(option_field=spec)}
        else:
            kind = {"metavar": "FILE"}
        default = "" if spec.default is None else " (default without a scenario: %(default)s)"
        parser.add_argument(option, *ALIASES.get(option, ()), default=spec.default, action=Given,
                            help=f"{help_}{default}; {with_scenario}", **kind)


def given_fields(args) -> dict:
    """{curving field: value} of the curve's options given on the command line."""
    return {CURVING_OPTIONS[o][0]: getattr(args, _dest(o)) for o in CURVING_OPTIONS
            if _dest(o) in getattr(args, "given", ())}


def curve_fields(args, command: str) -> dict:
    """{curving field: value} of every curve option (the defaults for those not given); InputError when the
    curve is not given."""
    fields = {path: getattr(args, _dest(option)) for option, (path, _) in CURVING_OPTIONS.items()}
    missing = [option for option, (path, _) in CURVING_OPTIONS.items()
               if fields[path] is None and curving_field(path).required]
    if missing:
        example = {"curving": "curving_R150_V6", "bogie-squeal": SHIPPED_STUDY}.get(command, "curving_R150_V6")
        raise InputError(f"needed without a scenario: give the curve (--radius, --speed) or a scenario, e.g. "
                         f"`cosim {command} {example}`", field=", ".join(missing))
    for option in ("--wheel-profile", "--rail-profile"):
        name = fields[CURVING_OPTIONS[option][0]]
        if name is not None and not Path(name).is_file():
            raise InputError(f"profile file not found: {name}", field=option)
    return fields


def curving_values_text(curving, given, command: str = "curving") -> str:
    """The line a command on the curve's options prints before it runs: each option's value in the curving
    scenario it runs, the ones not given marked as defaults (so that no value is used unsaid)."""
    parts = []
    for option, (path, _) in CURVING_OPTIONS.items():
        value = curving
        for key in path.split("."):
            value = getattr(value, key)
        if value is None:                 # a measured profile not given: the nominal one
            value = NOMINAL_PROFILES[path]
        text = f"{value:g}" if isinstance(value, int | float) else str(value)
        parts.append(f"{option} {text}" + ("" if _dest(option) in given else " (default)"))
    return f"{command} with " + ", ".join(parts)


def cmd_curving(args) -> int:
    from cosim.analyses.curving import NoEquilibrium, run_curving, summary_text
    from cosim.input.curving import curving_from_fields, load_curving

    if args.scenario:
        curving = load_curving(scenario_file(args.scenario), {**given_fields(args), **parse_sets(args.set)})
        default_out = f"results/{Path(args.scenario).stem}"
    else:
        curving = curving_from_fields(curve_fields(args, "curving"))
        default_out = f"results/curving-{args.vehicle}-R{args.radius:g}-V{args.speed:g}-mu{args.friction:g}"
    out = Path(args.out or default_out)
    if not args.quiet and not args.scenario:          # a scenario file says its own values
        print(curving_values_text(curving, getattr(args, "given", ())), flush=True)
    try:
        with results_folder(out, "curving") as work:
            s = run_curving(curving, work)
    except NoEquilibrium as exc:         # the settling history is in place, marked incomplete
        raise AnalysisError(f"{exc}; the settling history is in {out}") from None
    if not args.quiet:
        print(summary_text(s, out))
    return 0 if s["roll_balance"] else 1


def curve_out(args, prefix: str) -> Path:
    """The default results folder of a command on the curve's options."""
    return Path(args.out or f"results/{prefix}-{args.vehicle}-R{args.radius:g}-V{args.speed:g}-cant{args.cant_deg:g}"
                            f"-mu{args.friction:g}")


def refuse_options_with_file(args) -> None:
    """A study file and the curve's options do not go together (the file names its curves)."""
    given = [o for o in CURVING_OPTIONS if _dest(o) in getattr(args, "given", ())]
    if args.scenario and given:
        raise InputError("the curve's options are for a run without a study or scenario file (the file names its "
                         "curves; change one with --set)", field=", ".join(given))


def write_curve_study(args, folder: Path, command: str) -> Path:
    """Write the curving scenario of the curve's options and the study of it (cosim/input/curve_study.py) into
    ``folder``; returns the study file."""
    from cosim.input.curving import curving_document

    return write_study(curving_document(curve_fields(args, command)), folder, f"`cosim {command}` from its options")


def print_curve_values(args, study, command: str) -> None:
    """The curve the options made (each value, defaults marked), before the run."""
    from cosim.input.curving import load_curving

    if not args.quiet:
        print(curving_values_text(load_curving(study.curve_paths[0]), getattr(args, "given", ()), command),
              flush=True)


def cmd_bogie_squeal(args) -> int:
    from cosim.input.bogie import load_bogie_squeal
    from cosim.studies.bogie_squeal import run_bogie_squeal, summary_text

    refuse_options_with_file(args)
    if args.scenario:
        study = load_bogie_squeal(scenario_file(args.scenario), parse_sets(args.set), contacts_from=args.contacts_from)
        out = Path(args.out or f"results/{Path(args.scenario).stem}-bogie-squeal")
    else:
        curve_fields(args, "bogie-squeal")             # the curve given, before the results folder is made
        out = curve_out(args, "bogie-squeal")
    with results_folder(out, "bogie_squeal", replace=False) as work:
        if not args.scenario:
            study = load_bogie_squeal(write_curve_study(args, Path(work), "bogie-squeal"), parse_sets(args.set),
                                      contacts_from=args.contacts_from)
            print_curve_values(args, study, "bogie-squeal")
        s = run_bogie_squeal(study, work, scheduler=args.scheduler, workers=args.workers, quiet=args.quiet)
    if not args.quiet:
        print(summary_text(s, out))
    return 0 if not s["failed"] else 1


def parser_curving(sub):
    cv = subcommand(sub, "curving", "steady-state curving of the 17-DOF vehicle (Tables 7-1/7-2)", cmd_curving,
                    "the steady state of Eq 3.21 by Newton (or RK4 from rest first, --solver rk4); per contact of "
                    "the leading bogie the columns of Tables 7-1/7-2")
    cv.add_argument("scenario", nargs="?", help="a curving scenario (kind: curving), or a shipped one by name; "
                    "without it the options below")
    cv.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override a scenario field")
    add_curve_options(cv, "with a scenario it overrides the scenario's")
    cv.add_argument("--out", help="results folder (default results/<scenario>, without one "
                    "results/curving-<vehicle>-R<radius>-V<speed>-mu<friction>)")


def _study_text() -> str:
    """The squeal model the curve's options are run with: the shipped study's (said in --help)."""
    from cosim.analyses.time_domain import study_run_text
    from scenarios import shipped_scenario

    sq = read_yaml(shipped_scenario(SHIPPED_STUDY)).data["squeal"]
    return (f"the squeal model of {SHIPPED_STUDY} (falling ratio {sq['falling_ratio']:g}, kappa "
            f"{sq['saturation_coefficient']:g}, {study_run_text(sq.get('set'))}, squeal "
            f"above {sq['squeal_threshold_dBA']:g} dB(A) at 7.5 m and not decaying; change with --set "
            "squeal.FIELD=VALUE)")


def parser_bogie_squeal(sub):
    bs = subcommand(sub, "bogie-squeal", "squeal of the four wheels of the leading bogie on curves (Tables 7-4 to 7-6)",
                    cmd_bogie_squeal, "curving -> four contacts as squeal cases -> stability, time domain and SPL per "
                    "wheel, on Dask, and the verdict per wheel; re-running resumes. Without a file: the curve of the "
                    f"options below, with {_study_text()}")
    bs.add_argument("scenario", nargs="?", help="a bogie squeal study (kind: bogie_squeal) or one curving scenario, "
                    "or a shipped one by name; without it the curve's options below")
    bs.add_argument("--out", help="results folder (default results/<file>-bogie-squeal, without one "
                    "results/bogie-squeal-<vehicle>-R<radius>-V<speed>-cant<cant>-mu<friction>)")
    bs.add_argument("--set", action="append", metavar="PATH=VALUE", help="override a field of the file (of the "
                    "study made from the options without one, e.g. squeal.falling_ratio=0.1)")
    bs.add_argument("--contacts-from", choices=("curving", "table"), default=None,
                    help="curving: contacts from our steady-state curving (default of the study); table: from "
                         "the study's contact_table (default the thesis' Tables 7-1/7-2), no curving run")
    add_curve_options(bs, "only without a file")
    worker_options(bs)


__all__ = ["CURVE_HELP", "CURVING_OPTIONS", "NOMINAL_PROFILES", "VEHICLE_NAMES", "ALIASES", "SHIPPED_STUDY",
           "add_curve_options",
           "given_fields", "curve_fields", "curving_values_text", "cmd_curving", "curve_out",
           "refuse_options_with_file", "write_curve_study", "print_curve_values", "cmd_bogie_squeal", "parser_curving",
           "parser_bogie_squeal"]
