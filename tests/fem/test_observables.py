"""The observables' building blocks on signals with known answers."""
import numpy as np
import pytest

from fem.observables import first_peak, smoothed_rate
from fem.result import contact_duration


def test_first_peak_of_a_pulse_is_refined_between_samples():
    t = np.linspace(0.0, 10.0, 101)
    y = np.exp(-((t - 3.033) ** 2))  # peak between samples
    t_peak, value, plateau = first_peak(t, y, threshold=1e-6)
    assert not plateau
    assert t_peak == pytest.approx(3.033, abs=2e-3) and value == pytest.approx(1.0, abs=1e-3)


def test_first_peak_is_the_first_of_two():
    t = np.linspace(0.0, 10.0, 1001)
    y = np.exp(-((t - 2.0) ** 2) * 4) + 2.0 * np.exp(-((t - 7.0) ** 2) * 4)
    assert first_peak(t, y, threshold=1e-6)[0] == pytest.approx(2.0, abs=1e-3)


def test_a_plateau_is_its_value_and_flagged():
    t = np.linspace(0.0, 10.0, 101)
    y = np.minimum(t, 4.0)
    assert first_peak(t, y, threshold=1e-6) == (pytest.approx(4.0, abs=0.1), 4.0, True)


def test_smoothed_rate_of_a_steady_impulse_is_the_force():
    t = np.linspace(0.0, 10.0, 201)
    impulse = np.stack([3.0 * t, t**2], axis=1)
    rate = smoothed_rate(t, impulse, 0.5)
    assert np.allclose(rate[:, 0], 3.0)
    assert np.allclose(rate[10:-10, 1], 2.0 * t[10:-10])  # a box average of a linear force is exact


def test_contact_duration_of_a_half_sine():
    t = np.linspace(0.0, 20.0, 2001)
    force = np.where(t < 16.0, np.sin(np.pi * t / 16.0), 0.0)
    assert contact_duration(t, force, fraction=1e-6) == pytest.approx(16.0, abs=0.02)
