"""Zip archives read without trusting them (an FMU, an SSP): their entries checked before anything is unpacked,
and the bytes counted while unpacking. Each caller words the refusal for its own kind of archive
(cosim/master/fmu_block.py, cosim/input/ssp.py) from :class:`ArchiveRefused`."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path, PurePosixPath

#: the reasons of ArchiveRefused
ESCAPES, RATIO, TOTAL, OVERSIZE = "escapes", "ratio", "total", "oversize"


class ArchiveRefused(Exception):
    """An archive refused at its entry ``info`` (a zipfile.ZipInfo) for ``reason``: ESCAPES (its name leaves the
    archive's folder), RATIO (compressed beyond the limit), TOTAL (the entries up to it unpack to more than the
    limit) or OVERSIZE (it unpacked to more than its header says, or past the limit)."""

    def __init__(self, reason: str, info: zipfile.ZipInfo):
        super().__init__(f"{info.filename}: {reason}")
        self.reason, self.info = reason, info


def _escapes(name: str) -> bool:
    root = PurePosixPath("/__archive__")
    target = PurePosixPath(os.path.normpath(root / name))
    return name.startswith(("/", "\\")) or (target != root and root not in target.parents)


def check_entries(infos, *, max_ratio: float, ratio_min_bytes: int, max_bytes: int) -> None:
    """Refuse (ArchiveRefused) an entry that escapes the archive's folder, one of more than ``ratio_min_bytes``
    compressed more than ``max_ratio``:1, and the entry at which the sizes summed pass ``max_bytes``."""
    total = 0
    for info in infos:
        if _escapes(info.filename):
            raise ArchiveRefused(ESCAPES, info)
        if info.file_size > ratio_min_bytes and info.file_size > max_ratio * max(info.compress_size, 1):
            raise ArchiveRefused(RATIO, info)
        total += info.file_size
        if total > max_bytes:
            raise ArchiveRefused(TOTAL, info)


def extract_entries(path, infos, dest, max_bytes: int) -> None:
    """Unpack the checked entries ``infos`` of the archive ``path`` into ``dest``, counting the bytes written: an
    entry whose resolved target leaves ``dest`` (ESCAPES), or that unpacks to more than its header says or past
    ``max_bytes`` in all (OVERSIZE), stops it (the caller removes ``dest``). Zip and OS errors propagate."""
    dest = Path(dest)
    root = dest.resolve()
    for info in infos:
        target = (dest / info.filename).resolve()
        if root != target and root not in target.parents:
            raise ArchiveRefused(ESCAPES, info)
    written = 0
    with zipfile.ZipFile(path) as z:
        for info in infos:
            target = (dest / info.filename).resolve()
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            with z.open(info) as src, open(target, "wb") as out:
                entry = 0
                while chunk := src.read(2**20):
                    entry += len(chunk)
                    written += len(chunk)
                    if entry > info.file_size or written > max_bytes:
                        raise ArchiveRefused(OVERSIZE, info)
                    out.write(chunk)


__all__ = ["ESCAPES", "RATIO", "TOTAL", "OVERSIZE", "ArchiveRefused", "check_entries", "extract_entries"]
