"""The batched kernel (batch.py) gives the single-chain kernel's numbers with the new features too."""
import pytest

from discrete.batch import solve_problems
from discrete.problem import problem_of
from discrete.solver import solve, solve_many
from taperchain.model.scene import load_scene

# Each row takes a different branch of the batched kernel's preload / dashpot code.
CASES = [
    ("preload, Hertz, elastic walls", ["chain.grains=12", "chain.taper=0.05", "walls.preload_kN=0.5"]),
    ("preload, rigid walls, n = 3", ["chain.grains=9", "chain.taper=0.02", "walls.head=rigid", "walls.tail=rigid",
                                     "walls.preload_kN=2", "contact.exponent=3.0"]),
    ("preload, yoshida4", ["chain.grains=8", "chain.taper=0.04", "walls.preload_kN=0.2", "run.integrator=yoshida4"]),
    ("preload, decorated", ["chain.kind=decorated", "chain.grains=7", "chain.taper=0.1", "chain.interstitial=0.5",
                            "walls.preload_kN=0.1"]),
    ("preload, one grain", ["chain.grains=1", "walls.preload_kN=1"]),
    ("Kuwabara-Kono, Hertz", ["chain.grains=10", "chain.taper=0.06", "contact.damping=kuwabara-kono",
                              "contact.damping_time_us=0.05"]),
    ("Kuwabara-Kono, no tail wall, n = 2.2", ["chain.grains=7", "chain.taper=0.03", "walls.tail=none",
                                             "contact.exponent=2.2", "contact.damping=kuwabara-kono",
                                             "contact.damping_time_us=0.02"]),
    ("Kuwabara-Kono, n = 2", ["chain.grains=6", "contact.exponent=2.0", "contact.damping=kuwabara-kono",
                              "contact.damping_time_us=0.02"]),
    ("linear dashpot, decorated, rigid head", ["chain.kind=decorated", "chain.grains=9", "chain.taper=0.1",
                                               "chain.interstitial=0.3", "walls.head=rigid",
                                               "contact.damping=linear", "contact.dashpot_kg_s=5"]),
    ("linear dashpot and preload", ["chain.grains=10", "chain.taper=0.0", "walls.preload_kN=1",
                                    "contact.damping=linear", "contact.dashpot_kg_s=20"]),
    ("Kuwabara-Kono and preload, two grains", ["chain.grains=2", "walls.preload_kN=0.3",
                                               "contact.damping=kuwabara-kono", "contact.damping_time_us=0.1"]),
    ("plain, in the same call", ["chain.grains=10", "chain.taper=0.06"]),
]


@pytest.fixture(scope="module")
def pairs():
    scenes = [load_scene(overrides=o) for _, o in CASES]
    outcomes, _ = solve_problems([problem_of(s) for s in scenes])
    return [(name, solve(s), o) for (name, _), s, o in zip(CASES, scenes, outcomes)]


def test_batch_equals_single_chain_kernel_with_features(pairs):
    # the same floating-point operations in the same order (preload: the static state and its first force
    # evaluation; dashpots: the predicted velocities), so agreement to rounding, as for the plain kernels
    for name, single, batch in pairs:
        assert batch.steps == single.cost.steps, name
        for field in ("E_K", "F_out_kN", "t_peak_us", "t_F_out_us", "F_tail_net_kN", "t_F_tail_net_us"):
            a, b = getattr(single.observables, field), getattr(batch, field)
            if a is None:
                assert b is None, (name, field)
            else:
                assert b == pytest.approx(a, rel=1e-12, abs=1e-300), (name, field)


def test_features_change_the_numbers(pairs):
    # guard against a feature silently ignored by both kernels: each case differs from its plain chain
    for name, single, _ in pairs[:-1]:
        plain = load_scene(overrides=[o for o in dict(CASES)[name] if not o.startswith(("walls.preload", "contact.d"))])
        assert single.observables.E_K != solve(plain).observables.E_K or name == "preload, one grain", name


def test_solve_many_keeps_order_across_feature_groups():
    scenes = [load_scene(overrides=o) for _, o in CASES]
    runs = solve_many(scenes)
    assert [r.scene for r in runs] == scenes
    assert runs[0].observables.E_K == pytest.approx(solve(scenes[0]).observables.E_K, rel=1e-12)
