"""The literate examples of the new features run, and their numbers say what their text says."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_demo_precompression(tmp_path):
    demo = load("demo_precompression")
    wave = demo.solitary_wave(0.3)
    # the text's relation: V_s within 1.5 % of Nesterenko's (measured +0.23 % at F_m/F0 = 5.4), supersonic
    assert wave["speed"] == pytest.approx(wave["c0"] * demo.nesterenko_speed_ratio(wave["F_ratio"] ** (2 / 3)),
                                          rel=0.015)
    assert wave["speed"] > wave["c0"]
    seed = demo.seed_chain([0.0, 0.01, 1.0])
    # a preload clamps the tail grain: less of the impulse's energy reaches it, and the wall feels less
    assert np.all(np.diff(seed["E_K"]) < 0) and np.all(np.diff(seed["F_out"]) < 0)
    assert seed["E_K"][0] == pytest.approx(0.18955, abs=1e-5)   # F0 = 0 is the plain seed chain
    demo.visualize([wave], seed, str(tmp_path / "p.png"))
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_demo_damping(tmp_path):
    demo = load("demo_damping")
    # ω's restitution is √(1 − ω) at every speed (located switch: measured to 1.3e-7)
    assert demo.pair_restitution("omega", 0.05, speed_m_s=1.0) == pytest.approx(np.sqrt(0.95), abs=1e-6)
    a = demo.matched("kuwabara-kono", np.sqrt(0.95), guess=0.1)
    assert demo.pair_restitution("kuwabara-kono", a) == pytest.approx(np.sqrt(0.95), abs=1e-8)
    # matched at 10 m/s, the dashpots part ways: Kuwabara–Kono loses more the faster, 1 − e ∝ v^(1/5)
    slow, fast = (1 - demo.pair_restitution("kuwabara-kono", a, speed_m_s=v) for v in (1.0, 100.0))
    assert fast / slow == pytest.approx(100.0 ** 0.2, rel=0.02)
    # and E_K of the seed's chain: independent of speed with ω (self-similar), falling with KK
    assert demo.transmitted("omega", 0.05, speed_m_s=1.0) == pytest.approx(demo.transmitted("omega", 0.05), abs=1e-9)
    assert demo.transmitted("kuwabara-kono", a, speed_m_s=100.0) < demo.transmitted("kuwabara-kono", a) \
        < demo.transmitted("kuwabara-kono", a, speed_m_s=1.0)
    results = {m: {"value": v, "e": np.full(3, 0.97), "E_K": np.full(3, 0.17)}
               for m, v in (("omega", 0.05), ("kuwabara-kono", a), ("linear", 3.9))}
    demo.visualize(results, str(tmp_path / "d.png"))
    assert (tmp_path / "d.png").stat().st_size > 10_000


def test_demo_gap_closure(tmp_path):
    demo = load("demo_gap_closure")
    # the seed's f = 0.3, N = 5, q_d = 0.1 chain closes a gap only above ~400 m/s (measured 413, grain 4)
    table = demo.speed_table(grains=[5], tapers=[0.1], interstitials=[0.3])
    v_c, grain = table[(5, 0.1, 0.3)]
    assert 350 < v_c < 480 and grain == 4
    # two routes to the same threshold: the similarity law from slow runs, and the kernel's stop at 10 m/s
    f_c = demo.closing_interstitial(21, 0.1, steps=10)
    assert f_c == pytest.approx(0.0545, rel=0.01)
    assert demo.speed_curve(21, 0.1, [f_c])[0] == pytest.approx(10.0, rel=0.03)
    fs = np.array([0.05, 0.1])
    demo.visualize({(21, 0.1): (fs, demo.speed_curve(21, 0.1, fs))}, {(21, 0.1): f_c}, str(tmp_path / "g.png"))
    assert (tmp_path / "g.png").stat().st_size > 10_000


def test_demo_restitution_table(tmp_path, monkeypatch):
    import taperchain.model.restitution as R
    from discrete.problem import problem_of

    demo = load("demo_restitution_table")
    monkeypatch.setattr(R, "CALIBRATION_DIR", R.CALIBRATION_DIR)   # use_tables sets it: restored after the test
    tables = demo.use_tables(demo.STAND_INS)
    try:
        sim = demo.measured([2.0, 20.0])
        # the text's claim: every simulated collision within 1e-6 of its table (tolerance 1e-5)
        assert np.abs(sim["pair"] - tables["sphere_sphere"].e_at(sim["v"])).max() < 1e-5
        assert np.abs(sim["wall"] - tables["sphere_wall"].e_at(sim["v"])).max() < 1e-5
        run = demo.chain([3.0, 30.0])
        # a plastic chain passes less the harder it is hit; an elastic one the same at every speed
        assert run["calibrated"][1] < run["calibrated"][0] < run["elastic"][0]
        assert run["elastic"][0] == pytest.approx(run["elastic"][1], rel=1e-6)
        demo.visualize(tables, sim, run, str(tmp_path / "r.png"), label="stand-in")
        assert (tmp_path / "r.png").stat().st_size > 10_000
    finally:
        problem_of.cache_clear()
