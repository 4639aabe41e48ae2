"""Accuracy of the discrete solvers: convergence orders, two solvers agreeing, the auto time step.

Numbers quoted in the comments were measured with ``taperchain accuracy``
(docs/accuracy.md).
"""
import numpy as np
import pytest

from discrete.accuracy import fitted_order
from discrete.odeint import solve_ivp_chain
from discrete.solver import solve
from taperchain.scene import load_scene

LOSSY = ["contact.restitution=0.05", 'chain.material="SiC"']


def test_verlet_is_second_order():
    # against DOP853 at rtol 1e-13 (agrees with yoshida4 at fraction 1e-5 to 1e-12 in E_K);
    # on fractions 1/100 … 1/800 the E_K error is 3e-6 … 5e-8, far above that floor;
    # measured slope 2.00
    scene = load_scene()
    ref = solve_ivp_chain(scene, rtol=1e-13)["E_K"]
    fractions = np.array([1 / 100, 1 / 200, 1 / 400, 1 / 800])
    err = [abs(solve(scene.replace(**{"run.contact_time_fraction": f})).E_K - ref) for f in fractions]
    assert 1.8 < fitted_order(fractions, err, floor=1e-12) < 2.2


def test_ode_and_verlet_agree_lossless():
    # default scene at the automatic step: measured |ΔE_K| = 4.8e-8 (Verlet's O(dt²) error)
    scene = load_scene()
    assert solve_ivp_chain(scene, rtol=1e-12)["E_K"] == pytest.approx(solve(scene).E_K, abs=1e-7)


def test_ode_and_verlet_agree_lossy():
    # the kernel's previous-overlap rule lags the continuous unloading switch by up to
    # one step, so lossy Verlet converges to the ODE at first order: |ΔE_K| = 3.7e-5 at
    # the automatic step, 4.6e-7 at fraction 1e-5, ≈ 5e-8 at 1e-6 (used here)
    scene = load_scene(overrides=LOSSY)
    ode = solve_ivp_chain(scene, rtol=1e-12)["E_K"]
    fine = solve(scene.replace(**{"run.contact_time_fraction": 1e-6})).E_K
    assert ode == pytest.approx(fine, abs=1e-7)


def test_lossy_verlet_is_first_order():
    # the same lag seen as an order: slope of |ΔE_K| against dt, measured 0.91 on 1/1000 … 1/30000
    scene = load_scene(overrides=LOSSY)
    ref = solve_ivp_chain(scene, rtol=1e-12)["E_K"]
    fractions = np.array([1 / 1000, 1 / 3000, 1 / 10000, 1 / 30000])
    err = [abs(solve(scene.replace(**{"run.contact_time_fraction": f})).E_K - ref) for f in fractions]
    assert 0.7 < fitted_order(fractions, err, floor=1e-11) < 1.3


def test_rk_events_beat_no_events_lossy():
    # locating the unloading switches restores the method's accuracy: DOP853 at rtol 1e-10
    # misses E_K by 2e-10 with events and 3.5e-9 without (against DOP853 at 1e-13)
    scene = load_scene(overrides=LOSSY)
    ref = solve_ivp_chain(scene, rtol=1e-13)["E_K"]
    with_events = abs(solve_ivp_chain(scene, rtol=1e-10)["E_K"] - ref)
    without = abs(solve_ivp_chain(scene, rtol=1e-10, events=False)["E_K"] - ref)
    assert with_events < 1e-9 < without


def test_ode_energy_conserved():
    # lossless, rtol 1e-13: the energy balance closes (measured 2.3e-12; 3.7e-10 at rtol 1e-12)
    out = solve_ivp_chain(load_scene(overrides=["chain.grains=20", "chain.taper=0"]), rtol=1e-13)
    assert abs(out["energy_error"]) < 1e-10
    # seed prefactor A of eq. 2.17: E_K(N=20, q=0) ≈ 0.3554
    assert out["E_K"] == pytest.approx(0.3554, abs=1e-4)


@pytest.mark.parametrize("overrides", [
    [],
    ["chain.grains=20", "chain.taper=0"],
    ['chain.kind="decorated"', "chain.grains=11", "chain.interstitial=0.1"],
], ids=["default", "N20_q0", "decorated_f0.1"])
def test_auto_timestep_within_1e6(overrides):
    # the automatic step (fraction 1/1500) against dt = 1e-5 µs; measured 4.8e-8, 7.9e-8, 1.5e-11
    scene = load_scene(overrides=overrides)
    fine = solve(scene.replace(**{"run.timestep_us": 1e-5})).E_K
    assert solve(scene).E_K == pytest.approx(fine, abs=1e-6)


def test_auto_timestep_lossy_tapered_needs_smaller_fraction():
    # N = 20, q = 0.1, ω = 0.1: the default fraction 1/1500 misses by 5.1e-6 (first-order
    # restitution switch, see above); 1/8000 gives 9.2e-7 and 1/10000 7.3e-7 (used here)
    scene = load_scene(overrides=["chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1"])
    fine = solve(scene.replace(**{"run.timestep_us": 1e-5})).E_K
    coarse = solve(scene.replace(**{"run.contact_time_fraction": 1 / 10000})).E_K
    assert coarse == pytest.approx(fine, abs=1e-6)
