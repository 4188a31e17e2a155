"""The typed results of the Python API (cosim/api.py): frozen dataclasses read from an analysis' summary.

Each result holds the answer as typed fields (the verdict, frequencies, levels, the results folder) and the
summary it was read from (``result.summary``, the dict that summary.json holds); it is a read-only mapping
of that summary too, so that ``cosim.run(...)["spl_dba"]`` reads the same value as ``.spl_dba``.
Nothing here computes: every value is the analysis' own (docs/python-api.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True, eq=False)
class Result(Mapping):
    """A summary (``summary``) and the folder it was written to (``folder``), read as a mapping."""

    summary: dict
    folder: Path

    def __getitem__(self, key):
        return self.summary[key]

    def __iter__(self):
        return iter(self.summary)

    def __len__(self) -> int:
        return len(self.summary)

    @property
    def report(self) -> Path:
        """The results' report page."""
        return self.folder / "report.html"


@dataclass(frozen=True)
class Verdict:
    """One answer (cosim/analyses/verdict.py): ``squeals`` True / False, None when there is no answer (a run too
    short for a level, a diverged run, a run still growing below the threshold at its end); ``text`` the line the
    command prints; ``criterion`` in words."""

    squeals: bool | None
    text: str
    criterion: str

    @classmethod
    def of(cls, verdict: dict | None) -> Verdict:
        v = verdict or {}
        return cls(v.get("squeal"), v.get("text", "no verdict: not analysed"), v.get("criterion", ""))

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class RunResult(Result):
    """A time-domain run (`cosim run`): its verdict, the dominant line of the wheel's spectrum (frequency, wheel
    mode, direction), the A-weighted SPL at the receiver and where that level was read (``level_from``)."""

    verdict: Verdict
    dominant_frequency_hz: float | None
    dominant_mode: str | None
    dominant_direction: str | None
    spl_dba: float | None
    level_from: str | None
    response: str | None
    growth_rate_per_s: float | None
    simulated_s: float

    @classmethod
    def of(cls, summary: dict, folder) -> RunResult:
        s = summary
        return cls(s, Path(folder), Verdict.of(s.get("verdict")), s.get("dominant_frequency_hz"),
                   s.get("dominant_mode"), s.get("dominant_direction"), s.get("spl_dba"), s.get("level_from"),
                   s.get("response"), s.get("growth_rate_per_s"), s.get("simulated_s", 0.0))

    @property
    def spectra_csv(self) -> Path:
        """The amplitude spectra of the last window: frequency_hz, then one column per velocity [m/s]."""
        return self.folder / "spectra.csv"

    def spectra(self) -> tuple:
        """(frequency [Hz], {signal: amplitude [m/s]}) of spectra.csv, e.g. ``"wheel.velocity_lateral"``."""
        import numpy as np

        with open(self.spectra_csv) as fh:
            names = fh.readline().strip().split(",")
        data = np.loadtxt(self.spectra_csv, delimiter=",", skiprows=1, ndmin=2)
        return data[:, 0], {name: data[:, i] for i, name in enumerate(names) if i > 0}


@dataclass(frozen=True)
class Mode:
    """A frequency where an eigenlocus crosses the positive real axis, its loop gain (the modulus there) and the
    nearest wheel mode."""

    frequency_hz: float
    loop_gain: float
    mode: str | None

    @classmethod
    def of(cls, entry: dict) -> Mode:
        return cls(entry["frequency_hz"], entry["loop_gain"], entry.get("mode"))


@dataclass(frozen=True)
class StabilityResult(Result):
    """The frequency-domain stability (`cosim stability`): the unstable modes (crossings beyond 1), the largest
    loop gain, the generalised Nyquist count, and ``stable`` when that count finds no unstable pole."""

    verdict: Verdict
    unstable: tuple[Mode, ...]
    max_gain: Mode | None
    nyquist_unstable_count: int
    stable: bool

    @classmethod
    def of(cls, summary: dict, folder) -> StabilityResult:
        s = summary
        mg = s.get("max_gain") or {}
        n = s["nyquist_unstable_count"]
        return cls(s, Path(folder), Verdict.of(s.get("verdict")), tuple(Mode.of(u) for u in s["unstable"]),
                   Mode.of(mg) if mg.get("loop_gain") else None, n, n == 0)

    @property
    def largest_loop_gain(self) -> float:
        """The largest loop gain where an eigenlocus crosses the positive real axis (0 when none crosses)."""
        return self.max_gain.loop_gain if self.max_gain else 0.0


@dataclass(frozen=True)
class CurvingResult(Result):
    """The steady-state curving (`cosim curving`): the residual, the roll balance, and per contact of the leading
    bogie the columns of Tables 7-1/7-2 (``contacts[name][column]``)."""

    residual_max_N: float
    roll_balance: bool
    contacts: Mapping
    steady_state: Mapping

    @classmethod
    def of(cls, summary: dict, folder) -> CurvingResult:
        s = summary
        return cls(s, Path(folder), s["residual_max_N"], bool(s["roll_balance"]), s["contacts"], s["steady_state"])


@dataclass(frozen=True)
class WheelVerdict:
    """One wheel of a bogie study as the verdict table shows it (text cells, "-" where none); ``curve`` and
    ``friction`` are set when the study has more than one curve or friction."""

    wheel: str
    squeals: str
    frequency: str
    mode: str
    direction: str
    spl: str
    why: str
    curve: str | None = None
    friction: str | None = None


@dataclass(frozen=True)
class BogieResult(Result):
    """The bogie squeal study (`cosim bogie-squeal`): its verdict and one verdict row per wheel."""

    verdict: Verdict
    wheels: tuple[WheelVerdict, ...]
    n_squeal: int
    failed: tuple

    @classmethod
    def of(cls, summary: dict, folder) -> BogieResult:
        s = summary
        rows = s["verdict"]["table"]["rows"]
        several = len(s["verdict"]["table"]["columns"]) > 7
        wheels = tuple(WheelVerdict(*r[2:], curve=r[0], friction=r[1]) if several else WheelVerdict(*r) for r in rows)
        return cls(s, Path(folder), Verdict.of(s["verdict"]), wheels, s["n_squeal"], tuple(s["failed"]))


@dataclass(frozen=True)
class MitigationResult(Result):
    """A mitigation of one contact (`cosim mitigate`): the linear-stability threshold of the lever (None when the
    scenario is stable as it is, or never stable over the range) with the side that is stable, and the
    audible-squeal threshold of the time domain (None when not confirmed or not found)."""

    lever: str
    field: str
    current_value: float
    current_stable: bool
    threshold: float | None
    stable_side: str | None
    never_stable: bool
    squeal_threshold: float | None
    text: str

    @classmethod
    def of(cls, summary: dict, folder) -> MitigationResult:
        s = summary
        return cls(s, Path(folder), s["lever"], s["field"], s["current_value"], bool(s["current_stable"]),
                   s["threshold"], s["stable_side"], bool(s["never_stable"]),
                   (s.get("audible_squeal") or {}).get("threshold"), s["linear_stability_text"])


@dataclass(frozen=True)
class ContactThreshold:
    """One contact of a bogie mitigation: its linear-stability and audible-squeal thresholds (None: none)."""

    case: str
    contact: str
    friction: float | None
    status: str
    threshold: float | None
    stable_side: str | None
    squeal_threshold: float | None


@dataclass(frozen=True)
class BogieMitigationResult(Result):
    """`cosim mitigate` on every wheel of a bogie study: one threshold row per contact, and the table as text."""

    lever: str
    field: str
    thresholds: tuple[ContactThreshold, ...]
    failed: tuple
    text: str

    @classmethod
    def of(cls, summary: dict, folder) -> BogieMitigationResult:
        s = summary
        rows = tuple(ContactThreshold(c["id"], c["contact"], c.get("friction"), c["status"],
                                      c.get("mitigate.threshold"), c.get("mitigate.stable_side"),
                                      c.get("mitigate.squeal_threshold"))
                     for c in s["cases"])
        return cls(s, Path(folder), s["lever"], s["field"], rows, tuple(s["failed"]), s.get("table_text", ""))


__all__ = ["Result", "Verdict", "RunResult", "Mode", "StabilityResult", "CurvingResult", "WheelVerdict",
           "BogieResult", "MitigationResult", "ContactThreshold", "BogieMitigationResult"]
