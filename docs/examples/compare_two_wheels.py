"""Run Case 1, plot its spectrum and compare the Class 158 wheel with a copy damped ten times more.

    python docs/examples/compare_two_wheels.py [OUT] [--duration S]

Writes into OUT (default results/compare_two_wheels): one results folder per wheel and analysis (run-*,
stability-*), spectrum.png (the wheel's lateral velocity spectrum of both runs) and comparison.json (the
typed results side by side). The time domain runs the compiled native blocks for a short time (0.2 s by
default: the vibration is still growing, so the level is that of a growing run, which the verdict says).
docs/python-api.md explains each call; tests/test_python_api.py runs this script.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import cosim

#: the damping of the second wheel, in multiples of the shipped wheel's (wheel.damping_factor)
DAMPING_MULTIPLE = 10.0


def compare(out: Path, duration: float) -> dict:
    """Both wheels: the stability and a short run of each, the spectrum plot; returns the comparison."""
    base = cosim.shipped("case01", {"time_domain.blocks": "native", "time_domain.duration_s": duration})
    damped = base.with_overrides({"wheel.damping_factor": DAMPING_MULTIPLE * base.wheel.damping_factor})
    wheels = {"Class 158": base, f"damping x{DAMPING_MULTIPLE:g}": damped}
    rows = {}
    runs = {}
    for i, (name, sc) in enumerate(wheels.items()):
        stab = cosim.stability(sc, out / f"stability-{i}", plots=False)      # a StabilityResult
        run = cosim.run(sc, out / f"run-{i}", quiet=True, plots=False, write_sound=False)   # a RunResult
        runs[name] = run
        rows[name] = {"damping_factor": sc.wheel.damping_factor,
                      "stable": stab.stable, "unstable_modes": [f"{m.mode} {m.frequency_hz:.0f} Hz" for m in
                                                                stab.unstable],
                      "largest_loop_gain": stab.largest_loop_gain,
                      "largest_loop_gain_mode": stab.max_gain.mode if stab.max_gain else None,
                      "squeals": run.verdict.squeals, "verdict": run.verdict.text,
                      "dominant_frequency_hz": run.dominant_frequency_hz, "dominant_mode": run.dominant_mode,
                      "spl_dba": run.spl_dba, "level_from": run.level_from}
        print(f"{name}: {stab.verdict}\n  {run.verdict}")
    plot_spectra(runs, out / "spectrum.png")
    comparison = {"duration_s": duration, "wheels": rows}
    (out / "comparison.json").write_text(json.dumps(comparison, indent=2) + "\n")
    return comparison


def plot_spectra(runs: dict, path: Path) -> None:
    """The wheel's lateral velocity spectrum of each run (the last window), its dominant line marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    peak = 0.0
    for name, run in runs.items():
        f, amplitude = run.spectra()
        lateral = amplitude["wheel.velocity_lateral"]
        line, = ax.semilogy(f, lateral, lw=0.9, label=f"{name}: {run.verdict.text.split(';')[0]}")
        peak = max(peak, float(lateral.max()))
        if run.dominant_frequency_hz:
            ax.axvline(run.dominant_frequency_hz, color=line.get_color(), ls=":", lw=0.8)
    ax.set_xlim(0, 5000)
    ax.set_ylim(peak * 1e-5, peak * 2)          # five decades below the largest line
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("wheel lateral velocity [m/s]")
    ax.set_title("Case 1: the Class 158 wheel and a copy damped ten times more")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="results/compare_two_wheels", help="output folder")
    parser.add_argument("--duration", type=float, default=0.2, help="seconds of time domain per run")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    compare(out, args.duration)
    print(f"spectrum: {out / 'spectrum.png'}; comparison: {out / 'comparison.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
