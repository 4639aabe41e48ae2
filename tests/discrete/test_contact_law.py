"""The discrete contact law (discrete/contact_law.py) one call at a time, against the formulas written out.

F = k·δ^(n−1)·φ above the open floor (seed eq. 1.3–1.6), Walton–Braun's unloading factor φ (seed §1.3.3:
1 while compressing, 1 − ω after the turn; the located switch's linear correction at the step of the turn),
Kuwabara–Kono's and the linear dashpot (clipped at 0), ω(v) linear in ln v between a table's points. These
compile only the small scalar functions (no kernel), so they run in seconds: the mutation run of
docs/validation.md uses them.
"""
import math

import numpy as np
import pytest

from discrete import contact_law as C

K = 12.5  # kN/mm^(n−1): k = n·a, any value


def contact(d, k, p1, p2, phi, keep, law, form, m, floor, lossy, correct, damping, c, rate):
    """contact_law.contact_of's function for these constants, at these values."""
    return C.contact_of(law, form, lossy, correct, damping)(d, k, p1, p2, phi, keep, m, floor, c, rate)


@pytest.mark.parametrize("n", [2.5, 2.0, 3.0, 4.2])
def test_the_power_law_and_its_rate_are_delta_to_the_n_minus_1_and_n_minus_2(n):
    form, m = C.law_form(n), n - 1.0
    assert form == {2.5: C.HERTZ, 2.0: C.LINEAR, 3.0: C.QUADRATIC}.get(n, C.POW)
    for d in (0.0, 1e-3, 0.37, 2.0):
        assert C.power_law_of(form)(d, m) == pytest.approx(d ** (n - 1.0), rel=1e-14, abs=0.0)
        rate = C.rate_law_of(form)(d, m)
        expected = (1.0 if d > 0 else 0.0) if n == 2.0 else d ** (n - 2.0)
        assert rate == pytest.approx(expected, rel=1e-14, abs=0.0)


def test_a_contact_opens_below_the_floor_where_delta_to_the_n_minus_1_is_1e_minus_200():
    for n in (2.5, 3.0, 7.0):
        floor = C.open_below(n)
        assert floor ** (n - 1.0) == pytest.approx(1e-200, rel=1e-12)
    floor = C.open_below(2.5)
    args = (0.0, 0.0, 1.0, 1.0, C.POWER_LAW, C.HERTZ, 1.5, floor, False, False, C.NO_DAMPING, 0.0, 0.0)
    f, d, _, loading = contact(0.999 * floor, K, *args)
    assert (f, d, loading) == (0.0, 0.0, 0.0)
    assert contact(floor, K, *args)[:2] == (0.0, 0.0)  # at δ_open itself the kernels count it open
    f, d, _, loading = contact(1.001 * floor, K, *args)
    assert d == 1.001 * floor and f == loading == K * d * math.sqrt(d) > 0.0
    assert contact(-0.3, K, *args)[:2] == (0.0, 0.0)


def lossless(d, n=2.5):
    return contact(d, K, 0.0, 0.0, 1.0, 1.0, C.POWER_LAW, C.law_form(n), n - 1.0, C.open_below(n), False, False,
                     C.NO_DAMPING, 0.0, 0.0)


@pytest.mark.parametrize("n", [2.5, 2.0, 3.0, 4.2])
def test_the_lossless_force_is_k_delta_to_the_n_minus_1(n):
    for d in (1e-4, 0.01, 0.2):
        f, dd, phi, loading = lossless(d, n)
        assert dd == d and phi == 1.0
        assert f == loading == pytest.approx(K * d ** (n - 1.0), rel=1e-14)


def seed(d, previous, keep):
    floor = C.open_below(2.5)
    return contact(d, K, previous, 0.0, 1.0, keep, C.POWER_LAW, C.HERTZ, 1.5, floor, True, False, C.NO_DAMPING, 0.0, 0.0)


def test_the_seed_rule_unloads_at_one_minus_omega_once_the_overlap_stops_growing():
    keep = 0.7  # ω = 0.3
    f, d, phi, loading = seed(0.05, 0.04, keep)    # growing: loading branch
    assert phi == 1.0 and f == loading == pytest.approx(K * 0.05**1.5, rel=1e-14)
    f, d, phi, loading = seed(0.05, 0.05, keep)    # not growing: unloading (the seed's previous < overlap test)
    assert phi == keep and f == pytest.approx(keep * K * 0.05**1.5, rel=1e-14)
    assert loading == pytest.approx(K * 0.05**1.5, rel=1e-14)
    f, d, phi, loading = seed(0.03, 0.05, keep)    # shrinking
    assert phi == keep and f == pytest.approx(keep * loading, rel=1e-14)


def test_the_located_switch_corrects_the_step_of_the_turn_by_where_the_parabola_peaks():
    """δ_{m−2}, δ_{m−1}, δ_m = 0.9, 1.0, 0.95 (×0.01): the turn happened at θ = ½(δ_{m−2} − δ_m)/(δ_{m−2} − 2δ_{m−1} + δ_m)
    = −1/6 step before δ_{m−1}... clipped to [−½, 1]; factor = φ_new + (φ_old − φ_new)(θ − ½)."""
    keep, floor = 0.6, C.open_below(2.5)
    p2, p1, d = 0.009, 0.010, 0.0095
    theta = 0.5 * (p2 - d) / (p2 - 2 * p1 + d)
    expected = keep + (1.0 - keep) * (min(max(theta, -0.5), 1.0) - 0.5)
    f, dd, phi, loading = contact(d, K, p1, p2, 1.0, keep, C.POWER_LAW, C.HERTZ, 1.5, floor, True, True, C.NO_DAMPING, 0.0, 0.0)
    assert phi == keep  # the new branch: unloading
    assert f == pytest.approx(expected * K * d**1.5, rel=1e-13)
    assert expected != keep  # the correction is not nothing here
    # no turn (still loading, or already unloading): the plain factor
    f, _, phi, _ = contact(0.011, K, p1, p2, 1.0, keep, C.POWER_LAW, C.HERTZ, 1.5, floor, True, True, C.NO_DAMPING, 0.0, 0.0)
    assert phi == 1.0 and f == pytest.approx(K * 0.011**1.5, rel=1e-14)
    f, _, phi, _ = contact(d, K, p1, p2, keep, keep, C.POWER_LAW, C.HERTZ, 1.5, floor, True, True, C.NO_DAMPING, 0.0, 0.0)
    assert phi == keep and f == pytest.approx(keep * K * d**1.5, rel=1e-14)
    # a contact that was open two evaluations ago does not correct
    f, _, _, _ = contact(d, K, p1, 0.0, 1.0, keep, C.POWER_LAW, C.HERTZ, 1.5, floor, True, True, C.NO_DAMPING, 0.0, 0.0)
    assert f == pytest.approx(keep * K * d**1.5, rel=1e-14)


def test_the_located_factor_is_clipped_to_half_a_step_before_and_one_after():
    keep = 0.5
    # the vertex of the parabola through δ_{m−2}, δ_{m−1}, δ_m at θ (steps after δ_{m−1}); factor = keep + (1 − keep)(θ − ½)
    def theta(p2, p1, d):
        return 0.5 * (p2 - d) / (p2 - 2 * p1 + d)

    # a symmetric peak: θ = 0
    factor, new = C.located_factor(1.0, 1.5, 1.0, 1.0, keep)
    assert new == keep and factor == pytest.approx(keep - 0.5 * (1.0 - keep), rel=1e-15)
    # convex and falling: θ = 1.5, clipped to 1
    assert theta(1.2, 1.0, 0.9) == pytest.approx(1.5)
    factor, _ = C.located_factor(0.9, 1.0, 1.2, 1.0, keep)
    assert factor == pytest.approx(keep + 0.5 * (1.0 - keep), rel=1e-15)
    # θ = −0.75, clipped to −½
    assert theta(1.1, 1.0, 0.5) == pytest.approx(-0.75)
    factor, _ = C.located_factor(0.5, 1.0, 1.1, 1.0, keep)
    assert factor == pytest.approx(keep - (1.0 - keep), rel=1e-15)
    # inside the range: θ = 1/3
    assert theta(0.5, 1.0, 0.9) == pytest.approx(1.0 / 3.0)
    factor, _ = C.located_factor(0.9, 1.0, 0.5, 1.0, keep)
    assert factor == pytest.approx(keep + (1.0 - keep) * (1.0 / 3.0 - 0.5), rel=1e-14)
    # zero curvature: no correction
    assert C.located_factor(1.0, 1.0, 1.0, 1.0, keep) == (keep, keep)
    # a contact open at the previous evaluation (δ_{m−1} = 0) that closes again: no correction from a parabola
    # through an open state (δ_{m−2} closed, or open)
    assert C.located_factor(0.5, 0.0, 0.3, keep, keep) == (1.0, 1.0)
    assert C.located_factor(0.5, 0.0, 0.0, keep, keep) == (1.0, 1.0)
    # reloading (unloading → loading) corrects the other way: φ_old = keep, φ_new = 1
    factor, new = C.located_factor(1.2, 1.0, 1.1, keep, keep)
    assert new == 1.0
    assert factor == pytest.approx(1.0 + (keep - 1.0) * (min(max(theta(1.1, 1.0, 1.2), -0.5), 1.0) - 0.5), rel=1e-14)


def damped(d, rate, damping, c, n=2.5):
    return contact(d, K, 0.0, 0.0, 1.0, 1.0, C.POWER_LAW, C.law_form(n), n - 1.0, C.open_below(n), False, False, damping, c, rate)


def test_kuwabara_kono_adds_c_delta_to_the_n_minus_2_times_the_rate_and_never_pulls():
    c, d = 3.0, 0.02
    f, _, _, loading = damped(d, 0.4, C.KUWABARA_KONO, c)
    assert loading == pytest.approx(K * d**1.5, rel=1e-14)
    assert f == pytest.approx(K * d**1.5 + c * math.sqrt(d) * 0.4, rel=1e-14)
    f, _, _, _ = damped(d, -0.01, C.KUWABARA_KONO, c)
    assert f == pytest.approx(K * d**1.5 - c * math.sqrt(d) * 0.01, rel=1e-14)
    assert damped(d, -100.0, C.KUWABARA_KONO, c)[0] == 0.0  # clipped: separating fast
    f, _, _, _ = damped(d, 0.4, C.KUWABARA_KONO, c, n=3.0)
    assert f == pytest.approx(K * d**2 + c * d * 0.4, rel=1e-14)


def test_the_linear_dashpot_adds_gamma_times_the_rate_while_closed_and_never_pulls():
    gamma, d = 0.8, 0.02
    assert damped(d, 0.4, C.LINEAR_DASHPOT, gamma)[0] == pytest.approx(K * d**1.5 + gamma * 0.4, rel=1e-14)
    assert damped(d, -0.01, C.LINEAR_DASHPOT, gamma)[0] == pytest.approx(K * d**1.5 - gamma * 0.01, rel=1e-14)
    assert damped(d, -100.0, C.LINEAR_DASHPOT, gamma)[0] == 0.0
    assert damped(0.0, 5.0, C.LINEAR_DASHPOT, gamma)[0] == 0.0  # open: no dashpot
    assert damped(-0.1, 5.0, C.KUWABARA_KONO, gamma)[0] == 0.0


def omega_table(points):
    """The kernels' table rows: ln v (v in mm/µs) and ω, as taperchain/model/restitution.py builds them."""
    v, omega = np.array(points, dtype=float).T
    return np.array([np.log(v), omega])


def test_table_omega_is_linear_in_log_speed_and_held_at_the_ends():
    tables = omega_table([(0.001, 0.1), (0.01, 0.3), (0.1, 0.6)])
    assert C.table_omega(0.001, tables, 0) == pytest.approx(0.1, rel=1e-14)
    assert C.table_omega(0.01, tables, 0) == pytest.approx(0.3, rel=1e-14)
    assert C.table_omega(10 ** -2.5, tables, 0) == pytest.approx(0.2, rel=1e-12)       # halfway in ln v
    assert C.table_omega(10 ** -1.25, tables, 0) == pytest.approx(0.525, rel=1e-12)    # a quarter of the way back
    assert C.table_omega(1e-5, tables, 0) == 0.1 and C.table_omega(5.0, tables, 0) == 0.6
    assert C.table_omega(0.0, tables, 0) == 0.1 and C.table_omega(-1.0, tables, 0) == 0.1
    # two tables in one array (the first padded by repeating its last point), the second from row 2
    two = np.vstack([omega_table([(0.001, 0.0), (0.1, 0.5), (0.1, 0.5)]), tables])
    assert C.table_omega(5.0, two, 0) == 0.5
    assert C.table_omega(0.01, two, 0) == pytest.approx(0.25, rel=1e-12)
    assert C.table_omega(0.01, two, 2) == pytest.approx(0.3, rel=1e-14)


def test_a_contact_turns_when_it_stops_growing_while_closed_loading_and_with_an_unread_speed():
    floor = C.open_below(2.5)
    assert C.turns(0.01, 0.011, 1.0, 0.5, floor)
    assert C.turns(0.011, 0.011, 1.0, 0.5, floor)           # δ = δ_{m−1}: stopped growing
    assert not C.turns(0.012, 0.011, 1.0, 0.5, floor)       # still growing
    assert not C.turns(0.01, 0.011, 0.7, 0.5, floor)        # already unloading
    assert not C.turns(0.01, 0.011, 1.0, -0.5, floor)       # ω already read for this v_c
    assert not C.turns(0.01, 0.011, 1.0, 0.0, floor)        # no approach speed yet
    assert not C.turns(0.5 * floor, 0.011, 1.0, 0.5, floor)  # open


def variable(d, p1, phi, keep, vmax, inv_h=100.0, scale=1.0):
    return C.variable_contact_of(C.POWER_LAW, C.HERTZ, False)(d, K, p1, 0.0, phi, keep, vmax, inv_h, scale, 1.5, C.open_below(2.5))


def test_the_variable_contact_keeps_the_largest_approach_speed_and_forgets_it_when_it_opens():
    # growing by 0.002 mm in a step of 0.01 µs (inv_h = 100): approach speed 0.2 mm/µs × the speed scale
    f, d, phi, loading, keep, vmax = variable(0.012, 0.010, 1.0, 1.0, 0.1, scale=1.5)
    assert vmax == pytest.approx(0.3, rel=1e-14) and phi == 1.0 and f == pytest.approx(K * 0.012**1.5, rel=1e-14)
    assert variable(0.012, 0.010, 1.0, 1.0, 0.5)[5] == 0.5       # a faster speed seen before is kept
    assert variable(0.012, 0.010, 1.0, 1.0, -0.5)[5] == -0.5     # |v| read before, and larger: kept as read
    assert variable(0.012, 0.010, 1.0, 1.0, -0.1)[5] == pytest.approx(0.2, rel=1e-14)  # faster than the read one
    # unloading with its own keep = 1 − ω_c
    f, d, phi, loading, keep, vmax = variable(0.011, 0.012, 1.0, 0.64, -0.2)
    assert keep == 0.64 and phi == 0.64 and f == pytest.approx(0.64 * K * 0.011**1.5, rel=1e-14) and vmax == -0.2
    # open: the speed is forgotten
    assert variable(-0.001, 0.001, 0.64, 0.64, -0.2)[5] == 0.0
    # no speed at the initial evaluation (inv_h = 0)
    assert variable(0.012, 0.010, 1.0, 1.0, 0.0, inv_h=0.0)[5] == 0.0
