"""Accuracy of the discrete solvers: convergence orders, two solvers agreeing, the auto time step.

Numbers quoted in the comments were measured with ``taperchain accuracy``
(docs/accuracy.md).
"""
import numpy as np
import pytest

from discrete.accuracy import fitted_order
from discrete.odeint import solve_ivp_chain
from discrete.solver import solve
from taperchain.model.scene import load_scene

LOSSY = ["contact.restitution=0.05", 'chain.material="SiC"']


def test_verlet_is_second_order():
    # against DOP853 at rtol 1e-13 (agrees with yoshida4 at fraction 1e-5 to 1e-12 in E_K);
    # on fractions 1/100 … 1/800 the E_K error is 3e-6 … 5e-8, far above that floor;
    # measured slope 2.00
    scene = load_scene()
    ref = solve_ivp_chain(scene, rtol=1e-13).observables.E_K
    fractions = np.array([1 / 100, 1 / 200, 1 / 400, 1 / 800])
    err = [abs(solve(scene.replace(**{"run.contact_time_fraction": f})).observables.E_K - ref) for f in fractions]
    assert 1.8 < fitted_order(fractions, err, floor=1e-12) < 2.2


def test_ode_and_verlet_agree_lossless():
    # default scene at the automatic step: measured |ΔE_K| = 4.8e-8 (Verlet's O(dt²) error)
    scene = load_scene()
    assert solve_ivp_chain(scene, rtol=1e-12).observables.E_K == pytest.approx(solve(scene).observables.E_K, abs=1e-7)


def test_ode_and_verlet_agree_lossy():
    # with the located unloading switch (restitution.py) lossy Verlet is second order:
    # at the automatic step |ΔE_K| against the event-located ODE is a few 1e-9 … 1e-8
    scene = load_scene(overrides=LOSSY)
    ode = solve_ivp_chain(scene, rtol=1e-12).observables.E_K
    assert ode == pytest.approx(solve(scene).observables.E_K, abs=1e-7)


def test_lossy_verlet_order_seed_switch_first_located_second():
    # the seed's previous-overlap rule places the ω jump up to one step late: first order
    # (measured slope 0.91 on 1/1000 … 1/30000); the located switch restores second
    # order (measured 2.14 on the same fractions)
    scene = load_scene(overrides=LOSSY)
    ref = solve_ivp_chain(scene, rtol=1e-12).observables.E_K
    fractions = np.array([1 / 1000, 1 / 3000, 1 / 10000, 1 / 30000])

    def order(switch):
        err = [abs(solve(scene.replace(**{"run.contact_time_fraction": f,
                                          "contact.unloading_switch": switch})).observables.E_K - ref)
               for f in fractions]
        return fitted_order(fractions, err, floor=1e-11)

    assert 0.7 < order("seed") < 1.3
    assert 1.8 < order("located") < 2.5


def test_rk_events_beat_no_events_lossy():
    # locating the unloading switches restores the method's accuracy: DOP853 at rtol 1e-10
    # misses E_K by 2e-10 with events and 3.5e-9 without (against DOP853 at 1e-13)
    scene = load_scene(overrides=LOSSY)
    ref = solve_ivp_chain(scene, rtol=1e-13).observables.E_K
    with_events = abs(solve_ivp_chain(scene, rtol=1e-10).observables.E_K - ref)
    without = abs(solve_ivp_chain(scene, rtol=1e-10, events=False).observables.E_K - ref)
    assert with_events < 1e-9 < without


def test_ode_energy_conserved():
    # lossless, rtol 1e-13: the energy balance closes (measured 2.3e-12; 3.7e-10 at rtol 1e-12)
    out = solve_ivp_chain(load_scene(overrides=["chain.grains=20", "chain.taper=0"]), rtol=1e-13)
    assert abs(out.observables.energy_error) < 1e-10
    # seed prefactor A of eq. 2.17: E_K(N=20, q=0) ≈ 0.3554
    assert out.observables.E_K == pytest.approx(0.3554, abs=1e-4)


@pytest.mark.parametrize("overrides", [
    [],
    ["chain.grains=20", "chain.taper=0"],
    ['chain.kind="decorated"', "chain.grains=11", "chain.interstitial=0.1"],
    ["chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1", 'chain.material="SiC"'],
], ids=["default", "N20_q0", "decorated_f0.1", "N20_q0.1_w0.1"])
def test_auto_timestep_within_1e6(overrides):
    # the automatic step (fraction 1/1500) against dt = 1e-5 µs; measured 4.8e-8, 7.9e-8,
    # 1.5e-11 and, for the strongly tapered lossy chain with the located switch, ~4e-9
    # (the seed's switch misses there by 5.1e-6 and would need a fraction of ~1/10000)
    scene = load_scene(overrides=overrides)
    fine = solve(scene.replace(**{"run.timestep_us": 1e-5})).observables.E_K
    assert solve(scene).observables.E_K == pytest.approx(fine, abs=1e-6)
