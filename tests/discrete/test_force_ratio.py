"""The seed's F_out and F_N from recorded contact forces (discrete/analysis/forces.py)."""
import numpy as np
import pytest

from discrete.analysis.forces import first_maximum, net_forces_kN, seed_force_ratio
from discrete.analysis.surfaces import recorded_forces_run
from taperchain.model.scene import load_scene


def ratio(*overrides):
    run = recorded_forces_run(load_scene(overrides=["chain.grains=10", "chain.taper=0.05", *overrides]))
    forces = run.series["contact_forces"]
    return run, forces, seed_force_ratio(forces.values, forces.t_us)


def test_net_forces_balance_the_walls():
    # Σ_i m_i a_i = F_headwall − F_tailwall: the pair forces cancel (Newton's third law), to round-off
    _, forces, _ = ratio()
    net = net_forces_kN(forces.values)
    walls = forces.column("F_headwall_1_kN") - forces.column("F_10_tailwall_kN")
    assert np.abs(net.sum(axis=1) - walls).max() < 1e-12 * np.abs(forces.values).max()


def test_first_maximum_ignores_round_off_ahead_of_the_pulse():
    y = np.array([0.0, 1e-12, 0.0, 2e-12, 0.0, 0.3, 1.0, 0.4, 0.8, 0.1])
    assert first_maximum(y) == 6
    assert first_maximum(np.zeros(5)) is None


def test_seed_force_ratio_is_independent_of_material_size_and_speed():
    # self-similarity (seed §2.3.2): forces scale alike at head and tail, so F_N does not change
    _, _, base = ratio()
    for other in (["chain.material=SiC"], ["chain.head_radius_mm=0.5"], ["impact.velocity_m_s=50"]):
        _, _, r = ratio(*other)
        # sampled at every step, whose phase differs between the runs: agreement to 1e-5 relative
        assert r["F_N"] == pytest.approx(base["F_N"], rel=1e-5), other


def test_tail_grain_is_pushed_into_the_wall_before_its_kinetic_energy_peaks():
    # the tail grain accelerates towards the wall until its KE peaks (a = 0): the seed's F_out comes first
    run, _, r = ratio()
    assert 0.0 < r["t_F_tail_net_us"] < run.observables.t_peak_us
    assert 0.0 < r["F_tail_net_kN"] < run.observables.F_out_kN
