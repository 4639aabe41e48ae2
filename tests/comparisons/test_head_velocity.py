"""Head-velocity comparison of two runs (the metric of seed Fig. 4.4)."""
import json

import pytest

from taperchain.cli import main

FIG_4_4 = ["--set", "chain.grains=5", "--set", "chain.taper=0.07", "--set", "run.duration_us=200",
           "--set", "outputs.interval_us=0.1"]


def run(tmp_path, name, *walls):
    out = tmp_path / name
    assert main(["run", *FIG_4_4, *walls, "--out", str(out)]) == 0
    return str(out)


def test_identical_runs_differ_by_nothing(tmp_path, capsys):
    a = run(tmp_path, "a")
    assert main(["compare", a, a, "--out", str(tmp_path / "c")]) == 0
    assert json.loads((tmp_path / "c" / "comparison.json").read_text())["rms_difference_over_v0"] == 0.0


def test_boundary_mismatch_of_the_seeds_fig_4_4_dominates(tmp_path, capsys):
    # walls (the seed's discrete runs) against free ends (its ALEGRA runs), same chain:
    # the head grain rebounds off the head wall after ~64 µs; over 150 µs that alone is
    # an RMS difference of 0.45 v0 (measured), 15× the 3 % the FEM comparison must meet
    walls = run(tmp_path, "walls")
    free = run(tmp_path, "free", "--set", "walls.head=none", "--set", "walls.tail=none")
    assert main(["compare", walls, free, "--out", str(tmp_path / "c")]) == 0
    eps = json.loads((tmp_path / "c" / "comparison.json").read_text())["rms_difference_over_v0"]
    assert eps == pytest.approx(0.45, abs=0.01)
    # before the head wall matters the two agree: over the first 50 µs the difference is tiny
    assert main(["compare", walls, free, "--window-us", "50", "--out", str(tmp_path / "d")]) == 0
    early = json.loads((tmp_path / "d" / "comparison.json").read_text())["rms_difference_over_v0"]
    assert early < 1e-3


@pytest.mark.parametrize("argv, phrase", [
    (["--window-us", "500"], "longer than the runs"),
    (["--window-us", "0"], "> 0 (got 0)"),
    (["--v0-m-s", "-1"], "> 0 (got -1"),
])
def test_bad_comparison_input(tmp_path, capsys, argv, phrase):
    a = run(tmp_path, "a")
    capsys.readouterr()
    assert main(["compare", a, a, *argv, "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and phrase in err[0]
    assert not (tmp_path / "c").exists()
