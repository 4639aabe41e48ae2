"""Precompression (walls.preload_kN): the static state, small waves at c0, Nesterenko's solitary waves."""
import numpy as np
import pytest

from discrete import kernel as K
from discrete.preload import contact_strengths, nesterenko_speed_ratio, sound_speed_mm_us, static_overlap_mm
from discrete.problem import problem_of
from discrete.solver import KernelState, kernel_spec, solve
from taperchain.model.scene import load_scene

D_MM = 10.0   # grain diameter of the monodisperse chains below (head_radius_mm = 5)


def scene(*overrides):
    return load_scene(overrides=list(overrides))


@pytest.mark.parametrize("exponent, head, tail", [(2.5, "elastic", "rigid"), (3.0, "rigid", "elastic"),
                                                  (4.2, "elastic", "elastic")])
def test_static_state_puts_F0_on_every_contact(exponent, head, tail):
    f0 = 2.0
    p = problem_of(scene("chain.grains=12", "chain.taper=0.06", f"walls.head={head}", f"walls.tail={tail}",
                         f"walls.preload_kN={f0}", f"contact.exponent={exponent}"))
    u = p.u0_mm
    overlaps = np.concatenate(([-u[0]], u[:-1] - u[1:], [u[-1] + p.tail_offset_mm]))
    # δ0 = (F0/(n·a))^(1/(n−1)) per contact (head wall, pairs, tail wall), to the rounding of the cumulative sums
    expected = (f0 / (exponent * contact_strengths(p.chain))) ** (1.0 / (exponent - 1.0))
    assert overlaps == pytest.approx(expected, rel=1e-12)
    # the kernels' own force law at that state: every contact carries F0, no grain is pushed
    st = KernelState(p)
    st.v[:] = 0.0
    _, accelerations = K.build_kernel(kernel_spec(p))
    accelerations(st.u, st.v, st.acc, *st.contacts(), st.forces)
    assert st.forces == pytest.approx(f0, rel=1e-12)
    assert np.max(np.abs(st.acc * p.chain.masses_mg)) < 1e-12 * f0      # rounding: F0·1e-16 per contact
    # and the step follows the stiffer preloaded contacts (their linear half-period), never a longer one
    assert p.dt_us <= problem_of(scene("chain.grains=12", "chain.taper=0.06", f"walls.head={head}",
                                       f"walls.tail={tail}", f"contact.exponent={exponent}")).dt_us


def _crossing(t, y, level):
    i = int(np.argmax(y > level))
    return t[i - 1] + (t[i] - t[i - 1]) * (level - y[i - 1]) / (y[i] - y[i - 1])


def test_small_pulse_travels_at_the_linearised_sound_speed():
    # F0 = 1 kN, 0.001 m/s: the pulse's overlaps (3e-6 mm) are 1e-4 of δ0 = 0.039 mm, so the chain is the
    # linear lattice of springs k_lin = (3/2)·k·δ0^(1/2), whose long waves travel at c0 = d·√(k_lin/m).
    # A lattice pulse's front spreads as t^(1/3) (Airy): the time at which grain g reaches half its first
    # displacement maximum is t_g = t_0 + g·d/c + b·(g·d)^(1/3); the fitted c is c0 to 1 % (measured 0.07 %).
    f0 = 1.0
    s = scene("chain.grains=120", "chain.taper=0", f"walls.preload_kN={f0}", "impact.velocity_m_s=0.001",
              "run.duration_us=900", "outputs.interval_us=0.05")
    r = solve(s, series=("positions",))
    p = problem_of(s)
    u = r.series["positions"].values - r.chain.centres_mm[None, :] - p.u0_mm[None, :]
    t = r.series["positions"].t_us
    grains = np.arange(10, 111, 5)
    times = []
    for g in grains:
        y = u[:, g]
        start = int(np.argmax(y > 1e-3 * np.abs(y).max()))
        first_max = start + int(np.argmax(np.diff(y[start:]) < 0))
        times.append(_crossing(t, y, 0.5 * y[first_max]))
    x = grains * D_MM
    fit = np.linalg.lstsq(np.column_stack((np.ones_like(x), x, np.cbrt(x))), np.array(times), rcond=None)[0]
    c0 = sound_speed_mm_us(p.chain, 2.5, f0)
    assert 1.0 / fit[1] == pytest.approx(c0, rel=0.01)
    assert c0 == pytest.approx(1.2933, rel=1e-4)   # d·√(k_lin/m) for Ti6Al4V, R = 5 mm, F0 = 1 kN


def _leading_pulse(r, f0, contacts):
    """Peak force (kN) and peak time (µs) of the leading pulse at each pair contact, parabola-refined."""
    f = r.series["contact_forces"]
    t, values = f.t_us, f.values - f0
    reference = values[:, contacts[0] - 20].max()
    peaks, times = [], []
    for j in contacts:
        y = values[:, j]
        start = int(np.argmax(y > 0.5 * reference))
        i = start + int(np.argmax(np.diff(y[start:]) < 0))
        a, b, c = y[i - 1], y[i], y[i + 1]
        shift = 0.5 * (a - c) / (a - 2.0 * b + c)
        peaks.append(f0 + b - 0.25 * (a - c) * shift)
        times.append(t[i] + shift * (t[1] - t[0]))
    return np.array(peaks), np.array(times)


@pytest.mark.parametrize("f0", [0.01, 0.3, 1.0])
def test_solitary_wave_speed_follows_nesterenkos_precompressed_relation(f0):
    # Nesterenko (Dynamics of Heterogeneous Materials, 2001, ch. 1): the long-wave solitary wave of a chain
    # under F0 travels at V_s = c0/(ξ_r − 1)·√(4/15·(3 + 2ξ_r^(5/2) − 5ξ_r)), ξ_r = δ_m/δ0 = (F_m/F0)^(2/3).
    # A 10 m/s impact on N = 200 grains, measured over grains 60–160 (after the wave has formed, before the
    # tail): F_m/F0 = 182, 5.4, 1.7 and V_s within 1.5 % of the relation (measured +1.0, +0.2, −0.2 %). The
    # tolerance is the long-wave approximation's: it neglects terms of order (d/L)² of a wave L wide, and
    # the strongly nonlinear wave is only ~5 d wide (hence the +1 % as F_m/F0 grows; at zero preload the
    # speed-against-v_m form of the same relation is −0.8 %, tests/discrete/test_hard_cases.py).
    base = scene("chain.grains=200", "chain.taper=0", f"walls.preload_kN={f0}", "impact.velocity_m_s=10")
    c0 = sound_speed_mm_us(problem_of(base).chain, 2.5, f0)
    s = base.replace(**{"run.duration_us": 1.2 * 160 * D_MM / c0, "outputs.interval_us": 0.1})
    r = solve(s, series=("contact_forces",))
    contacts = np.arange(60, 161, 2)           # column j: the pair (j − 1, j)
    peaks, times = _leading_pulse(r, f0, contacts)
    speed = D_MM / np.polyfit(contacts, times, 1)[0]
    ratio = np.mean(peaks) / f0
    assert np.ptp(peaks) / np.mean(peaks) < 0.05                # a travelling wave of (nearly) fixed amplitude
    assert speed == pytest.approx(c0 * nesterenko_speed_ratio(ratio ** (2.0 / 3.0)), rel=0.015)
    assert speed > c0                                             # supersonic, as a solitary wave must be


def test_nesterenko_relation_limits():
    # V_s/c0 = 1 + ε/12 + O(ε²) at ξ_r = 1 + ε (the weakly nonlinear limit: the sound speed) and
    # → √(8/15)·ξ_r^(1/4) (the sonic vacuum, V_s ∝ F_m^(1/6), independent of F0) as ξ_r → ∞
    assert nesterenko_speed_ratio(1.0 + 1e-3) == pytest.approx(1.0 + 1e-3 / 12, rel=1e-6)
    assert nesterenko_speed_ratio(1e8) == pytest.approx(np.sqrt(8 / 15) * 1e2, rel=1e-3)


def test_observables_are_those_of_the_impact():
    # E_K is the tail grain's kinetic energy (0 at rest); F_out the tail-wall force's first peak above F0;
    # the energy error counts the impact's energy only (measured 1.3e-7)
    f0 = 1.0
    s = scene("walls.preload_kN=1", "outputs.interval_us=0.001")
    r = solve(s, series=("contact_forces", "energy"))
    o = r.observables
    wall = r.series["contact_forces"].column("F_10_tailwall_kN")
    t = r.series["contact_forces"].t_us
    assert wall[0] == pytest.approx(f0, rel=1e-12)
    before = t <= o.t_F_out_us + 0.01
    assert o.F_out_kN == pytest.approx(wall[before].max() - f0, rel=1e-6)
    assert abs(o.energy_error) < 1e-6
    e = r.series["energy"]
    assert e.column("PE_J")[0] == pytest.approx(0.0, abs=1e-12 * problem_of(s).static_energy_J)
    assert e.column("E_J") == pytest.approx(o.KE_in_J, rel=1e-6)
    assert r.details["preload_kN"] == f0
    # a preload stiffens the chain: the pulse arrives sooner than in the sonic vacuum
    assert o.t_peak_us < solve(scene()).observables.t_peak_us


def test_static_overlap_closed_form():
    # Hertz: F0 = (4/3)·E*·√R*·δ0^(3/2) for two equal Ti6Al4V spheres of R = 5 mm (R* = 2.5 mm)
    p = problem_of(scene("walls.preload_kN=1", "chain.taper=0"))
    e_star = p.chain.material.contact_modulus_GPa
    delta = (1.0 / (4.0 / 3.0 * e_star * np.sqrt(2.5))) ** (2.0 / 3.0)
    assert static_overlap_mm(1.0, p.chain.pair_strengths[0], 2.5) == pytest.approx(delta, rel=1e-12)
