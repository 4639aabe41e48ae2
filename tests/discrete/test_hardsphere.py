"""Hard-sphere approximation (seed §2.2, §3.2): closed forms, the event-driven
hard-sphere chain, and where the HSA stops describing the Hertz chain."""
import numpy as np
import pytest

from discrete import hardsphere as hs
from taperchain.model.chain import Chain, decorated_radii, simple_radii
from discrete.eventdriven import simulate
from discrete.hsa_compare import hsa_versus_numeric
from taperchain.model.materials import MATERIALS

TI = MATERIALS["Ti6Al4V"]
EXACT = 1e-12  # closed form vs event-driven: both are a few dozen float operations


def free_chain(radii):
    """The HSA's chain: no walls (seed §2.2)."""
    return Chain(radii, TI, "none", "none")


# --------------------------------------------------------------------------
# Closed forms against the event-driven simulator


@pytest.mark.parametrize("small_end", [False, True])
@pytest.mark.parametrize("grains, taper", [(2, 0.1), (3, 0.0), (5, 0.05), (10, 0.3), (20, 0.1)])
def test_simple_chain_lossless_is_eq_2_7(grains, taper, small_end):
    r = simulate(free_chain(simple_radii(grains, taper, 5.0, small_end=small_end)))
    assert r.cascade_holds
    assert r.E_K == pytest.approx(hs.simple_lossless(grains, taper, small_end=small_end), rel=EXACT)


@pytest.mark.parametrize("small_end", [False, True])
@pytest.mark.parametrize("grains, taper, loss", [(3, 0.0, 0.05), (8, 0.05, 0.02), (20, 0.1, 0.05), (6, 0.2, 0.3)])
def test_simple_chain_lossy_is_eq_2_10(grains, taper, loss, small_end):
    r = simulate(free_chain(simple_radii(grains, taper, 5.0, small_end=small_end)), loss=loss)
    assert r.E_K == pytest.approx(hs.simple_lossy(grains, taper, loss, small_end=small_end), rel=EXACT)


def test_lossy_collision_loses_the_seeds_energy():
    # eq. 2.8: per collision v_i² = v'_i² + μ v'_{i+1}² + E_L v_i v'_{i+1} (masses / m_i)
    masses = np.array([1.0, 0.7])
    loss = 0.1
    r = simulate(np.array([1.0, 0.9]), masses, velocity_m_s=1000.0, loss=loss)
    (c,) = r.collisions
    lost = masses[0] * 1.0**2 - masses[0] * c["v_left"] ** 2 - masses[1] * c["v_right"] ** 2
    assert lost == pytest.approx(masses[0] * loss * 1.0 * c["v_right"], rel=EXACT)


# The decorated chains where the cascade of eq. 3.4-3.20 is what hard spheres do
# (measured with uniform gaps: all N = 3; near-monodisperse f ≥ 0.9 at small q_d).
CASCADE_DTC = [(3, 0.0, 0.3), (3, 0.1, 0.3), (3, 0.05, 0.5), (3, 0.1, 0.7), (5, 0.0, 0.7),
               (5, 0.1, 0.9), (7, 0.05, 0.9), (7, 0.1, 1.0), (11, 0.0, 0.9), (11, 0.05, 1.0), (21, 0.0, 0.9)]


@pytest.mark.parametrize("grains, taper, f", CASCADE_DTC)
def test_decorated_chain_is_eq_3_25_where_the_cascade_holds(grains, taper, f):
    r = simulate(free_chain(decorated_radii(grains, taper, f, 5.0)))
    assert r.cascade_holds
    assert r.E_K == pytest.approx(hs.decorated(grains, taper, f), rel=EXACT)


def test_eq_3_25_is_the_cascade_of_the_decorated_masses():
    # the reading of the OCR'd eq. 3.25 against the collision-by-collision product
    for n in (1, 3, 5, 7, 13, 21):
        for q in (0.0, 0.05, 0.1, 0.3):
            for f in (0.1, 0.3, 0.7, 1.0, 1.5):
                m = hs.decorated_masses(n, q, f)
                assert m == pytest.approx(decorated_radii(n, q, f, 1.0) ** 3, rel=EXACT)
                assert hs.decorated(n, q, f) == pytest.approx(hs.cascade_energy_ratio(m), rel=1e-11)
    # N = 5 written out: 1 → A → ε³ → A → ε⁶, each v'/v = 2m/(m + m')
    eps, f = 0.9, 0.3
    a = f**3 * eps**6
    v = (2 / (1 + a)) * (2 * a / (a + eps**3)) * (2 * eps**3 / (eps**3 + a)) * (2 * a / (a + eps**6))
    assert hs.decorated(5, 0.1, f) == pytest.approx(eps**6 * v**2, rel=EXACT)


def test_closed_forms_broadcast():
    n = np.arange(3, 22, 2)[:, None]
    q = np.linspace(0, 0.1, 5)[None, :]
    assert hs.decorated(n, q, 0.5).shape == (10, 5)
    assert hs.simple_lossy(n, q, 0.02).shape == (10, 5)
    assert hs.decorated(np.array([3, 9]), 0.1, 0.5) == pytest.approx(
        [hs.decorated(3, 0.1, 0.5), hs.decorated(9, 0.1, 0.5)], rel=EXACT)


def test_any_masses_follow_the_cascade_when_it_holds():
    rng = np.random.default_rng(7)
    held = failed = 0
    for _ in range(60):
        m = rng.uniform(0.2, 2.0, size=rng.integers(2, 9))
        r = simulate(np.ones(m.size), m)
        if r.cascade_holds:
            held += 1
            assert r.E_K == pytest.approx(hs.cascade_energy_ratio(m), rel=EXACT)
        else:
            failed += 1
    assert held > 5 and failed > 5  # both kinds occur in this sample


# --------------------------------------------------------------------------
# Reductions between the closed forms


def test_reductions():
    n = np.arange(1, 22)[:, None]
    q = np.linspace(0.0, 0.5, 11)[None, :]
    assert hs.simple_lossy(n, q, 0.0) == pytest.approx(hs.simple_lossless(n, q), rel=EXACT)      # 2.10 → 2.7
    odd = np.arange(1, 22, 2)[:, None]
    f = np.linspace(0.1, 1.0, 10)[None, :]
    assert hs.decorated(odd, 0.0, f) == pytest.approx(hs.decorated_untapered(odd, f), rel=1e-11)  # 3.25 → 3.26
    assert hs.decorated_untapered(n, f) == pytest.approx(hs.simple_lossless(n, 1.0 - f), rel=EXACT)  # f ↔ 1 − q
    assert hs.simple_lossless(20, 0.0) == 1.0 and hs.decorated(21, 0.0, 1.0) == pytest.approx(1.0, rel=EXACT)


# --------------------------------------------------------------------------
# The simulator itself


def test_elastic_run_conserves_momentum_and_energy():
    # decorated f = 0.3: dozens of collisions, grains hit many times
    c = free_chain(decorated_radii(9, 0.1, 0.3, 5.0))
    r = simulate(c)
    m, v = c.masses_mg, r.velocities_m_s
    assert not r.cascade_holds and r.collisions.size > 50 and r.stopped == "free"
    assert m @ v == pytest.approx(m[0] * 10.0, rel=1e-12)
    assert 0.5e-6 * m @ v**2 == pytest.approx(r.KE_in_J, rel=1e-12)


def test_uniform_gaps_do_not_change_the_sequence():
    # no length scale: gaps 1 µm and 1 mm give the same collisions, times × 1000
    c = free_chain(decorated_radii(7, 0.05, 0.5, 5.0))
    small, large = simulate(c, gap_mm=1e-3), simulate(c, gap_mm=1.0)
    assert np.array_equal(small.collisions[["left", "right"]], large.collisions[["left", "right"]])
    assert large.collisions["t_us"] == pytest.approx(1000 * small.collisions["t_us"], rel=1e-9)
    assert large.E_K == pytest.approx(small.E_K, rel=EXACT)


def test_walls_reflect_and_leave_the_first_hit_alone():
    c = Chain(simple_radii(10, 0.05, 5.0), TI, "rigid", "rigid")
    r = simulate(c, duration_us=2000.0)
    assert r.stopped == "duration"
    assert r.E_K == pytest.approx(hs.simple_lossless(10, 0.05), rel=EXACT)
    tail_wall = r.collisions[r.collisions["right"] == c.grains]
    assert tail_wall.size > 0
    assert 0.5e-6 * c.masses_mg @ r.velocities_m_s**2 == pytest.approx(r.KE_in_J, rel=1e-12)
    # a coefficient of restitution loses energy at every collision, walls included
    lossy = simulate(c, duration_us=2000.0, restitution=0.9)
    assert 0.5e-6 * c.masses_mg @ lossy.velocities_m_s**2 < 0.5 * r.KE_in_J


# --------------------------------------------------------------------------
# Where the HSA stops describing the Hertz chain (soft spheres, discrete.solver)


def test_simple_chain_hsa_is_an_upper_bound():
    # Measured over the seed's grid 3 ≤ N ≤ 20, 0 ≤ q ≤ 0.1 (and up to q = 0.5 at
    # N ≤ 8): the Hertz chain always transmits less than hard spheres. Here
    # HSA − numeric ranges 0.56-0.68 from the large end and 0.39-0.64 from the
    # small end: the soft pulse spreads over several grains and leaves energy
    # behind (seed §2.3.2: N = 3, q = 0 gives "approximately 40 %", HSA gives 1).
    for small_end in (False, True):
        rows = hsa_versus_numeric("simple", grains=(3, 5, 10, 20), tapers=(0.0, 0.05, 0.1), small_end=small_end)
        for row in rows:
            assert row["cascade_holds"]
            assert row["E_K_event"] == pytest.approx(row["E_K_hsa"], rel=EXACT)
            assert row["difference"] > 0.3
    first = hsa_versus_numeric("simple", grains=(3,), tapers=(0.0,))[0]
    assert first["E_K_hsa"] == 1.0 and first["E_K_numeric"] == pytest.approx(0.40, abs=0.02)


def test_decorated_chain_hsa_is_far_too_low():
    # Seed §3.3.1: for f = 0.3, N = 5, q_d = 0.1 the simulations transmit "about
    # 10 %" and the HSA "grossly exaggerates the shock mitigation". Measured:
    # numeric 0.095, eq. 3.25 3.3e-5 (≈ 2900× smaller). Part of the gap is the
    # cascade itself: hard spheres in time order give 0.0076, because the light
    # interstitials bounce back and hit again (the tail's next hits bring its
    # KE to 0.95); the rest is the softness of the Hertz contacts.
    (row,) = hsa_versus_numeric("decorated", grains=(5,), tapers=(0.1,), interstitials=(0.3,))
    assert row["E_K_numeric"] == pytest.approx(0.10, abs=0.01)
    assert row["E_K_hsa"] == pytest.approx(3.28e-5, rel=0.01)
    assert row["E_K_numeric"] / row["E_K_hsa"] > 1000
    assert not row["cascade_holds"]
    assert 100 * row["E_K_hsa"] < row["E_K_event"] < row["E_K_numeric"] / 10
    # Near-monodisperse decorated chains (f = 0.9, the cascade holds) behave like
    # the simple chain: hard spheres overestimate (measured numeric/HSA ≈ 0.44-0.47).
    for row in hsa_versus_numeric("decorated", grains=(3, 5, 7), tapers=(0.0,), interstitials=(0.9,)):
        assert row["cascade_holds"] and row["E_K_numeric"] < 0.6 * row["E_K_hsa"]
