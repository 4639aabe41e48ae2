"""Writing results: whole files or nothing, units in every column name.

:func:`staged_directory` collects a run's files in a hidden sibling folder and
moves them into place only when the run finished, so bad input or a crash
never leaves partial output; each file is replaced atomically (``os.replace``).
A target that cannot be created is a one-line error naming ``--out``.
"""
from __future__ import annotations

import contextlib
import csv
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .errors import SceneError


@contextlib.contextmanager
def staged_directory(target: str | Path):
    """Yield a temporary folder; on success its files replace those in ``target``."""
    target = Path(target)
    parent = target.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        if target.exists() and not target.is_dir():
            raise NotADirectoryError(f"{target} exists and is not a directory")
        stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    except OSError as exc:
        raise SceneError("--out", f"cannot write into {target}: {exc.strerror or exc}") from None
    try:
        yield stage
        target.mkdir(parents=True, exist_ok=True)
        for item in sorted(stage.iterdir()):
            os.replace(item, target / item.name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> None:
    """A CSV whose header is the column names (which carry the units)."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    tmp = Path(str(path) + ".part")
    with open(tmp, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        writer.writerows(data.tolist())
    os.replace(tmp, path)


def atomic_write_text(path: str | Path, text: str) -> None:
    tmp = Path(str(path) + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)
