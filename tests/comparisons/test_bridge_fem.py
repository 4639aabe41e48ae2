"""comparisons/bridge_fem.py: the discrete half of the FEM bridge check runs and compares what it says."""
from pathlib import Path

import pytest

import taperchain.model.restitution as R
from comparisons import bridge_fem as B
from discrete.problem import problem_of

STAND_INS = Path(__file__).resolve().parents[1] / "data" / "calibration"


def test_bridge_compares_head_velocity_and_e_k(monkeypatch):
    monkeypatch.setattr(R, "CALIBRATION_DIR", STAND_INS)   # Thornton stand-ins, NOT FEM data
    problem_of.cache_clear()
    try:
        runs = B.discrete_runs(duration_us=60.0)
    finally:
        problem_of.cache_clear()
    same = B.compare(runs["elastic"], runs["elastic"], window_us=50.0)
    assert same["head_velocity_rms"] == 0.0 and same["E_K_ratio"] == 1.0
    apart = B.compare(runs["calibrated"], runs["elastic"], window_us=50.0)
    # plastic contacts rebound less: the head slows less abruptly and less energy reaches the tail
    assert apart["head_velocity_rms"] > 0.01 and apart["E_K_ratio"] < 1.0
    assert runs["calibrated"].details["restitution"]["sphere_sphere"].endswith("ti6al4v_sphere_sphere_johnson-cook.csv")


def test_bridge_needs_the_fem_side(capsys):
    assert B.main(["--print-keys"]) == 0
    assert "impact.velocity_m_s=30.0" in capsys.readouterr().out
