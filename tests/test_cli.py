"""The command line: the run outputs, and bad input as one-line errors with exit 2."""
import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from taperchain.cli import main

ROOT = Path(__file__).resolve().parents[1]


def cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------
# Bad input: each case names the key, gives the allowed range, exits 2,
# prints no traceback and leaves no output directory behind.

BAD = [
    (["--set", "chain.grain=20"], "chain.grain", "did you mean 'chain.grains'"),
    (["--set", "chian.grains=20"], "chian", "did you mean 'chain'"),
    (["--set", "chain.grains=ten"], "chain.grains", "integer"),
    (["--set", "chain.grains=2.5"], "chain.grains", "integer"),
    (["--set", "chain.grains=0"], "chain.grains", "[1,"),
    (["--set", "chain.taper=1.0"], "chain.taper", "[0.0, 1.0)"),
    (["--set", "chain.taper=-0.1"], "chain.taper", "[0.0, 1.0)"),
    (["--set", "chain.kind=decorated", "--set", "chain.grains=6"], "chain.grains", "odd"),
    (["--set", "chain.kind=decorated", "--set", "chain.grains=5", "--set", "chain.interstitial=0"],
     "chain.interstitial", "(0.0, 1.0]"),
    (["--set", "chain.kind=decorated", "--set", "chain.grains=5", "--set", "chain.interstitial=-0.2"],
     "chain.interstitial", "(0.0, 1.0]"),
    (["--set", "contact.restitution=1.0"], "contact.restitution", "[0.0, 1.0)"),
    (["--set", "contact.restitution=-0.01"], "contact.restitution", "[0.0, 1.0)"),
    (["--set", "contact.exponent=1.0"], "contact.exponent", "(1.0,"),
    (["--set", "contact.exponent=0.5"], "contact.exponent", "(1.0,"),
    (["--set", "impact.velocity_m_s=0"], "impact.velocity_m_s", "(0.0,"),
    (["--set", "impact.velocity_m_s=-10"], "impact.velocity_m_s", "(0.0,"),
    (["--set", "run.timestep_us=5"], "run.timestep_us", "too large to be stable"),
    (["--set", "run.timestep_us=0"], "run.timestep_us", "(0.0,"),
    (["--set", "chain.material=unobtainium"], "chain.material", "allowed: SiC, Ti6Al4V, Cu, steel"),
    (["--set", "chain.material=Sic"], "chain.material", "did you mean 'SiC'"),
    (["--set", "material.nu=0.7"], "material.nu", "(-1.0, 0.5)"),
    (["--set", "material.E_GPa=-3"], "material.E_GPa", "(0.0, 10000.0)"),
    (["--set", "mesh.dim=3"], "mesh.dim", "applies to the fem and hybrid solvers only"),
    (["--set", "effects.plasticity=linear"], "effects.plasticity", "applies to the fem and hybrid solvers only"),
    (["--set", "solver.kind=fem", "--set", "contact.exponent=3"], "contact.exponent",
     "applies to the discrete solver only"),
    (["--set", "outputs.series=['fields']"], "outputs.series", "not a series of the discrete solver"),
    (["--set", "walls.tail=soft"], "walls.tail", "allowed: elastic, rigid, none"),
    (["--set", "impact.end=middle"], "impact.end", "allowed: large, small"),
    (["--set", "chain.kind=custom"], "chain.radii_mm", "required"),
    (["--set", "chain.kind=custom", "--set", "chain.radii_mm=[5, -1]"], "chain.radii_mm", "> 0"),
    (["--set", "chain.radii_mm=[5, 4]"], "chain.radii_mm", "only for chain.kind"),
    (["--set", "chain.interstitial=0.3"], "chain.interstitial", "only for chain.kind"),
    (["--set", "outputs.series=['head_velocity', 'pressure']"], "outputs.series", "unknown 'pressure'"),
    (["--set", "run.integrator=yoshida4", "--set", "contact.restitution=0.05"], "run.integrator", "restitution = 0"),
    (["--set", "chain.grains"], "chain.grains", "section.key=value"),
]


@pytest.mark.parametrize("argv, key, phrase", BAD, ids=[b[1] + ":" + " ".join(b[0][1::2]) for b in BAD])
def test_bad_input_is_one_line_exit_2_no_output(capsys, tmp_path, argv, key, phrase):
    out_dir = tmp_path / "out"
    code, out, err = cli(capsys, "run", *argv, "--out", str(out_dir))
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("taperchain: error: ")
    assert key in lines[0] and phrase in lines[0], lines[0]
    assert "Traceback" not in err
    assert not out_dir.exists()
    assert list(tmp_path.iterdir()) == []   # no staging folder left either


def test_plot_needs_an_output_directory(capsys):
    code, _, err = cli(capsys, "run", "--plot")
    assert code == 2 and "--plot" in err and len(err.strip().splitlines()) == 1


def test_bad_scene_file(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[chain]\ngrains = \n")
    code, _, err = cli(capsys, "run", str(bad))
    assert code == 2 and "not valid TOML" in err and len(err.strip().splitlines()) == 1
    code, _, err = cli(capsys, "run", str(tmp_path / "missing.toml"))
    assert code == 2 and "not found" in err
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00\x81 not text")
    code, _, err = cli(capsys, "run", str(binary))
    assert code == 2 and "not a text (UTF-8) file" in err and len(err.strip().splitlines()) == 1
    code, _, err = cli(capsys, "run", str(tmp_path))
    assert code == 2 and "is a directory" in err and "Traceback" not in err


def test_unwritable_output_is_one_line(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    code, _, err = cli(capsys, "run", "--out", str(blocker / "sub" / "out"))
    assert code == 2 and err.startswith("taperchain: error: --out") and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_fem_request_with_a_discrete_key_is_refused_cleanly(capsys, tmp_path):
    code, _, err = cli(capsys, "run", "--set", "solver.kind=fem", "--set", "contact.exponent=3",
                       "--out", str(tmp_path / "o"))
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "contact.exponent" in err and "discrete" in err
    assert not (tmp_path / "o").exists()


def test_console_script_exit_code_without_traceback():
    proc = subprocess.run([sys.executable, "-m", "taperchain.cli", "run", "--set", "chain.grains=0"],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


# --------------------------------------------------------------------------
# Good runs


def test_json_summary_has_the_promised_fields(capsys):
    code, out, _ = cli(capsys, "run", "--json")
    assert code == 0
    summary = json.loads(out)
    for key in ("E_K", "F_out_kN", "KE_in_J", "t_peak_us", "energy_error", "steps", "grain_steps", "kernel_s"):
        assert key in summary
    # KE_in = ½ m v², m = 4/3 π r³ ρ for the 5 mm Ti6Al4V head at 10 m/s
    mass = 4 / 3 * 3.141592653589793 * 5.0**3 * 4.42
    assert summary["KE_in_J"] == pytest.approx(0.5 * mass * 0.01**2, rel=1e-12)
    assert summary["grain_steps"] == 10 * summary["steps"]
    assert abs(summary["energy_error"]) < 2e-6  # measured 9.1e-8 (22×: Verlet's O(dt²) at the auto step)


def test_out_writes_series_with_units(capsys, tmp_path):
    scene = ROOT / "scenes" / "lossy_sic.toml"
    code, out, _ = cli(capsys, "run", str(scene), "--out", str(tmp_path / "o"), "--json", "--plot")
    assert code == 0
    files = {p.name for p in (tmp_path / "o").iterdir()}
    assert (tmp_path / "o" / "overview.png").stat().st_size > 20_000   # four panels: head v, KE, energy, force
    assert {"head_velocity.csv", "kinetic_energy.csv", "contact_forces.csv", "energy.csv",
            "series.npz", "summary.json", "scene.toml"} <= files
    assert "positions.csv" not in files            # not asked for, not written
    with open(tmp_path / "o" / "head_velocity.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t_us", "v_m_s"]
    assert float(rows[1][1]) == pytest.approx(10.0)
    # 500 µs sampled every 0.5 µs
    assert float(rows[-1][0]) == pytest.approx(500.0, abs=0.5)
    with open(tmp_path / "o" / "energy.csv") as fh:
        header = next(csv.reader(fh))
    assert header == ["t_us", "KE_J", "PE_J", "E_J"]
    # the scene record is itself a valid scene that reproduces the run
    from taperchain.model.scene import load_scene
    again = load_scene(tmp_path / "o" / "scene.toml")
    assert again.contact.restitution == 0.05 and again.chain.material == "SiC"


#: Scenes whose full run is a study (minutes to hours), run here for their first moments only.
FIRST_HALF_US = ["--set", "run.duration_us=0.5", "--set", 'outputs.series=["head_velocity"]']
SHORTENED = {"fig4_5_fem.toml": FIRST_HALF_US,
             # the whole Taylor cylinder is tests/fem/test_taylor.py's (the scene at R/5 against the study)
             "taylor_cu_190.toml": FIRST_HALF_US,
             # the whole runs are the studies' (docs/figures.md); 3-D against axisymmetric is
             # tests/comparisons/test_fig43.py's
             "fig4_1_plane_strain.toml": FIRST_HALF_US, "fig4_3_fem.toml": FIRST_HALF_US,
             # the hybrid's N = 20 copper chain at 500 m/s (about 3 h serial by its probe, docs/hybrid.md)
             "hybrid_cu_n20.toml": FIRST_HALF_US}
#: |energy_error| bounds of the shortened scenes: measured 1.8e-4 (Fig. 4.5), 1.9e-3 (the rod's flat face meeting
#: the wall), 8.8e-4 (plane-strain striker at 2.5 mm/µs), 3.0e-6 (Fig. 4.3, 3-D quarter, small strain), 1.8e-4 (the
#: hybrid's FEM spheres)
SHORTENED_ENERGY = {"fig4_5_fem.toml": 4e-3, "taylor_cu_190.toml": 0.02, "fig4_1_plane_strain.toml": 1e-2,
                    "fig4_3_fem.toml": 1e-4, "hybrid_cu_n20.toml": 4e-3}


def ode_E_K(path: Path) -> float:
    """E_K of the scene from the event-located DOP853 solution (discrete/odeint.py), another integrator."""
    from discrete.odeint import solve_ivp_chain
    from taperchain.model.scene import load_scene

    return solve_ivp_chain(load_scene(path), rtol=1e-10).observables.E_K


def discrete_E_K(path: Path, *overrides: str) -> float:
    from taperchain.model.scene import load_scene
    from taperchain.solvers import solve

    return solve(load_scene(path, list(overrides))).observables.E_K


def check_hertz_wall(summary, path):
    # one grain on an elastic wall: Hertz's closed forms (taperchain.model.hertz, Johnson §11.4): the peak force,
    # at half the contact time (the impact is symmetric in time). Measured 1.4e-9 and 1.0e-9 relative
    from taperchain.model import hertz
    from taperchain.model.materials.ti6al4v import TI6AL4V

    exact = hertz.sphere_on_wall(TI6AL4V, 5.0, 0.01, wall="elastic")
    assert summary["F_out_kN"] == pytest.approx(exact.F_max_kN, rel=3e-8)
    assert summary["t_F_out_us"] == pytest.approx(0.5 * exact.t_c_us, rel=3e-8)
    # its single-impact observables (model/impact.py): measured e − 1 = 1.0e-11, t_c 0.3 steps from the closed form
    # of the force above 1e-3 of its peak (model/events.py), F_max 1.1e-9 from Hertz
    from taperchain.model.events import CONTACT_ON_FRACTION

    mass = 4 / 3 * 3.141592653589793 * 5.0**3 * TI6AL4V.density_mg_mm3
    strength = hertz.strength(5.0, 0.75 / (0.5 * TI6AL4V.plane_modulus_GPa))
    above = hertz.contact_time_above_us(mass, strength, 0.01, CONTACT_ON_FRACTION)
    assert summary["restitution_e"] == pytest.approx(1.0, abs=1e-9)
    assert abs(summary["t_contact_us"] - above) < 2.5 * summary["dt_us"]
    assert summary["F_max_kN"] == pytest.approx(exact.F_max_kN, rel=1e-7)
    assert summary["delta_p_mm"] == 0.0 and any("one body" in w for w in summary["warnings"])


#: Each example scene's reference: the seed's number with its own words, a closed form, or another solver.
#: Measured |ΔE_K| against DOP853 (rtol 1e-10): default 4.8e-8, decorated 3.4e-9, Fig. 4.4 1.2e-7, N = 20
#: 7.9e-8, reversed 2.4e-8; each bound is about 20× that.
REFERENCES = {
    "default.toml": lambda s, p: s["E_K"] == pytest.approx(ode_E_K(p), abs=1e-6),
    # seed §3.3.1, "only about 10 %" (measured 0.0953); and DOP853
    "decorated_f03.toml": lambda s, p: (s["E_K"] == pytest.approx(0.10, abs=0.01)
                                        and s["E_K"] == pytest.approx(ode_E_K(p), abs=1e-7)),
    "fig4_4_discrete.toml": lambda s, p: s["E_K"] == pytest.approx(ode_E_K(p), abs=2.5e-6),
    "hertz_wall.toml": check_hertz_wall,
    # DOP853 takes 15 s on this lossy chain: the same Verlet at a quarter of the step instead (convergence in
    # dt; measured 6e-8 against DOP853, the O(dt²) error of the auto step)
    "lossy_sic.toml": lambda s, p: s["E_K"] == pytest.approx(
        discrete_E_K(p, f"run.contact_time_fraction={1 / 6000}"), abs=1e-6),
    # seed eq. 2.17's prefactor A = 0.35544 (§2.4; measured 0.355477) and DOP853
    "monodisperse_N20.toml": lambda s, p: (s["E_K"] == pytest.approx(0.35544, abs=5e-4)
                                           and s["E_K"] == pytest.approx(ode_E_K(p), abs=2e-6)),
    "reversed_taper.toml": lambda s, p: s["E_K"] == pytest.approx(ode_E_K(p), abs=5e-7),
    # the FEM chain against the discrete chain of scenes/fig4_4_discrete.toml: the FEM's contacts are ~3 %
    # stiffer than Hertz (test_hertz.py), measured E_K +1.22 % (0.9035 vs 0.8926)
    "fig4_4_fem.toml": lambda s, p: s["E_K"] == pytest.approx(discrete_E_K(ROOT / "scenes" / "fig4_4_discrete.toml"),
                                                              rel=0.025),
    # plastic chain against the discrete bridge: the same chain with contact.restitution = "fem-calibrated" (the
    # FEM's single-impact e(v) tables, rate-free): measured FEM 0.388 vs 0.397 (−2.2 %); 6 % allowed, the rate
    # term's own effect on this chain being 4.9 % (docs/plasticity.md: 0.370 → 0.388)
    "fig4_4_fem_plastic.toml": lambda s, p: s["E_K"] == pytest.approx(
        discrete_E_K(ROOT / "scenes" / "fig4_4_discrete.toml", 'contact.restitution="fem-calibrated"'), rel=0.06),
}


@pytest.mark.parametrize("path", sorted((ROOT / "scenes").glob("*.toml")), ids=lambda p: p.name)
def test_example_scenes_run(capsys, path):
    code, out, _ = cli(capsys, "run", str(path), "--json", *SHORTENED.get(path.name, []))
    assert code == 0
    summary = json.loads(out)
    if path.name in SHORTENED:  # the plastic copper scenes: the first 0.5 µs of the impact, its account closed
        assert abs(summary["energy_error"]) < SHORTENED_ENERGY[path.name] and summary["plastic_work_J"] > 0.0
        assert 0.5 - 1e-9 <= summary["t_end_us"] <= 0.5 + summary["dt_us"] + 1e-9  # a fixed step ends past 0.5
        return
    assert 0.0 < summary["E_K"] <= 1.0
    assert path.name in REFERENCES, f"{path.name}: an example scene needs its reference value here"
    check = REFERENCES[path.name](summary, path)
    assert check is None or check, (path.name, summary["E_K"])
