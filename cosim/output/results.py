"""One results folder per run, every file written atomically (temporary name, then rename)."""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from cosim.version import __version__


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


_MODE = 0o666 & ~_umask()


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, _MODE)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _jsonable(x):
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return _jsonable(dataclasses.asdict(x))       # a typed scenario record
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.floating | float):
        v = float(x)
        return v if np.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def versions(fmu_files=()) -> dict:
    out = {"package": __version__, "python": platform.python_version()}
    for mod in ("numpy", "scipy", "numba", "fmpy"):
        try:
            out[mod] = __import__(mod).__version__
        except Exception:  # noqa: BLE001 - version reporting must not fail a run
            out[mod] = None
    out["fmus"] = {str(p): file_sha256(Path(p)) for p in fmu_files}
    return out


#: what a results folder holds: full (plots, report.html, arrays as NPZ, CSV and MAT) or compact (the
#: summary and the arrays as NPZ: the cases of a large study, docs/cluster.md)
OUTPUTS = ("full", "compact")


class ResultsFolder:
    """Write the files of one run into ``out_dir`` (``outputs``: one of OUTPUTS)."""

    def __init__(self, out_dir, scenario=None, outputs: str = "full"):
        if outputs not in OUTPUTS:
            raise ValueError(f"outputs must be one of {', '.join(OUTPUTS)} (got {outputs!r})")
        self.compact = outputs == "compact"
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.started = time.time()
        self.files: list[str] = []
        if scenario is not None:
            self.write_text("scenario.yaml", scenario.text)

    def path(self, name: str) -> Path:
        return self.dir / name

    def write_bytes(self, name: str, data: bytes) -> Path:
        p = self.path(name)
        _atomic_write_bytes(p, data)
        if name not in self.files:
            self.files.append(name)
        return p

    def write_text(self, name: str, text: str) -> Path:
        return self.write_bytes(name, text.encode("utf-8"))

    def write_json(self, name: str, data) -> Path:
        return self.write_text(name, json.dumps(_jsonable(data), indent=2) + "\n")

    def write_csv(self, name: str, header: list[str], rows) -> Path | None:
        """An array as CSV (not in a compact folder: the NPZ has it)."""
        if self.compact:
            return None
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(header)
        for r in np.asarray(rows):
            w.writerow([f"{v:.10g}" for v in r])
        return self.write_text(name, buf.getvalue())

    def write_records(self, name: str, records: list[dict]) -> list[str]:
        """A CSV of mappings (one row each, columns in order of first appearance; nested values are
        left out). Returns the columns."""
        cols = []
        for r in records:
            for k, v in r.items():
                if k not in cols and not isinstance(v, dict):
                    cols.append(k)
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(cols)
        for r in records:
            w.writerow([r.get(k, "") for k in cols])
        self.write_text(name, buf.getvalue())
        return cols

    def write_npz(self, name: str, **arrays) -> Path:
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        return self.write_bytes(name, buf.getvalue())

    def write_mat(self, name: str, **arrays) -> Path | None:
        """Arrays as MATLAB file (not in a compact folder: the NPZ has them)."""
        if self.compact:
            return None
        from scipy.io import savemat

        buf = io.BytesIO()
        savemat(buf, arrays)
        return self.write_bytes(name, buf.getvalue())

    def save_figure(self, name: str, fig) -> Path | None:
        """A figure as PNG (a compact folder draws none)."""
        if self.compact:
            import matplotlib.pyplot as plt

            plt.close(fig)
            return None
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=130, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
        return self.write_bytes(name, buf.getvalue())

    def write_summary(self, summary: dict, complete: bool = True, reason: str | None = None,
                      fmu_files=()) -> Path:
        s = dict(summary)
        s["complete"] = bool(complete)
        if reason is not None:
            s["reason"] = reason
        s["versions"] = versions(fmu_files)
        s["wall_time_s"] = time.time() - self.started
        s["files"] = sorted(set(self.files) | {"summary.json"} | (set() if self.compact else {"report.html"}))
        path = self.write_json("summary.json", s)
        if not self.compact:
            from cosim.output.report import write_report

            write_report(self)
        return path


__all__ = ["file_sha256", "versions", "OUTPUTS", "ResultsFolder"]
