"""Runs are estimated before they start and refused with the reason; the adaptive step agrees with the
fixed-step reference; instabilities are caught during the run with their time and place; the CI-sized
hard-case matrix (discrete/hard_cases.py) comes out as measured (docs/hard_cases.md)."""
import dataclasses
import math

import numpy as np
import pytest

from discrete import hard_cases
from discrete.cost import first_peak_time_us
from discrete.problem import problem_of
from discrete.solver import integrate, solve, solve_many
from discrete.survey import ENERGY_TOLERANCE, S_KE, S_SIZE, Contacts, survey, survey_verdict
from taperchain.errors import BreakdownError, InstabilityError, SceneError
from taperchain.model.scene import load_scene


def scene(*overrides):
    return load_scene(overrides=list(overrides))


# --------------------------------------------------------------------------
# Estimate before running


def test_the_issue_case_is_refused_with_the_estimate_the_reason_and_a_cheaper_choice():
    with pytest.raises(SceneError) as info:
        problem_of(scene("chain.grains=40", "chain.taper=0.3"))
    message = str(info.value)
    assert info.value.key == "run.max_steps"
    assert "4.3e+10 steps" in message and "h)" in message                   # the estimate: steps and time
    assert "contact of grains 39–40" in message and "4.55e-06 mm" in message  # which contact, its size
    assert "contact time 8.93e-07 µs" in message                             # ... and its contact time
    assert 'run.stepping = "adaptive"' in message and "chain.grains ≤ 31" in message   # what is cheap


@pytest.mark.parametrize("overrides", [(), ("chain.grains=20", "chain.taper=0"), ("chain.grains=20", "chain.taper=0.2"),
                                       ("chain.kind=decorated", "chain.grains=21", "chain.interstitial=0.05"),
                                       ("contact.exponent=10",), ("contact.restitution=0.1", "chain.grains=20"),
                                       ("impact.end=small", "chain.grains=8")])
def test_the_first_peak_estimate_is_within_a_factor_of_two(overrides):
    # cost.py: T ≈ ½ Σ stage contact times; measured 0.6–1.6× on these (q = 0.3: 2–2.5× short)
    s = scene(*overrides)
    p = problem_of(s)
    actual = solve(s).observables.t_peak_us
    assert 0.5 < actual / first_peak_time_us(p.chain, p.v0_mm_us, p.exponent) < 2.0


PAIR = ("chain.kind=custom", "chain.radii_mm=[1.0, 11.58]", "chain.material=SiC", "impact.velocity_m_s=0.07943")


@pytest.mark.parametrize("overrides", [PAIR, (*PAIR, "walls.head=rigid", "walls.tail=elastic", "contact.restitution=0.5"),
                                       ("chain.grains=1", "walls.tail=rigid", "impact.velocity_m_s=3")])
def test_a_single_impact_is_estimated_to_the_end_of_its_duration(overrides):
    # a one- or two-body run records its impact and runs its whole (auto) duration, not to the first peaks: the
    # fuzzing's long profile found a pair estimated at 7217 steps that ran 2e7 (its run.max_steps)
    s = scene(*overrides)
    from discrete.solver import estimate
    assert solve(s).cost.steps == pytest.approx(estimate(s).steps, abs=1)


def test_a_single_impact_beyond_max_steps_is_refused_before_it_runs():
    with pytest.raises(SceneError) as info:
        problem_of(scene(*PAIR, "contact.exponent=2.0", "walls.head=rigid", "walls.tail=elastic",
                         "run.contact_time_fraction=0.0001", "run.max_steps=20000000"))
    assert info.value.key == "run.max_steps"
    assert "it runs its whole duration" in str(info.value) and "a single impact's bodies must part" in str(info.value)


@pytest.mark.xfail(strict=True, reason="open (docs/hard_cases.md, Fuzzed): a tail that never peaks above the detection "
                                      "threshold runs on past its estimate, at the finest adaptive step next to a wall")
def test_a_chain_whose_tail_never_peaks_keeps_within_four_times_its_estimated_steps():
    # found by the long fuzzing profile (2e7 steps run against 9e4 estimated, 4.8 s in the kernel); here cut at
    # run.max_steps = 2e6, which it reaches at t = 544 µs, before the 653 µs it estimates for the first peaks
    s = scene("chain.grains=25", "chain.taper=0.269", "chain.head_radius_mm=30.1", "chain.material=steel",
              "material.density_kg_m3=10000", "impact.velocity_m_s=0.02457", "walls.head=rigid", "walls.tail=rigid",
              "run.stepping=adaptive", "run.max_steps=2000000")
    from discrete.solver import estimate
    assert solve(s).cost.steps <= 4.0 * estimate(s).steps


def test_radii_beyond_double_precision_are_refused_up_front():
    with pytest.raises(SceneError) as info:
        problem_of(scene("chain.grains=10000"))
    assert info.value.key == "chain.taper" and "at most 829 grains" in str(info.value)


def test_a_run_never_takes_more_than_max_steps():
    r = solve(scene("chain.grains=20", "chain.taper=0", "run.max_steps=15000", "run.duration_us=1000",
                    "outputs.series=['energy']"), series=("energy",))
    assert r.cost.steps == 15000
    with pytest.raises(SceneError):   # and above it, the estimate refuses
        problem_of(scene("chain.grains=20", "chain.taper=0", "run.max_steps=1000"))


# --------------------------------------------------------------------------
# The adaptive step against the fixed-step reference


def test_adaptive_is_the_fixed_step_where_one_level_suffices():
    # monodisperse: every contact has the same contact time, the adaptive step never leaves level 0,
    # and the run is the fixed-step run bit for bit
    fixed, adaptive = (solve(scene("chain.grains=20", "chain.taper=0", f"run.stepping={m}")) for m in ("fixed", "adaptive"))
    assert (adaptive.observables.E_K, adaptive.observables.F_out_kN, adaptive.cost.steps) == \
        (fixed.observables.E_K, fixed.observables.F_out_kN, fixed.cost.steps)


@pytest.mark.parametrize("overrides, tolerance, fewer", [
    (("chain.grains=20", "chain.taper=0.2"), 1e-8, 15),                      # measured 4.5e-10, 19× fewer steps
    (("chain.grains=20", "chain.taper=0.2", "run.integrator=yoshida4"), 1e-12, 15),   # 2e-16
    (("chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1"), 1e-7, 3),     # located switch: 5.4e-9
    (("chain.grains=13", "chain.taper=0.3"), 1e-9, 4),                        # 6e-12, 4.4×
])
def test_adaptive_agrees_with_the_fixed_step_on_strong_tapers(overrides, tolerance, fewer):
    fixed = solve(scene(*overrides))
    adaptive = solve(scene(*overrides, "run.stepping=adaptive"))
    assert abs(adaptive.observables.E_K - fixed.observables.E_K) < tolerance
    assert adaptive.observables.F_out_kN == pytest.approx(fixed.observables.F_out_kN, rel=1e-5)
    assert adaptive.cost.steps * fewer < fixed.cost.steps
    assert adaptive.details["dt_max_us"] > 5 * fixed.cost.dt_us


def test_adaptive_series_carry_their_own_times():
    s = scene("chain.grains=20", "chain.taper=0.2", "run.stepping=adaptive", "outputs.series=['energy', 'velocities']")
    r = solve(s, series=s.outputs.series)
    t = r.series["head_velocity"].t_us
    assert t[0] == 0 and np.all(np.diff(t) > 0) and t[-1] <= r.details["t_end_us"]
    assert r.series["head_velocity"].values[0, 0] == pytest.approx(10.0)
    e = r.series["energy"].column("E_J")[1:]   # row 0 has no potential energy recorded, as in the fixed step
    assert np.max(np.abs(e / r.observables.KE_in_J - 1)) < 1e-7
    # sampled every 1/40–1/20 of the shortest active contact time: dense where the pulse is fast
    steps = np.diff(t)
    assert steps.max() / steps.min() > 30


def test_the_issue_case_with_the_adaptive_step_reports_its_crushed_tail_in_a_second():
    # N = 40, q = 0.3: the adaptive step reaches t = 18.8 µs in ~0.5 s, where grain 39 reaches the wall
    # through the crushed tail grain (gaps.py; its centre passes the wall just after): there is no first
    # tail peak before the model breaks down (docs/hard_cases.md)
    with pytest.raises(BreakdownError) as info:
        solve(scene("chain.grains=40", "chain.taper=0.3", "run.stepping=adaptive"))
    assert info.value.where == "grain 39 and tail wall" and info.value.t_us == pytest.approx(18.77, abs=0.1)


def test_a_sweep_gives_a_crushed_chain_no_numbers():
    # the batched kernel does not watch for crushed chains: a sweep solves those alone (cost.crush_ratio)
    crushed, fine = scene("chain.grains=15", "chain.taper=0.3"), scene("chain.grains=8")
    runs = solve_many([crushed, fine])
    assert runs[0].observables.E_K is None and "breaks down" in runs[0].warnings[0]
    assert runs[1].observables.E_K == pytest.approx(solve(fine).observables.E_K, abs=1e-12)


# --------------------------------------------------------------------------
# Instabilities are caught while the run goes, with their time and place


def _forced(overrides, **changes):
    s = scene(*overrides)
    return dataclasses.replace(problem_of(s), **changes), s


def test_a_blown_up_step_is_caught_with_time_and_place():
    # a step of a third of the shortest contact time (problem.py accepts ≤ 1/10): the energy runs away
    problem, s = _forced(("chain.grains=20", "chain.taper=0.2"))
    problem = dataclasses.replace(problem, dt_us=problem.dt_us * 500, steps=problem.steps // 500 + 1)
    with pytest.raises(InstabilityError) as info:
        integrate(problem, s)
    assert not isinstance(info.value, BreakdownError)
    # measured: caught at 33.2 µs (of 6132) by the resolution watch on the smallest pair, grains 19–20
    # (radii 0.0901, 0.0721 mm), its 0.15 µs contact 4.3 steps long, before the energy (1 %) runs away
    assert info.value.where == "contact of grains 19–20"
    assert 0 < info.value.t_us < 0.1 * problem.duration_us
    assert "no longer resolves its contact time" in info.value.what and "steps per contact, < 5" in info.value.what


def test_nan_is_never_returned_as_a_number():
    # the survey between chunks names the first grain whose state is not finite
    s = scene()
    problem = problem_of(s)
    contacts = Contacts.of(problem.chain, problem.exponent, problem.ke_in_J)
    u, v = np.zeros(10), np.zeros(10)
    v[0] = problem.v0_mm_us
    u[2] = math.nan
    out = np.zeros(S_SIZE)
    survey(u, v, *contacts.args(), 0.0, out)
    with pytest.raises(InstabilityError) as info:
        survey_verdict(out, h_us=problem.dt_us, t_us=12.5, ke_in_J=problem.ke_in_J, lossless=True, grains=10)
    assert info.value.where == "grain 3" and info.value.t_us == 12.5 and "not a finite number" in info.value.what


@pytest.mark.parametrize("lossless", [True, False])
def test_the_energy_watch_fires_just_above_one_percent_and_not_below(lossless):
    # the detector fires at a 1 % energy change (lossless: either way; lossy: growth only), far above any
    # resolved run (below 1e-5: the tests above and the matrix). The survey's energy is set by hand here.
    s = scene()
    problem = problem_of(s)
    contacts = Contacts.of(problem.chain, problem.exponent, problem.ke_in_J)
    u, v = np.zeros(10), np.zeros(10)
    v[0] = problem.v0_mm_us
    out = np.zeros(S_SIZE)
    survey(u, v, *contacts.args(), 0.0, out)  # all kinetic: KE = KE_in, PE = 0
    ke = out[S_KE]
    assert ke == pytest.approx(problem.ke_in_J, rel=1e-12)
    verdict = dict(h_us=problem.dt_us, t_us=1.0, ke_in_J=problem.ke_in_J, lossless=lossless, grains=10)
    for factor, fires in ((1.0099, False), (1.0101, True), (0.9901, False), (0.9899, lossless)):
        out[S_KE] = factor * ke
        if fires:
            with pytest.raises(InstabilityError, match="the energy has"):
                survey_verdict(out, **verdict)
        else:
            survey_verdict(out, **verdict)
    assert ENERGY_TOLERANCE == 1e-2  # the constant the messages and docs/hard_cases.md quote


# --------------------------------------------------------------------------
# The CI-sized matrix (taperchain bench --hard-cases --quick)

EXPECTED = {
    "decorated f = 0.05": "stable", "q = 0.3, N = 13": "stable", "q = 0.3, N = 13, adaptive": "stable",
    "q = 0.3, N = 40": "refused", "q = 0.3, N = 40, adaptive": "stopped", "q = 0.2, N = 25, adaptive": "stable",
    "N = 10 000": "stable", "N = 10 000, q = 0.08": "refused", "n = 10": "stable", "ω = 0.1, N = 200, q = 0": "stable",
    "ω = 0.1, N = 200, q = 0.08": "refused", "ω = 0.1, N = 200, q = 0.08, adaptive": "stable", "500 m/s": "stable",
    "µm radii": "stable",
}


def test_the_hard_case_matrix_ci_subset():
    rows = {r["case"]: r for r in hard_cases.run_matrix(quick=True)}
    assert {name: r["outcome"] for name, r in rows.items()} == EXPECTED
    for r in rows.values():
        if r["outcome"] == "stable" and r["energy_error"] is not None:
            assert abs(r["energy_error"]) <= hard_cases.ENERGY_LIMIT
        if r["outcome"] in ("refused", "stopped"):
            assert len(r["reason"].splitlines()) == 1 and len(r["reason"]) > 60   # a reason, on one line
    size = hard_cases.size_independence(quick=True)
    assert size["0.005"]["dE_K"] < 1e-12
    assert size["0.005"]["t_peak_ratio"] == pytest.approx(1e-3, rel=1e-9)    # t ∝ R
    assert size["0.005"]["F_out_ratio"] == pytest.approx(1e-6, rel=1e-9)     # F ∝ R²
