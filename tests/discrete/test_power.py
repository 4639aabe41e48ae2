"""discrete/power.py: x^μ without libm, for the continuum-plastic kernel's unloading curves."""
import math

import numba
import numpy as np

from discrete.power import unit_power


@numba.njit
def _powers(x, mu):
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        out[i] = unit_power(x[i], mu[i])
    return out


def test_unit_power_is_within_a_few_ulp_of_pow_on_the_unloading_ratios():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(0.0, 1.0, 100_000), np.exp(rng.uniform(-40.0, 0.0, 100_000)), [1.0]])
    x = x[x > 0.0]
    mu = rng.uniform(0.85, 1.05, x.shape[0])   # the fitted μ are 0.9–1
    got, want = _powers(x, mu), x**mu
    assert (np.abs(got - want) / np.spacing(want)).max() <= 8
    # down to the smallest normal ratios the relative error grows as |(μ − 1)·ln x| ulp, the absolute stays tiny
    tiny = np.exp(rng.uniform(-700.0, -40.0, 100_000))
    mu = rng.uniform(0.8, 1.2, tiny.shape[0])
    assert np.abs(_powers(tiny, mu) - tiny**mu).max() <= 1e-16   # F/F_max: 1 at δ_max


def test_unit_power_is_exact_for_mu_one_and_zero_at_zero():
    x = np.array([1e-300, 1e-30, 0.3, 0.5, 0.999999, 1.0])
    assert np.array_equal(_powers(x, np.ones_like(x)), x)
    assert _powers(np.zeros(3), np.array([0.9, 1.0, 1.1])).tolist() == [0.0, 0.0, 0.0]
    assert math.isclose(_powers(np.array([0.25]), np.array([0.5]))[0], 0.5, rel_tol=1e-15)
