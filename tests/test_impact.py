"""Single impacts (taperchain/model/impact.py) with the discrete solver: one sphere on a wall, two spheres.

The references are Hertz's closed forms (taperchain/model/hertz.py), the contact time counted as
taperchain/model/events.py counts it (the force above CONTACT_ON_FRACTION of its peak:
hertz.contact_time_above_us), Walton–Braun's e = √(1 − ω), and the FEM's own restitution for the
continuum-calibrated law.
"""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from discrete.solver import solve
from taperchain.model import hertz
from taperchain.model.events import CONTACT_ON_FRACTION
from taperchain.model.materials.ti6al4v import TI6AL4V
from taperchain.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
CALIBRATION = ROOT / "taperchain" / "model" / "calibration"
RADIUS_MM = 5.0
SPEED_MM_US = 0.01   # the default scene's 10 m/s
WALL = ["chain.grains=1", "walls.head=none", "walls.tail=rigid"]
PAIR = ["chain.grains=2", "chain.taper=0", "walls.head=none", "walls.tail=none"]


def run(*overrides):
    return solve(load_scene(overrides=list(overrides)))


def closed_form(kind: str):
    """(Hertz numbers, the contact time above the closing threshold) of the sphere on a rigid wall or the pair."""
    mass = 4.0 / 3.0 * math.pi * RADIUS_MM**3 * TI6AL4V.density_mg_mm3
    if kind == "wall":
        m_star, r_star, e_star = mass, RADIUS_MM, TI6AL4V.plane_modulus_GPa
    else:
        m_star, r_star, e_star = 0.5 * mass, 0.5 * RADIUS_MM, 0.5 * TI6AL4V.plane_modulus_GPa
    h = hertz.hertz_impact(reduced_mass_mg=m_star, reduced_radius_mm=r_star, modulus_GPa=e_star,
                           speed_mm_us=SPEED_MM_US)
    strength = hertz.strength(r_star, 0.75 / e_star)
    return h, hertz.contact_time_above_us(m_star, strength, SPEED_MM_US, CONTACT_ON_FRACTION)


def table_e(pair: str, law: str, v_m_s: float) -> float:
    """e at ``v_m_s`` of a shipped FEM calibration table (v_m_s,e rows under # provenance)."""
    lines = (CALIBRATION / f"ti6al4v_{pair}_{law}.csv").read_text(encoding="utf-8").splitlines()
    rows = [ln.split(",") for ln in lines if ln and not ln.startswith("#")][1:]
    return {float(v): float(e) for v, e in rows}[v_m_s]


@pytest.mark.parametrize("kind, overrides", [("wall", WALL), ("pair", PAIR)])
def test_an_elastic_impact_is_hertz(kind, overrides):
    r = run(*overrides)
    o, dt = r.observables, r.cost.dt_us
    h, above = closed_form(kind)
    # lossless Verlet: the rebound speed is the approach speed (measured e − 1: 1e-11 wall, 1e-8 pair)
    assert o.restitution_e == pytest.approx(1.0, abs=1e-6)
    # on the samples (every step): each end within one step of the crossing, plus Verlet's O(dt²)
    assert abs(o.t_contact_us - above) < 2.5 * dt
    assert above < h.t_c_us and o.t_contact_us < h.t_c_us   # the threshold cuts both ends (0.68 %)
    assert o.F_max_kN == pytest.approx(h.F_max_kN, rel=1e-6)   # the largest sample of a flat peak
    assert o.delta_p_mm == 0.0   # Hertz unloads along its loading curve
    if kind == "pair":   # equal masses: the struck grain leaves at (1 + e)/2·v0, its KE the E_K plateau
        assert o.E_K == pytest.approx(((1.0 + o.restitution_e) / 2.0) ** 2, rel=1e-9)


def test_the_threshold_contact_time_is_hertz_without_a_threshold():
    h, _ = closed_form("wall")
    mass = 4.0 / 3.0 * math.pi * RADIUS_MM**3 * TI6AL4V.density_mg_mm3
    strength = hertz.strength(RADIUS_MM, 0.75 / TI6AL4V.plane_modulus_GPa)
    assert hertz.contact_time_above_us(mass, strength, SPEED_MM_US, 1e-30) == pytest.approx(h.t_c_us, rel=1e-12)
    # F/F_max = 1e-3 at δ/δ_m = 1e-2, reached after δ_m·1e-2/v of the t_c = 2·I(5/2)·δ_m/v, at both ends
    expected = h.t_c_us * (1.0 - 2.0 * 0.01 / (2.0 * hertz.overlap_integral(2.5)))
    assert hertz.contact_time_above_us(mass, strength, SPEED_MM_US, 1e-3) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("kind, overrides", [("wall", WALL), ("pair", PAIR)])
def test_walton_braun_gives_the_scene_s_restitution_converging_in_the_step(kind, overrides):
    omega = 0.36   # e = √(1 − ω) = 0.8
    errors = []
    for fraction in (1 / 1500, 1 / 3000):
        r = run(*overrides, f"contact.restitution={omega}", f"run.contact_time_fraction={fraction}")
        errors.append(abs(r.observables.restitution_e - math.sqrt(1.0 - omega)))
        assert r.observables.delta_p_mm == 0.0   # (1 − ω)·F unloads to δ = 0
    # measured 4.1e-6 (wall), 1.1e-6 (pair) at the auto step; the located switch is second order in dt
    assert errors[0] < 1e-4
    assert errors[1] < 0.5 * errors[0]


def test_the_continuum_plastic_law_gives_back_the_fem_restitution_and_leaves_an_indentation():
    # the law's unloading is fitted so that each FEM impact gets back its e (taperchain/model/contact_law.py);
    # the FEM sphere-on-wall table at 30 m/s (taperchain/model/calibration/) is the same FEM's e. Measured 1e-5
    r = run(*WALL, "contact.law=continuum-plastic", "impact.velocity_m_s=30")
    o = r.observables
    assert o.restitution_e == pytest.approx(table_e("sphere_wall", "johnson-cook", 30.0), rel=0.01)
    elastic = hertz.sphere_on_wall(TI6AL4V, RADIUS_MM, 0.03, wall="rigid")
    assert 0.0 < o.delta_p_mm < elastic.delta_max_mm   # measured 0.123 mm of 0.135


def test_two_grains_against_a_wall_have_no_restitution_but_their_contact_time():
    # the 2–tail wall contact closes while 1–2 is closed: not an isolated impact, e undefined
    r = run("chain.grains=2", "walls.head=none", "walls.tail=rigid")
    assert r.observables.restitution_e is None
    assert r.observables.t_contact_us > 0.0 and r.observables.F_max_kN > 0.0


def test_a_chain_has_no_impact_observables_and_is_unchanged():
    r = run("chain.grains=3")
    o = r.observables
    assert (o.restitution_e, o.t_contact_us, o.F_max_kN, o.delta_p_mm) == (None, None, None, None)


def test_a_sphere_without_a_wall_to_hit_has_none():
    r = run("chain.grains=1", "walls.head=none", "walls.tail=none", "run.duration_us=30")
    o = r.observables
    assert (o.restitution_e, o.t_contact_us, o.F_max_kN) == (None, None, None)


def test_the_series_asked_for_keep_their_interval():
    r = solve(load_scene(overrides=WALL + ["outputs.interval_us=0.05"]), series=("velocities",))
    assert set(r.series) == {"head_velocity", "velocities"}
    t = r.series["velocities"].t_us
    dt = r.cost.dt_us
    assert t[1] - t[0] == pytest.approx(round(0.05 / dt) * dt, rel=1e-12)   # the interval in whole steps, as ever
    assert t[-1] == pytest.approx(r.cost.steps * dt, rel=1e-12)
    assert r.observables.restitution_e == pytest.approx(1.0, abs=1e-6)


def cli_json(*overrides):
    """(summary, stderr) of ``taperchain run --json`` with ``--set`` overrides, in its own process."""
    argv = ["run", "--json"] + [a for o in overrides for a in ("--set", o)]
    proc = subprocess.run([sys.executable, "-m", "taperchain.cli", *argv], capture_output=True, text=True,
                          cwd=ROOT, env=os.environ | {"PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout), proc.stderr


def test_one_body_warns_on_stderr_and_in_the_json_and_a_chain_does_not():
    summary, err = cli_json(*WALL)
    lines = [ln for ln in err.splitlines() if "one body" in ln]
    assert len(lines) == 1 and "E_K" in lines[0] and "Traceback" not in err
    assert any("one body" in w for w in summary["warnings"])
    for key in ("restitution_e", "t_contact_us", "F_max_kN", "delta_p_mm"):
        assert summary[key] is not None
    summary, err = cli_json("chain.grains=5")
    assert "one body" not in err and not any("one body" in w for w in summary["warnings"])
    assert summary["restitution_e"] is None and summary["t_contact_us"] is None


def test_the_human_summary_names_the_impact_for_one_body():
    proc = subprocess.run([sys.executable, "-m", "taperchain.cli", "run", *[a for o in WALL for a in ("--set", o)]],
                          capture_output=True, text=True, cwd=ROOT, env=os.environ | {"PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr
    line = next(ln for ln in proc.stdout.splitlines() if ln.strip().startswith("impact"))
    assert "e 1.000000" in line and "t_c" in line and "F_max" in line and "δ_p 0 mm" in line
