"""Contacts beyond the nearest neighbour (gaps.py): watched only where possible, stopped where they close."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from discrete import gaps
from discrete.problem import problem_of
from discrete.solver import solve, solve_many
from taperchain.errors import BreakdownError
from taperchain.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
TINY = ["chain.kind=decorated", "chain.grains=21", "chain.taper=0.05", "chain.interstitial=0.02"]


def scene(*overrides):
    return load_scene(overrides=list(overrides))


def stopped_run(s, **kw):
    """The run up to the stop that a closing gap raises (BreakdownError carries it)."""
    with pytest.raises(BreakdownError) as info:
        solve(s, **kw)
    return info.value.run, info.value


@pytest.mark.parametrize("overrides", [
    [], ["chain.grains=20", "chain.taper=0"], ["chain.material=SiC", "contact.restitution=0.05"],
    ["chain.kind=decorated", "chain.grains=21", "chain.taper=0.1", "chain.interstitial=0.3"],
    ["walls.preload_kN=1"], ["impact.velocity_m_s=100"],
])
def test_the_energy_bound_keeps_the_watch_out_of_ordinary_scenes(overrides):
    # δ ≤ (2E/a)^(1/n) on every contact rules out a closing gap: those kernels are compiled as before
    assert not problem_of(scene(*overrides)).watch_gaps


def test_the_watch_is_compiled_where_the_bound_allows_a_closing_gap():
    assert problem_of(scene("chain.kind=decorated", "chain.grains=21", "chain.taper=0.05",
                            "chain.interstitial=0.05")).watch_gaps
    assert problem_of(scene(*TINY)).watch_gaps


def test_tiny_interstitials_stop_the_run_with_the_grains_the_time_and_the_reason():
    # f = 0.02 at 10 m/s: the 5 mm head grain squeezes the first interstitial (r = 0.06 mm) to nothing
    r, error = stopped_run(scene(*TINY, "outputs.interval_us=0.0005"), series=("positions",))
    stopped = r.details["stopped"]
    assert error.t_us == stopped["t_us"] and error.where == "grain 1 and grain 3"
    assert stopped["contact"] == [1, 3]
    assert stopped["step"] == r.cost.steps
    assert stopped["t_us"] == pytest.approx(r.cost.steps * r.cost.dt_us)
    assert 5.0 < stopped["t_us"] < 30.0                            # measured 12.49 µs
    (message,) = r.warnings
    assert "grains 1 and 3 overlap" in message and "grain 2" in message and "µs" in message
    assert r.observables.E_K is None                             # it stopped before the tail's first peak
    # the output up to the stop is kept, and the recorded squeeze approaches 1 there
    u = r.series["positions"].values - r.chain.centres_mm[None, :]
    s = gaps.squeeze_ratio(r.chain, u)
    assert r.series["positions"].t_us[-1] == pytest.approx(stopped["t_us"], abs=0.0005)
    assert np.nanargmax(s[-1]) == 1 and 0.999 < np.nanmax(s) <= 1.0


def test_closing_speed_follows_self_similarity():
    # the seed's decorated chain N = 21, q_d = 0.1, f = 0.3: the squeeze of a 10 m/s run scales as v^(2/n),
    # so the gap first closes at v_c = 10·S_max^(−5/4) (measured 135 m/s); 1 % below it the run goes to its
    # first peaks, 1 % above it stops
    import importlib.util
    spec = importlib.util.spec_from_file_location("demo_gap_closure", ROOT / "examples" / "demo_gap_closure.py")
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    v_c = demo.closing_speed_m_s(demo.decorated(21, 0.1, 0.3))
    assert 100.0 < v_c < 200.0
    below, above = demo.decorated(21, 0.1, 0.3, 0.99 * v_c), demo.decorated(21, 0.1, 0.3, 1.01 * v_c)
    assert problem_of(below).watch_gaps and not demo.closes(below)
    assert demo.closes(above)


def test_a_wall_two_places_away_is_watched_too():
    # two grains, a small one at the tail: grain 1 reaches the tail wall through grain 2
    r, _ = stopped_run(scene("chain.kind=custom", "chain.radii_mm=[5.0, 0.03]"))
    assert r.details["stopped"]["contact"] == [1, "tail wall"]
    assert "grain 1 and the tail wall overlap" in r.warnings[0]


def test_solve_many_runs_watched_chains_through_the_single_chain_kernel():
    scenes = [scene(*TINY), scene()]
    runs = solve_many(scenes)     # a sweep point that breaks down gets no numbers, with the reason
    alone, error = stopped_run(scenes[0])
    assert runs[0].observables.E_K is None and str(error) in runs[0].warnings[0]
    assert alone.details["stopped"]["contact"] == [1, 3]
    assert runs[1].observables.E_K == pytest.approx(solve(scenes[1]).observables.E_K, rel=1e-12)


def test_the_cli_says_it_in_one_line_and_keeps_the_output(tmp_path):
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "taperchain.cli", "run", *sum((["--set", o] for o in TINY), []), "--out", str(out)]
    done = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("taperchain: error: the model breaks down at t = "), done.stderr
    assert "grains 1 and 3 overlap" in lines[0] and "Traceback" not in done.stderr
    assert (out / "head_velocity.csv").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"]["contact"] == [1, 3]
    assert done.returncode == 3   # a run that breaks down exits 3 (taperchain/cli.py), its output kept
