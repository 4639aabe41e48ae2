"""The batched kernel (discrete/batch.py) against the single-chain solver and the seed."""
import numpy as np
import pytest

from discrete.batch import W, solve_problems
from discrete.problem import problem_of
from discrete.solver import solve, solve_many
from taperchain.model.scene import load_scene

# One scene per row: chain kinds x restitution x walls x exponent x integrator,
# chosen so that every branch of the batched kernel is taken at least once.
CASES = [
    ("simple, lossless, elastic walls, Hertz", ["chain.grains=20", "chain.taper=0"]),
    ("simple tapered, lossy, rigid walls", ["chain.grains=12", "chain.taper=0.08", "contact.restitution=0.05",
                                            "walls.head=rigid", "walls.tail=rigid", 'chain.material="SiC"']),
    ("decorated, lossy, no tail wall", ["chain.kind=decorated", "chain.grains=9", "chain.taper=0.1",
                                        "chain.interstitial=0.3", "contact.restitution=0.1", "walls.tail=none"]),
    ("reversed, lossless, no head wall, n = 2.2", ["impact.end=small", "chain.grains=8", "chain.taper=0.05",
                                                   "walls.head=none", "contact.exponent=2.2"]),
    ("reversed, lossy, rigid tail, n = 2.2", ["impact.end=small", "chain.grains=6", "chain.taper=0.1",
                                              "contact.restitution=0.08", "walls.tail=rigid",
                                              "contact.exponent=2.2"]),
    ("simple, lossless, no walls, n = 3", ["chain.grains=7", "chain.taper=0.03", "walls.head=none",
                                           "walls.tail=none", "contact.exponent=3.0"]),
    ("simple, lossy, n = 2.5, other N in the same call", ["chain.grains=5", "chain.taper=0.02",
                                                          "contact.restitution=0.02"]),
    ("seed unloading switch", ["chain.grains=10", "chain.taper=0.06", "contact.restitution=0.1",
                               "contact.unloading_switch=seed"]),
    ("yoshida4, lossless", ["chain.grains=10", "chain.taper=0.04", "run.integrator=yoshida4"]),
    ("two grains", ["chain.grains=2", "chain.taper=0.1"]),
    ("one grain between walls", ["chain.grains=1"]),
    ("one grain, no tail wall: done at the first step", ["chain.grains=1", "walls.tail=none"]),
]


@pytest.fixture(scope="module")
def pairs():
    scenes = [load_scene(overrides=o) for _, o in CASES]
    outcomes, timing = solve_problems([problem_of(s) for s in scenes])
    return [(name, solve(s), o) for (name, _), s, o in zip(CASES, scenes, outcomes)], timing


def test_batch_equals_single_chain_kernel_to_rounding(pairs):
    # The batch does the single-chain kernel's floating-point operations in the
    # same order; what differs (SIMD contraction, contacts below 1e-24 of the
    # peak force left open) changes E_K, F_out, t_peak only at rounding level.
    results, _ = pairs
    for name, single, batch in results:
        if problem_of(single.scene).single_impact:   # runs on to its cap for the impact observables (model/impact.py)
            assert single.cost.steps >= batch.steps, name
        else:
            assert batch.steps == single.cost.steps, name
        assert batch.dt_us == single.cost.dt_us, name
        assert batch.KE_in_J == pytest.approx(single.observables.KE_in_J, rel=1e-15), name
        for field in ("E_K", "F_out_kN", "t_peak_us", "t_F_out_us", "F_tail_net_kN", "t_F_tail_net_us"):
            a, b = getattr(single.observables, field), getattr(batch, field)
            if a is None:
                assert b is None, (name, field)
            else:
                assert b == pytest.approx(a, rel=1e-12, abs=1e-300), (name, field)


def test_no_tail_wall_has_no_force_peak(pairs):
    results, _ = pairs
    name, single, batch = results[2]
    assert single.observables.F_out_kN is None and batch.F_out_kN is None and batch.E_K is not None


def test_timing_counts_grain_steps_like_the_solver(pairs):
    results, timing = pairs
    assert timing.grain_steps == sum(b.steps * s.chain.grains for _, s, b in results)
    assert timing.kernel_s > 0 and timing.lane_steps > 0


def test_many_chains_of_one_group_keep_their_order_and_seed_values():
    # 3 blocks of W lanes (one partly padded) with different tapers: each
    # outcome belongs to its own scene; q = 0, N = 20 is the seed's E_K =
    # 0.3554 (prefactor A of eq. 2.17), and E_K falls with the taper.
    tapers = np.round(np.linspace(0.0, 0.1, 2 * W + 3), 6)
    scenes = [load_scene(overrides=["chain.grains=20", f"chain.taper={q}"]) for q in tapers[::-1]]
    runs = solve_many(scenes)
    assert [r.scene for r in runs] == scenes
    e_k = np.array([r.observables.E_K for r in runs])[::-1]
    assert e_k[0] == pytest.approx(0.3554, abs=1e-4)
    assert np.all(np.diff(e_k) < 0)
    # spot-check the middle one against the single-chain solver
    middle = len(tapers) // 2
    assert e_k[middle] == pytest.approx(solve(scenes[len(tapers) - 1 - middle]).observables.E_K, rel=1e-12)


def test_the_kernels_cache_key_changes_with_any_module_they_inline(tmp_path):
    # numba's disk cache checks the kernel's own file stamp and its closure only; cache_key.SOURCE_STAMP (in
    # every cached kernel's key, cache_key.variant_key) must hash every module whose numba functions kernel.py
    # and batch.py import, or an edit there would run a stale kernel
    import ast
    import shutil
    from pathlib import Path

    import discrete.cache_key as C

    package = Path(C.__file__).parent
    imported = set()
    for name in ("kernel.py", "batch.py"):
        for node in ast.walk(ast.parse((package / name).read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                imported.add(f"{node.module}.py")
    assert {"contact_law.py", "events.py", "restitution.py", "verlet.py", "cache_key.py"} <= imported
    copy = tmp_path / "discrete"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert C.source_stamp(copy) == C.SOURCE_STAMP
    for name in sorted(imported | {"kernel.py", "batch.py"}):
        path = copy / name
        before = path.read_bytes()
        path.write_bytes(before + b"\n")
        assert C.source_stamp(copy) != C.SOURCE_STAMP, name
        path.write_bytes(before)
