"""``taperchain compare DIR_A DIR_B``: the head-particle velocity of two runs (comparisons/head_velocity.py).

This front-end checks the two run folders before the comparison reads them:
each must be a directory holding a UTF-8 ``head_velocity.csv`` with the
header ``t_us,v_m_s`` and at least two rows of finite numbers, times
increasing. Anything else is a one-line error naming the file (exit 2).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

from taperchain.errors import SceneError


def add_arguments(parser) -> None:
    from comparisons import head_velocity

    head_velocity.add_arguments(parser)


def check_run_folder(directory: str | Path, name: str) -> None:
    """SceneError naming ``name`` (DIR_A / DIR_B) unless ``directory`` holds a readable head_velocity.csv."""
    folder = Path(directory)
    if not folder.exists():
        raise SceneError(name, f"{folder} does not exist (a folder written by taperchain run --out)")
    if not folder.is_dir():
        raise SceneError(name, f"{folder} is not a directory (a folder written by taperchain run --out)")
    path = folder / "head_velocity.csv"
    if not path.is_file():
        raise SceneError(name, f"no head_velocity.csv in {folder} (write one with taperchain run --out DIR)")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SceneError(name, f"{path}: not a text (UTF-8) file") from None
    except OSError as exc:
        raise SceneError(name, f"{path}: cannot be read ({exc.strerror})") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows or rows[0] != ["t_us", "v_m_s"]:
        raise SceneError(name, f"{path}: the header must be t_us,v_m_s")
    previous = -math.inf
    for number, row in enumerate(rows[1:], start=2):
        try:
            t, v = (float(x) for x in row)
        except ValueError:
            raise SceneError(name, f"{path}, line {number}: not two numbers ({','.join(row)!r})") from None
        if not (math.isfinite(t) and math.isfinite(v)):
            raise SceneError(name, f"{path}, line {number}: not finite")
        if t <= previous:
            raise SceneError(name, f"{path}, line {number}: times must increase")
        previous = t
    if len(rows) < 3:
        raise SceneError(name, f"{path}: needs at least two samples")


def main(args) -> int:
    from comparisons import head_velocity

    for option, value in (("--window-us", args.window_us), ("--v0-m-s", args.v0_m_s)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise SceneError(option, f"must be a finite number > 0 (got {value:g})")
    check_run_folder(args.a, "DIR_A")
    check_run_folder(args.b, "DIR_B")
    if args.v0_m_s is None and (Path(args.a) / "scene.toml").exists():
        from taperchain.model.scene import load_scene

        try:
            load_scene(Path(args.a) / "scene.toml")
        except SceneError as exc:
            raise SceneError("DIR_A", f"{Path(args.a) / 'scene.toml'}: {exc}") from None
    return head_velocity.main(args)
