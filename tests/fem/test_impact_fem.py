"""Single-impact observables of the FEM (taperchain/model/impact.py): a sphere on a rigid wall, elastic and plastic.

scenes/hertz_wall.toml (R = 5 mm Ti6Al4V at 10 m/s) on the FEM with a rigid wall, its automatic CI mesh
(h_contact = a/10) and sampling, 1.3 Hertz contact times. References: the contact time as
taperchain/model/events.py counts it for a Hertz impact (hertz.contact_time_above_us) with the finite-sphere
correction the converged FEM measured, t_c/t_c,Hertz − 1 = −0.305·a/R (docs/fem.md, "Hertz"); the shipped FEM
calibration table's e (taperchain/model/calibration/, written by the same FEM with h_contact = a/10).
"""
import math
from pathlib import Path

import pytest

from taperchain import api
from taperchain.model import hertz
from taperchain.model.events import CONTACT_ON_FRACTION
from taperchain.model.materials.ti6al4v import TI6AL4V
from taperchain.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
RADIUS_MM, SPEED_M_S = 5.0, 10.0
HERTZ = hertz.sphere_on_wall(TI6AL4V, RADIUS_MM, SPEED_M_S / 1000.0, wall="rigid")
#: The finite sphere's contact is shorter than Hertz's half-space by this × a/R (docs/fem.md, converged meshes).
FINITE_SPHERE_T_C = -0.305


def wall_impact(*overrides):
    scene = load_scene(ROOT / "scenes" / "hertz_wall.toml",
                       ["solver.kind=fem", "walls.tail=rigid", "outputs.series=[]", "outputs.interval_us=auto",
                        "run.timestep_us=auto", f"run.duration_us={1.3 * HERTZ.t_c_us:.4f}", *overrides])
    return api.solve(scene, series=(), progress=False)


def table_e(v_m_s: float) -> float:
    lines = (ROOT / "taperchain" / "model" / "calibration" / "ti6al4v_sphere_wall_johnson-cook.csv").read_text(
        encoding="utf-8").splitlines()
    rows = [ln.split(",") for ln in lines if ln and not ln.startswith("#")][1:]
    return {float(v): float(e) for v, e in rows}[v_m_s]


def test_an_elastic_sphere_rebounds_with_e_1_and_the_finite_sphere_contact_time():
    o = wall_impact().observables
    mass = 4.0 / 3.0 * math.pi * RADIUS_MM**3 * TI6AL4V.density_mg_mm3
    strength = hertz.strength(RADIUS_MM, 0.75 / TI6AL4V.plane_modulus_GPa)
    above = hertz.contact_time_above_us(mass, strength, SPEED_M_S / 1000.0, CONTACT_ON_FRACTION)
    expected = above * (1.0 + FINITE_SPHERE_T_C * HERTZ.radius_mm / RADIUS_MM)
    # measured: e 0.99954 (the rest rings in the sphere), t_c +0.81 % on 16.156 µs (the CI mesh is coarser)
    assert o.restitution_e == pytest.approx(1.0, rel=0.01)
    assert o.t_contact_us == pytest.approx(expected, rel=0.02)
    assert o.F_max_kN == pytest.approx(HERTZ.F_max_kN, rel=0.08)   # measured +4.6 % (the finite sphere: +0.442 a/R)
    assert o.delta_p_mm == 0.0


def test_a_johnson_cook_sphere_keeps_a_dent_and_gives_the_calibration_table_s_e():
    o = wall_impact("effects.plasticity=johnson-cook").observables
    # measured: e 0.643878 against the table's 0.64388, δ_p 0.0350 mm (the elastic δ_max is 0.0571 mm)
    assert o.restitution_e == pytest.approx(table_e(SPEED_M_S), rel=0.02)
    assert 0.0 < o.delta_p_mm < HERTZ.delta_max_mm


def test_two_free_spheres_part_with_e_1_and_a_hertz_contact_time():
    pair = hertz.sphere_pair(TI6AL4V, RADIUS_MM, RADIUS_MM, SPEED_M_S / 1000.0)
    scene = load_scene(overrides=["solver.kind=fem", "chain.grains=2", "chain.taper=0", "walls.head=none",
                                  "walls.tail=none", f"run.duration_us={1.3 * pair.t_c_us:.4f}"])
    o = api.solve(scene, series=(), progress=False).observables
    mass = 4.0 / 3.0 * math.pi * RADIUS_MM**3 * TI6AL4V.density_mg_mm3
    strength = hertz.strength(0.5 * RADIUS_MM, 0.75 / (0.5 * TI6AL4V.plane_modulus_GPa))
    above = hertz.contact_time_above_us(0.5 * mass, strength, SPEED_M_S / 1000.0, CONTACT_ON_FRACTION)
    assert o.restitution_e == pytest.approx(1.0, rel=0.01)   # measured 0.99988
    # equal masses: momentum and e give the struck sphere (1 + e)/2·v0, whose KE is E_K's plateau
    assert o.E_K == pytest.approx(((1.0 + o.restitution_e) / 2.0) ** 2, rel=1e-6)
    # the finite spheres are stiffer than Hertz's half-spaces (tests/fem/test_hertz.py: the pair −2.7 % at 10 m/s)
    assert 0.95 * above < o.t_contact_us < above   # measured 18.717 µs, −2.4 % on 19.18
    assert o.delta_p_mm == 0.0
