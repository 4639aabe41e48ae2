"""The bad-input corpus: malformed scenes (tests/data/bad/) and command lines (tests/data/bad_argv.toml)
for every subcommand. Each gives one line on stderr naming the key, option or file, exit status 2, no
traceback, nothing on stdout, and writes nothing anywhere (the scratch folder, which is also the
working directory, and the data folder are unchanged)."""
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from taperchain.cli import COMMANDS, main
from taperchain.errors import shown_down

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
BAD = DATA / "bad"
CASES = tomllib.loads((DATA / "bad_argv.toml").read_text())["case"]


def tree(folder: Path) -> list:
    """Every path under ``folder`` with its size and modification time."""
    return sorted((str(p.relative_to(folder)), p.stat().st_size if p.is_file() else -1, p.stat().st_mtime_ns)
                  for p in folder.rglob("*"))


def scratch(tmp_path: Path) -> dict:
    (tmp_path / "file.txt").write_text("a regular file, not a folder\n")
    (tmp_path / "empty_dir").mkdir()
    return {"bad": str(BAD), "tmp": str(tmp_path), "file": str(tmp_path / "file.txt"),
            "dir": str(tmp_path / "empty_dir"), "missing": str(tmp_path / "missing.toml"),
            "run": str(BAD / "run_ok")}


def expand(argv, places) -> list[str]:
    return [a.format(**places) for a in argv]


def test_the_corpus_is_large_and_covers_every_subcommand():
    assert len(CASES) >= 60
    assert len(list(BAD.glob("*.toml"))) >= 40
    commands = {c["argv"][0] for c in CASES}
    assert set(COMMANDS) <= commands


@pytest.mark.parametrize("case", CASES, ids=[" ".join(c["argv"]).replace("{bad}/", "")[:70] for c in CASES])
def test_bad_input_is_one_line_exit_2_nothing_written(case, tmp_path, monkeypatch, capsys):
    places = scratch(tmp_path)
    monkeypatch.chdir(tmp_path)
    before, data_before = tree(tmp_path), tree(BAD)
    code = main(expand(case["argv"], places))
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("taperchain: error: "), lines[0]
    assert case["expect"] in lines[0], lines[0]
    assert "Traceback" not in err and out == ""
    assert tree(tmp_path) == before, "something was written"
    assert tree(BAD) == data_before


SUBPROCESS = [["run", "{bad}/binary.toml"], ["sweep", "--grid", "chain.grains=20:3"], ["figures", "--only", "9.9"],
              ["accuracy", "--out", "{file}"], ["bench", "--part", "fem", "--hard-cases"], ["mesh", "{bad}/mesh.msh"],
              ["compare", "{run}", "{bad}/run_garbage"], ["run", "--bogus"]]


@pytest.mark.parametrize("argv", SUBPROCESS, ids=[a[0] for a in SUBPROCESS])
def test_the_console_entry_point_says_one_line_and_exits_2(argv, tmp_path):
    places = scratch(tmp_path)
    before = tree(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "taperchain.cli", *expand(argv, places)], capture_output=True,
                          text=True, cwd=tmp_path, env=os.environ | {"PYTHONPATH": str(ROOT)})
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("taperchain: error: ")
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    assert tree(tmp_path) == before


def test_a_scene_file_that_cannot_be_read_is_named(tmp_path, capsys):
    # a FIFO would block a naive reader forever; an unreadable path is named, not a traceback
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)
    assert main(["run", str(fifo)]) == 2
    err = capsys.readouterr().err
    assert "not a regular file" in err and str(fifo) in err and len(err.strip().splitlines()) == 1
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    assert main(["run", str(loop)]) == 2
    err = capsys.readouterr().err
    assert "loop.toml" in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("x", [4.997, 4.9995, 4.95, 9.9999, 0.019127, 0.0191, 0.00412, 999.96, 5.0, 1e-300, 1.7e308])
def test_a_number_set_against_a_bound_above_it_is_never_printed_above_itself(x):
    """shown_down, for "puts 4.99 elements …; needs ≥ 5" and "h ≤ 0.0191 mm": never above x, and within one unit
    of its last digit (3 significant digits)."""
    text = shown_down(x)
    assert float(text) <= x
    assert x - float(text) <= 1.0001e-2 * x
