"""`cosim export SCENARIO --ssp FILE.ssp`: the scenario's coupled system as an SSP archive (cosim/analyses/
ssp_export.py), and `cosim run FILE.ssp` (cosim/analyses/ssp.py): an SSP run through our master
(docs/fmu-interface.md, "The coupled system as SSP")."""

from __future__ import annotations

from pathlib import Path

from components.io.errors import InputError
from cosim.cli_args import AnalysisError, parse_sets, results_folder, scenario_file, subcommand


def is_ssp(arg) -> bool:
    """A `cosim run` argument that names an SSP archive (by its extension)."""
    return str(arg).lower().endswith(".ssp")


def cmd_export(args) -> int:
    from cosim.analyses.ssp_export import export_ssp
    from cosim.input.scenario import Scenario

    target = Path(args.ssp)
    if not is_ssp(target):
        raise InputError("an SSP archive's name ends in .ssp", field="--ssp", file=str(target))
    if target.is_dir():
        raise InputError("is a folder: give the file to write", field="--ssp", file=str(target))
    sc = Scenario.load(scenario_file(args.scenario), overrides=parse_sets(args.set))
    sizes = export_ssp(sc, target)
    if not args.quiet:
        print(f"{target}: {len(sizes)} entries, {sum(sizes.values()) / 2**20:.1f} MiB unpacked")
        for name, size in sizes.items():
            print(f"  {name}  ({size} bytes)")
    return 0


def run_ssp_command(args, until) -> int:
    """`cosim run FILE.ssp` (cosim/cli.py's cmd_run hands an SSP over here)."""
    from cosim.analyses.ssp import run_ssp
    from cosim.analyses.time_domain import RunFailed, summary_text

    if args.set:
        raise InputError("an SSP's parameters are its .ssv's: --set does not apply (export the scenario again "
                         "with --set)", field="--set")
    if not Path(args.scenario).is_file():
        raise InputError("SSP file not found", file=str(args.scenario))
    out = Path(args.out) if args.out else Path("results") / f"{Path(args.scenario).stem}-run"
    blocks = "native" if args.native else None
    try:
        with results_folder(out, "run") as work:
            s = run_ssp(args.scenario, work, blocks=blocks, duration=args.duration, until=until,
                        max_duration=args.max_duration, quiet=args.quiet, plots=not args.no_plots)
    except RunFailed as exc:
        raise AnalysisError(f"{exc.reason} (partial results in {out})") from None
    if not args.quiet:
        print(summary_text(s, out))
    return 0


def parser_export(sub):
    ex = subcommand(sub, "export", "write the scenario's coupled system (wheel, rail, contact FMUs) as an SSP archive",
                    cmd_export, "write the scenario's coupled system as an SSP 1.0 archive: SystemStructure.ssd (the "
                    "components, their connectors with units, the connections with the sign flips as linear "
                    "transformations), the FMUs under resources/, their parameter values as a .ssv, and the scenario "
                    "(the analysis settings of `cosim run FILE.ssp`); docs/fmu-interface.md")
    ex.add_argument("scenario", help="scenario YAML file (docs/scenarios.md), or the name of a shipped one "
                    "(`cosim scenarios`)")
    ex.add_argument("--ssp", required=True, metavar="FILE.ssp", help="the SSP archive to write (replaced if it "
                    "exists)")
    ex.add_argument("--set", action="append", metavar="PATH=VALUE",
                    help="override a scenario field, e.g. contact.friction.mu0=0.4")


__all__ = ["is_ssp", "cmd_export", "run_ssp_command", "parser_export"]
