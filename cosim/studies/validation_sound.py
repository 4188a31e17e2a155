"""The validation's check that the sound file is the band level's prediction (docs/validation.md, "The sound
file against the band level"; docs/sound.md), from the stored runs of the validation work folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from components.acoustics.radiation import a_weighting_db, total_level_db
from components.acoustics.sound import P_REF
from cosim.analyses.acoustics import band_pressure_gains, file_level_dba, wheel_sound
from cosim.input.scenario import Scenario
from cosim.studies.criteria import run_squeals


def stored_velocities(npz: Path):
    """(t, wheel lateral, wheel normal contact velocity) of a run's stored time histories."""
    z = np.load(npz)
    names = [str(n) for n in z["names"]]
    return (z["t"], z["y"][:, names.index("wheel.velocity_lateral")], z["y"][:, names.index("wheel.velocity_normal")])


def sound_file_levels(out_dir) -> list[tuple]:
    """(case, dominant, spl_dba from the bands, LAeq of sound.wav, axial part alone, radial part alone [dB(A)]) for
    every squealing run of the validation (parametric, twin disc, bogie): the file is the same prediction as
    the band level (docs/sound.md). Read from each run's stored time histories and scenario."""
    rows = []
    out = Path(out_dir)
    runs = sorted((out / "cases").glob("*/run")) + sorted(out.glob("bogie*/cases/*/run"))
    for run in runs:
        s = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else None
        npz = run / "time_histories.npz"
        if s is None or not npz.exists() or run.parent.name.startswith("sens_"):
            continue
        if not run_squeals(s.get("spl_dba"), s.get("stable")):
            continue
        sc = Scenario.load(run / "scenario.yaml")
        t, lat, ver = stored_velocities(npz)
        bands = wheel_sound(sc, t, lat, ver)["bands"]
        weight = a_weighting_db(np.asarray(bands["centre_hz"]))
        gains = band_pressure_gains(sc, float(np.median(np.diff(t))))
        parts = []
        for kind in ("axial", "radial"):
            gain = gains[kind]
            ms = np.asarray(bands[f"{kind}_mean_square_m2_s2"])
            parts.append(total_level_db(10 * np.log10(np.maximum(gain * ms, 1e-300) / P_REF ** 2) + weight))
        study = run.parent.parent.parent                 # out (a validation case) or out/<bogie study>
        label = run.parent.name if study == out else f"{study.name}: {run.parent.name}"
        rows.append((label, f"{s['dominant_frequency_hz']:.0f} Hz {s.get('dominant_mode') or ''}".strip(),
                     s["spl_dba"], file_level_dba(sc, t, lat, ver), *parts))
    return rows


def sound_file_section(out_dir) -> list[str]:
    rows = sound_file_levels(out_dir)
    if not rows:
        return []
    worst = max(abs(r[3] - r[2]) for r in rows)
    lines = ["", "## The sound file against the band level", "",
             f"Every squealing run above ({len(rows)}, the bogie cases included): the A-weighted level of its "
             "one-third-octave bands (`spl_dba`, Appendix G) and the A-weighted Leq of its `sound.wav` over the "
             "same last 0.5 s, measured back through the IEC A-filter. The axial and radial parts of the radiation "
             "combine by power in both (docs/sound.md); the columns `axial` and `radial` are each part alone. Largest "
             f"difference {worst:.2f} dB; what is left is the band method's A-weighting at the band centre against "
             "the filter's at the line.", "",
             "| run | dominant | SPL (bands) | sound.wav LAeq | difference | axial alone | radial alone |",
             "|---|---|---|---|---|---|---|"]
    def level(x):
        return f"{x:.1f} dB(A)" if x > -50.0 else "-"

    lines += [f"| {c} | {dom} | {level(spl)} | {level(wav)} | {wav - spl:+.2f} dB | {level(a)} | {level(r)} |"
              for c, dom, spl, wav, a, r in rows]
    return lines


__all__ = ["stored_velocities", "sound_file_levels", "sound_file_section"]
