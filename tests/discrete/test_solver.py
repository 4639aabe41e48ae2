"""Physics of the discrete Hertz-chain solver: conservation, analytic limits, seed numbers."""

import numpy as np
import numba
import pytest

from discrete.solver import solve
from taperchain.model.hertz import contact_time_us
from taperchain.model.scene import load_scene


def scene(*overrides):
    return load_scene(overrides=list(overrides))


def run(*overrides, recording=False):
    s = scene(*overrides)
    return solve(s, series=s.outputs.series if recording else ())


# --------------------------------------------------------------------------
# Conservation


def test_lossless_energy_is_conserved_over_a_long_run():
    # 1 ms of the default chain (many reflections): Verlet keeps the energy
    # bounded; at the auto step the error stays at the 1e-6 level, and a step
    # 4x smaller reduces it ~16x (second order).
    errors = []
    for fraction in (1 / 1500, 1 / 6000):
        r = run("run.duration_us=1000", "outputs.series=['energy']",
                f"run.contact_time_fraction={fraction}", recording=True)
        e = r.series["energy"].column("E_J")
        errors.append(np.max(np.abs(e - r.observables.KE_in_J)) / r.observables.KE_in_J)
    assert errors[0] < 1e-5
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.25)


def test_momentum_is_conserved_without_walls():
    r = run("walls.head=none", "walls.tail=none", "run.duration_us=300",
            "outputs.series=['velocities']", recording=True)
    p = (r.chain.masses_mg[None, :] * r.series["velocities"].values).sum(axis=1)
    # round-off only: forces act in equal and opposite pairs
    assert np.max(np.abs(p - p[0])) / abs(p[0]) < 1e-12


def test_newtons_cradle_two_identical_grains_exchange_velocities():
    r = run("chain.grains=2", "chain.taper=0", "walls.head=none", "walls.tail=none",
            "run.duration_us=60", "outputs.series=['velocities']", recording=True)
    v_head, v_tail = r.series["velocities"].values[-1]
    # equal masses, elastic central impact: complete exchange (Verlet error ~1e-11)
    assert abs(v_head) < 1e-8 * 10.0
    assert v_tail == pytest.approx(10.0, rel=1e-9)


def test_lossy_contacts_only_remove_energy():
    r = run("chain.material=SiC", "contact.restitution=0.05", "run.duration_us=400",
            "outputs.series=['energy']", recording=True)
    e = r.series["energy"].column("E_J")
    assert e[-1] < 0.9 * e[0]                       # a lot is dissipated in 400 µs
    assert np.all(np.diff(e) < 1e-6 * e[0])         # and nothing is created (Verlet noise ~1e-7)


# --------------------------------------------------------------------------
# Analytic limit: Hertz contact time of one grain on a wall


@pytest.mark.parametrize("wall, stiffening", [("elastic", 1.0), ("rigid", 2.0)])
def test_single_grain_on_a_wall_matches_hertz_contact_time(wall, stiffening):
    r = run("chain.grains=1", "walls.head=none", f"walls.tail={wall}", "run.duration_us=40",
            "run.timestep_us=0.001", "outputs.series=['positions']", "outputs.interval_us=0.001",
            recording=True)
    c = r.chain
    u = r.series["positions"].values[:, 0] - c.centres_mm[0]
    t = r.series["positions"].t_us
    i = np.nonzero((u[:-1] > 0) & (u[1:] <= 0))[0][0]
    t_contact = t[i] + (t[i + 1] - t[i]) * u[i] / (u[i] - u[i + 1])
    m, radius = c.masses_mg[0], c.radii_mm[0]
    e_star = stiffening * c.material.contact_modulus_GPa  # rigid wall: D/2, E* doubles
    hertz = 2.868 * (m * m / (radius * e_star**2 * 0.01)) ** 0.2   # Johnson, Contact Mechanics §11.4
    assert t_contact == pytest.approx(hertz, rel=1e-3)
    # and the exact constant 2·I(5/2)·(15/16)^(2/5) = 2.86827 (taperchain.model.hertz) to 1e-5
    exact = contact_time_us(m, c.wall_strength("tail"), 0.01, 2.5)
    assert t_contact == pytest.approx(exact, rel=1e-5)


# --------------------------------------------------------------------------
# The seed's published numbers (§2.3.2, eq. 2.17, §3.3.1)


def test_seed_monodisperse_N20_prefactor():
    # eq. 2.17 (§2.4) prefactor A = 0.35544 = E_K(N=20, q=0, ω=0), the seed's fit of its own runs; measured
    # 0.355477 (+3.7e-5; the seed says its runs carry "minor timestep errors"). 5e-4 is the 4th digit's
    # half-width, 14× the measured difference
    assert run("chain.grains=20", "chain.taper=0").observables.E_K == pytest.approx(0.35544, abs=5e-4)


def test_seed_three_grains_about_forty_percent():
    # §2.3.2: N = 3, q = 0 transmits "approximately 40 %" (measured 0.4069); ± 2 points (a twentieth) is our
    # reading of "approximately": the seed gives no tolerance
    assert run("chain.grains=3", "chain.taper=0").observables.E_K == pytest.approx(0.40, abs=0.02)


def test_seed_decorated_chain_about_ten_percent():
    # §3.3.1: decorated f = 0.3, N = 5, q_d = 0.1 transmits "about 10 %" (measured 0.0953); ± 1 point (a tenth) is our
    # reading of "about": the seed gives no tolerance
    r = run("chain.kind=decorated", "chain.grains=5", "chain.taper=0.1", "chain.interstitial=0.3")
    assert r.observables.E_K == pytest.approx(0.10, abs=0.01)


def test_tapering_absorbs():
    # seed Fig. 2.8: E_K falls with q at fixed N
    values = [run("chain.grains=15", f"chain.taper={q}").observables.E_K for q in (0.0, 0.05, 0.10)]
    assert values[0] > values[1] > values[2]


# --------------------------------------------------------------------------
# Self-similarity (seed §2.3.2): E_K does not depend on material or size


def test_E_K_independent_of_material():
    a = run("chain.material=SiC").observables.E_K
    b = run("chain.material=Ti6Al4V").observables.E_K
    assert a == pytest.approx(b, abs=1e-6)


def test_E_K_independent_of_grain_size():
    a = run("chain.head_radius_mm=5.0").observables.E_K
    b = run("chain.head_radius_mm=0.5").observables.E_K
    assert a == pytest.approx(b, abs=1e-6)


def test_F_out_scales_as_hertz_similarity():
    # not invariant, but F ∝ R² at fixed speed and material for n = 5/2
    a = run("chain.head_radius_mm=5.0").observables.F_out_kN
    b = run("chain.head_radius_mm=0.5").observables.F_out_kN
    assert a / b == pytest.approx(100.0, rel=1e-6)


# --------------------------------------------------------------------------
# Only what the scene calls for


def test_first_peak_runs_stop_at_the_peaks():
    r = run()
    o, dt = r.observables, r.cost.dt_us
    # stopped within one step after the tail-wall force peak, long before the cap
    assert r.cost.steps * dt == pytest.approx(o.t_F_out_us, abs=2 * dt)
    assert o.t_peak_us < o.t_F_out_us


def test_hertz_kernel_has_no_pow_and_general_exponent_has():
    from discrete.kernel import build_kernel
    from discrete.problem import problem_of
    from discrete.solver import kernel_spec

    def llvm(*overrides):
        s = scene(*overrides)
        solve(s)  # compiles the kernel for this scene, or loads it from numba's on-disk cache (which keeps no IR)
        integrate, _ = build_kernel(kernel_spec(problem_of(s)))
        options = {k: v for k, v in integrate.targetoptions.items() if k != "nopython"}
        fresh = numba.njit(**options)(integrate.py_func)   # the same function, compiled here
        fresh.compile(integrate.signatures[0])
        return "\n".join(fresh.inspect_llvm().values())

    hertz = llvm("contact.exponent=2.5")
    assert "pow" not in hertz and "sqrt" in hertz
    assert "llvm.pow" in llvm("contact.exponent=2.7")


def test_peak_refinement_is_independent_of_step_phase():
    # The Hermite refinement makes E_K insensitive to where steps fall: two
    # nearby steps give the same E_K to the O(dt²) integration error only.
    a = run("run.timestep_us=0.004").observables.E_K
    b = run("run.timestep_us=0.0041").observables.E_K
    assert a == pytest.approx(b, abs=1e-7)


def test_seed_F_out_is_the_first_peak_of_the_net_force_on_the_tail_grain():
    # seed §2.3.2: F_out is "the first minimum felt by the last grain" (a force into the wall is
    # negative there): the peak of F_(N−1,N) − F_wall before the tail's KE peak. The refined peak is checked
    # against the recorded force series (a separate code path). For N = 20, q = 0, Ti6Al4V at 10 m/s it is
    # 1.4258 kN against the wall force's 3.63 kN: a regression pin of this code's value (the seed prints no
    # number for it; tests/comparisons/test_seed_numbers.py pins the same value).
    r = run("chain.grains=20", "chain.taper=0", "run.duration_us=200", "outputs.series=['contact_forces']",
            "outputs.interval_us=0.01", recording=True)
    f = r.series["contact_forces"]
    net = f.column("F_19_20_kN") - f.column("F_20_tailwall_kN")
    o = r.observables
    before = f.t_us < o.t_peak_us
    # the refined peak is the sampled maximum to the sampling error (0.01 µs of a ~30 µs pulse)
    assert o.F_tail_net_kN == pytest.approx(net[before].max(), rel=1e-4)
    assert o.F_tail_net_kN == pytest.approx(1.4258, abs=5e-4)  # regression pin
    assert o.t_F_tail_net_us == pytest.approx(f.t_us[before][np.argmax(net[before])], abs=0.02)
    assert o.t_F_tail_net_us < o.t_peak_us < o.t_F_out_us


def test_small_end_impact_uses_growing_radii():
    r = run("impact.end=small", "chain.taper=0.05", "chain.grains=5")
    assert np.allclose(r.chain.radii_mm, 5.0 * 1.05 ** np.arange(5))
    assert 0 < r.observables.E_K < 1
