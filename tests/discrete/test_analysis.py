"""Physics checks of discrete.analysis: virial theorem, half-period law, fits."""
import numpy as np
import pytest

from discrete.analysis import (fit_gaussian, fit_power_law, gaussian, half_period_exact_us, half_periods_us,
                               mean_fluctuation, time_average, velocity_histogram, virial_kinetic_fraction)
from discrete.analysis.fluctuations import fit_fluctuation_decay, fluctuation_model
from discrete.analysis.weibull import fit_ek_model, seed_ek_model
from discrete.solver import solve
from taperchain.model.scene import chain_of, load_scene


def _record(overrides, duration_us, interval_us, series):
    scene = load_scene(overrides=overrides + [f"run.duration_us={duration_us}", f"outputs.interval_us={interval_us}",
                                              f"outputs.series={series!r}"])
    return solve(scene, series=scene.outputs.series)


@pytest.mark.parametrize("exponent", [2.5, 4.0])
def test_virial_mean_kinetic_energy(exponent):
    # N = 10 monodisperse between elastic walls. Measured (this kernel, dt auto):
    # |⟨KE⟩/(n/(n+2)) − 1| is 2.5 % after 250 µs for n = 4, < 0.2 % after
    # 1000 µs and < 0.15 % after 2000 µs for both n; 2000 µs keeps a margin.
    r = _record(["chain.grains=10", "chain.taper=0", f"contact.exponent={exponent}"], 2000.0, 0.5, ["energy"])
    energy = r.series["energy"]
    mean = time_average(energy.column("KE_J"), energy.t_us) / r.observables.KE_in_J
    assert mean == pytest.approx(virial_kinetic_fraction(exponent), rel=0.01)  # eq. 2.11, 1 % as asked


@pytest.mark.parametrize("exponent", [2.0, 2.5, 3.0, 4.0])
def test_half_period_law(exponent):
    # One grain between elastic walls at several speeds: T/2 = A·v^(−x) with
    # x = (n − 2)/n (eq. 1.10/1.11), each T/2 equal to the exact eq. 1.9.
    speeds, halves = [], []
    for v in (2.0, 10.0, 50.0):
        scene = load_scene(overrides=["chain.grains=1", f"contact.exponent={exponent}", f"impact.velocity_m_s={v}"])
        chain = chain_of(scene)
        exact = half_period_exact_us(chain.masses_mg[0], chain.wall_strength("tail"), v / 1000.0, exponent)
        r = _record(["chain.grains=1", f"contact.exponent={exponent}", f"impact.velocity_m_s={v}"],
                    4.2 * exact, exact / 1000.0, ["positions"])
        z = r.series["positions"]
        measured = half_periods_us(z.t_us, z.values[:, 0] - r.chain.centres_mm[0])[:4]
        # Verlet at dt = 1/1500 of a contact plus linear interpolation of the
        # crossings at 1/1000: agreement far better than 1e-4 of the integral.
        assert measured == pytest.approx(exact, rel=1e-4)
        speeds.append(v)
        halves.append(measured.mean())
    _, x = fit_power_law(np.array(speeds), np.array(halves))
    assert x == pytest.approx((exponent - 2.0) / exponent, abs=1e-4)  # exponent of eq. 1.11


def test_gaussian_fit_recovers_sigma():
    # 200 000 normal samples, 50 bins: σ of the fit within 2 % of the true σ
    # (the histogram's statistical error is ~0.3 %).
    rng = np.random.default_rng(1)
    samples = rng.normal(0.7, 2.5, 200_000)
    centres, counts = velocity_histogram(samples, bins=50, limit_m_s=10.0)
    amplitude, mean, sigma = fit_gaussian(centres, counts)
    assert sigma == pytest.approx(2.5, rel=0.02)
    assert mean == pytest.approx(0.7, abs=0.05)
    assert np.max(np.abs(gaussian(centres, amplitude, mean, sigma) - counts)) < 0.05 * counts.max()


def test_fluctuation_decay_fit_recovers_parameters():
    # Exact samples of eq. 2.13: the nonlinear fit returns its parameters.
    grains = np.array([1, 2, 3, 5, 8, 12, 20, 40, 100], float)
    values = fluctuation_model(grains, 0.17, 0.3, 0.02)
    assert fit_fluctuation_decay(grains, values) == pytest.approx((0.17, 0.3, 0.02), rel=1e-6)
    assert mean_fluctuation(np.array([0.0, 1.0, 0.0, 1.0])) == pytest.approx(0.5)


def test_weibull_fit_reproduces_the_seed_model():
    # Samples of the seed's eq. 2.17 on its grid: the linear fit in log space
    # returns its coefficients (to round-off).
    q, w = np.meshgrid(np.arange(0, 11), np.arange(0, 11) * 0.01, indexing="ij")
    prefactor, b_poly, d_poly = fit_ek_model(q, w, seed_ek_model(q, w))
    assert prefactor == pytest.approx(0.35544)
    assert b_poly == pytest.approx((-1.5055e-5, 4.016e-4, -3.981e-3, 0.0147, -0.05435), rel=1e-6)
    assert d_poly == pytest.approx((4.144e-5, 1.955e-3, -0.03962, 0.02887, -8.341), rel=1e-6)


def test_seed_model_matches_simulation_at_n20():
    # The seed's eq. 2.17 (q in per cent, ω a fraction) against our solver at
    # its corners; measured differences are < 2e-3 (absolute) on the whole
    # N = 20 grid, the seed's own roughness ("minor timestep errors").
    for q, w in ((0, 0.0), (10, 0.0), (0, 0.1), (10, 0.1)):
        e_k = solve(load_scene(overrides=["chain.grains=20", f"chain.taper={q / 100}", f"contact.restitution={w}"])).observables.E_K
        assert e_k == pytest.approx(float(seed_ek_model(q, w)), abs=3e-3)
