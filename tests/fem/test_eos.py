"""Mie–Grüneisen EOS with artificial bulk viscosity (fem/eos.py): the point kernel against the formula
written out, and the 1-D shock test of issue 13 — a uniaxial-strain copper column driven by a piston at
u_p: the measured shock speed within 2 % of c0 + s·u_p, the pressure behind it within a few % of the
Rankine–Hugoniot ρ0 U_s u_p, the energy closing (piston work = kinetic + internal). Scene refusal of a
material without Mie–Grüneisen data."""
import numpy as np
import pytest

from fem.eos import C_LINEAR, C_QUADRATIC, bulk_viscosity, eos_params, point_update, pressure, shock_speed
from taperchain.cli import main
from taperchain.model.materials import MATERIALS

CU = MATERIALS["Cu"]
P = eos_params(CU)


def test_copper_constants_are_steinbergs():
    assert tuple(P) == (8.93, 3.94, 1.489, 2.02, C_LINEAR, C_QUADRATIC)
    assert (C_LINEAR, C_QUADRATIC) == (0.06, 1.5)  # LS-DYNA's *CONTROL_BULK_VISCOSITY defaults


@pytest.mark.parametrize("theta", [-0.2, -0.05, -1e-4, 0.0, 1e-4, 0.03])
def test_pressure_is_the_ls_dyna_gruneisen_form(theta):
    rho0, c0, s, g0 = 8.93, 3.94, 1.489, 2.02
    mu = -theta / (1.0 + theta)  # = ρ/ρ0 − 1 with ρ/ρ0 = 1/(1 + tr ε)
    e = 0.01
    if mu > 0:
        expect = rho0 * c0**2 * mu * (1 + (1 - g0 / 2) * mu) / (1 - (s - 1) * mu) ** 2 + g0 * e
    else:
        expect = rho0 * c0**2 * mu + g0 * e
    assert pressure(theta, e, P) == pytest.approx(expect, rel=1e-13, abs=1e-15)


def test_pressure_on_the_hugoniot_is_rho0_us_up():
    """With e = ½ p η (the Hugoniot energy), p = ρ0 c0² η/(1 − sη)² = ρ0 U_s u_p, U_s = c0 + s u_p."""
    for up in (0.2, 0.5, 1.0):
        us = 3.94 + 1.489 * up
        eta = up / us
        ph = 8.93 * us * up
        assert pressure(-eta, 0.5 * ph * eta, P) == pytest.approx(ph, rel=1e-12)


def test_viscosity_is_compression_only_and_its_work_goes_into_e():
    assert bulk_viscosity(-0.01, 0.5, 0.01, P) == 0.0
    rate, l = -0.2, 0.01
    rho = 8.93 / 0.99
    assert bulk_viscosity(-0.01, rate, l, P) == pytest.approx(rho * l * (1.5 * l * rate**2 - 0.06 * 3.94 * rate))
    p, q, e, w = point_update(-0.002, 0.0, 0.0, 0.0, 0.01, l, P)
    assert q > 0 and w == pytest.approx(q * 0.002)
    assert e == pytest.approx((0.5 * (p) + q) * 0.002, rel=1e-12)  # e = (½(p_n + p_n+1) + q)(−Δθ), p_n = 0


@pytest.mark.parametrize("up", [0.2, 0.5, 1.0])
def test_shock_speed_and_pressure_follow_the_hugoniot(up):
    us, p, state = shock_speed(up, P)
    expect = 3.94 + 1.489 * up
    assert abs(us - expect) / expect < 0.02, (us, expect)  # the 2 % (measured: < 0.04 %)
    assert abs(us - expect) / expect < 2e-3
    rh = 8.93 * us * up
    assert abs(p - rh) / rh < 0.02, (p, rh)
    kinetic, internal, viscous, work, _ = state
    piston_node = 0.5 * 8.93 * 0.005 / 2 * up**2  # the driven node's ½ m u_p², set at the first step
    assert (kinetic + internal) / (work + piston_node) == pytest.approx(1.0, abs=5e-3)
    assert kinetic == pytest.approx(internal, rel=0.02)  # a shock splits the work equally (½ p η each)
    assert 0 < viscous < internal


def test_a_material_without_mie_gruneisen_data_is_refused(capsys, tmp_path):
    with pytest.raises(ValueError, match="Mie–Grüneisen"):
        eos_params(MATERIALS["SiC"])
    scene = tmp_path / "s.toml"
    scene.write_text('[solver]\nkind = "fem"\n[chain]\nmaterial = "SiC"\n[effects]\neos = "mie-gruneisen"\n')
    assert main(["run", str(scene), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "effects.eos" in err[0] and "SiC" in err[0]
    assert not (tmp_path / "out").exists()
