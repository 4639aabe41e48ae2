"""``taperchain sweep``: grid parsing, validation, results, parallel runs, resuming after SIGKILL."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from discrete.problem import problem_of
from discrete.solver import solve
from taperchain.sweeps.engine import run_sweep
from taperchain.sweeps.grid import parse_axis
from taperchain.sweeps.table import read_table
from taperchain.cli import main as cli
from taperchain.errors import SceneError
from taperchain.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]


# --------------------------------------------------------------------------
# Grid syntax


def test_float_ranges_include_stop_and_carry_no_binary_noise():
    key, values = parse_axis("chain.taper=0:0.10:0.01")
    assert key == "chain.taper"
    # exact decimals: 0.07 is the double nearest 0.07, not 7*0.01 = 0.07000000000000001
    assert values == [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]
    assert parse_axis("contact.restitution=0:0.3:0.1")[1] == [0.0, 0.1, 0.2, 0.3]
    # stop not on a step: the range ends at the last step below it
    assert parse_axis("chain.taper=0:0.25:0.1")[1] == [0.0, 0.1, 0.2]


def test_integer_ranges_lists_and_toml_lists():
    assert parse_axis("chain.grains=3:20")[1] == list(range(3, 21))
    assert parse_axis("chain.grains=3:11:4")[1] == [3, 7, 11]
    assert parse_axis("chain.material=SiC,Ti6Al4V")[1] == ["SiC", "Ti6Al4V"]
    assert parse_axis('walls.tail=["rigid", "none"]')[1] == ["rigid", "none"]
    assert parse_axis("contact.exponent=2, 2.5 ,3")[1] == [2, 2.5, 3]


@pytest.mark.parametrize("grid, key, words", [
    ("chain.grain=3:5", "chain.grain", "did you mean 'chain.grains'"),
    ("chains.grains=3:5", "chains", "unknown section"),
    ("chain.taper=0:0.1", "chain.taper", "needs a step"),
    ("chain.grains=3:x", "chain.grains", "start:stop"),
    ("chain.grains=5:3", "chain.grains", "step"),
    ("chain.grains=3:9:0", "chain.grains", "non-zero"),
    ("chain.kind=simple:decorated", "chain.kind", "numeric key"),
    ("chain.taper=", "chain.taper", "no values"),
])
def test_bad_grid_syntax_is_a_scene_error(grid, key, words):
    with pytest.raises(SceneError) as info:
        parse_axis(grid)
    assert info.value.key == key and words in str(info.value)


@pytest.mark.parametrize("args, words", [
    (["--grid", "chain.grain=3:5"], "chain.grain: unknown key"),
    (["--grid", "contact.restitution=0:1.2:0.4"], "contact.restitution: must be in [0.0, 1.0)"),
    (["--grid", "chain.grains=3:6", "--set", "chain.kind=decorated"], "chain.grains: must be odd"),
    (["--grid", "chain.grains=0,5"], "chain.grains: must be in [1, 100000]"),
    (["--grid", "chain.taper=0,0.1", "--grid", "chain.taper=0.2"], "appears in two --grid"),
    (["--grid", "chain.material=SiC", "--seed-materials"], "chain.material"),
])
def test_bad_grid_points_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, args, words):
    out = tmp_path / "out" / "s.csv"
    assert cli(["sweep", *args, "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------
# Results

GRID = [("chain.grains", [2, 5, 9]), ("chain.taper", [0.0, 0.05]), ("contact.restitution", [0.0, 0.1])]


def test_rows_are_the_single_chain_solver_with_seed_materials_and_a_sidecar(tmp_path):
    out, summary = run_sweep(load_scene(), GRID, tmp_path / "s.csv", workers=1, seed_materials=True,
                             command=["taperchain", "sweep", "(test)"])
    header, rows = read_table(out)
    assert summary["points"] == len(rows) == 12 and summary["ran"] == 12
    col = {name: i for i, name in enumerate(header)}
    assert [int(r[col["point"]]) for r in rows] == list(range(12))   # grid order, first axis slowest
    for r in rows:
        w = float(r[col["contact.restitution"]])
        material = "SiC" if w > 0 else "Ti6Al4V"   # seed §1.3.2
        assert r[col["chain.material"]] == material
        ref = solve(load_scene(overrides=[f"chain.grains={r[col['chain.grains']]}",
                                          f"chain.taper={r[col['chain.taper']]}",
                                          f"contact.restitution={w}", f'chain.material="{material}"']))
        # same kernel arithmetic (test_batch.py): equal to rounding
        assert float(r[col["E_K"]]) == pytest.approx(ref.observables.E_K, rel=1e-12)
        assert float(r[col["F_out_kN"]]) == pytest.approx(ref.observables.F_out_kN, rel=1e-12)
        if problem_of(ref.scene).single_impact:   # the single run goes on to its cap for the impact observables
            assert ref.cost.steps >= int(r[col["steps"]])
        else:
            assert int(r[col["steps"]]) == ref.cost.steps
        assert float(r[col["dt_us"]]) == ref.cost.dt_us
    meta = json.loads((tmp_path / "s.json").read_text())
    assert meta["command"] == ["taperchain", "sweep", "(test)"] and meta["complete"]
    assert set(meta["versions"]) == {"python", "numpy", "numba", "taperchain"}


def test_parallel_run_writes_the_same_table_as_a_serial_one(tmp_path):
    serial, _ = run_sweep(load_scene(), GRID, tmp_path / "a.csv", workers=1)
    parallel, _ = run_sweep(load_scene(), GRID, tmp_path / "b.csv", workers=2)
    assert serial.read_text() == parallel.read_text()


def test_an_existing_table_of_another_sweep_is_not_touched(tmp_path):
    out, _ = run_sweep(load_scene(), GRID[:1], tmp_path / "s.csv", workers=1)
    before = out.read_text()
    with pytest.raises(SceneError, match="another sweep"):
        run_sweep(load_scene(), GRID[:2], out, workers=1)
    assert out.read_text() == before


# --------------------------------------------------------------------------
# Resuming

SLOW = ["--grid", "chain.grains=8:30", "--grid", "chain.taper=0:0.1:0.02", "--grid", "contact.restitution=0,0.05",
        "--set", "run.contact_time_fraction=0.0001", "--workers", "1"]


def _sweep_command(out):
    return [sys.executable, "-m", "taperchain.cli", "sweep", *SLOW, "--out", str(out)]


def _lines(path):
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def test_resume_after_sigkill_loses_nothing_and_duplicates_nothing(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    killed = tmp_path / "killed.csv"
    proc = subprocess.Popen(_sweep_command(killed), env=env, cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while _lines(killed) < 1 + 12 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = _lines(killed) - 1
    assert 0 < partial < 23 * 6 * 2, "the sweep was not killed half-way"
    with open(killed, "ab") as fh:   # what a kill in the middle of a write leaves
        fh.write(b"123,8,0.0,0.05,simple,0.5")

    resumed = subprocess.run(_sweep_command(killed), env=env, cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert "already done" in resumed.stdout and f"{partial} already done" in resumed.stdout
    clean = tmp_path / "clean.csv"
    assert cli(["sweep", *SLOW, "--out", str(clean)]) == 0
    header, rows = read_table(killed)
    points = [int(r[0]) for r in rows]
    assert points == list(range(23 * 6 * 2))           # none lost, none twice, grid order
    assert killed.read_text() == clean.read_text()      # bit for bit the clean run
    assert json.loads((tmp_path / "killed.json").read_text())["complete"]


def test_sweep_over_mpi_ranks_equals_serial(tmp_path):
    # the same engine the FEM uses: mpi4py.futures workers on ranks of the venv's MPICH
    import json
    import subprocess
    import sys
    from pathlib import Path

    grid = ["--grid", "chain.grains=3:6", "--grid", "chain.taper=0:0.1:0.05"]
    mpirun = [str(Path(sys.executable).with_name("mpiexec")), "-n", "2"]
    subprocess.run(mpirun + [sys.executable, "-m", "mpi4py.futures", "-m", "taperchain.cli", "sweep", *grid,
                             "--out", str(tmp_path / "mpi.csv")], check=True, capture_output=True, timeout=300)
    subprocess.run([sys.executable, "-m", "taperchain.cli", "sweep", *grid, "--workers", "1",
                    "--out", str(tmp_path / "serial.csv")], check=True, capture_output=True, timeout=300)
    assert (tmp_path / "mpi.csv").read_bytes() == (tmp_path / "serial.csv").read_bytes()
    assert json.loads((tmp_path / "mpi.json").read_text())["last_run"]["workers"] == "mpi"
