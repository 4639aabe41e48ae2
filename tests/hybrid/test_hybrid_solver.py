"""The hybrid solver through the scene layer: k = N is the FEM run, k = 0 the discrete run, the energy account
closes over both parts, and bad hybrid keys are one-line errors (exit 2)."""
import numpy as np
import pytest

from taperchain.cli import main
from taperchain.model.scene import load_scene
from taperchain.solvers import solve

#: A CI-sized chain: three Ti6Al4V spheres from 2 mm, q = 0.07, free ends, 10 m/s; meshes a/5 at the poles.
CHAIN = ["chain.grains=3", "chain.taper=0.07", "chain.head_radius_mm=2", "walls.head=none", "walls.tail=none",
         "mesh.h_contact_mm=0.031", "mesh.h_bulk_mm=0.25"]
SERIES = ("head_velocity", "velocities", "kinetic_energy", "contact_forces", "energy")


def run(kind, *extra, k=None):
    hybrid = [f"hybrid.fem_spheres={k}"] if k is not None else []
    return solve(load_scene(overrides=CHAIN + [f"solver.kind={kind}"] + hybrid + list(extra)), series=SERIES)


def test_with_every_sphere_meshed_the_hybrid_is_the_fem_run():
    fem, hybrid = run("fem", "run.duration_us=6"), run("hybrid", "run.duration_us=6", k=3)
    assert hybrid.solver == "hybrid" and hybrid.details["fem_spheres"] == 3
    assert hybrid.observables == fem.observables
    for name, s in fem.series.items():
        assert np.array_equal(hybrid.series[name].values, s.values), name  # bit for bit: the FEM's code path


def test_with_no_sphere_meshed_the_hybrid_is_the_discrete_run():
    # the whole chain on the hybrid's tail integrator, on the discrete solver's step: the same Verlet
    discrete = solve(load_scene(overrides=CHAIN[:5]), series=("velocities",))
    hybrid = solve(load_scene(overrides=CHAIN[:5] + ["solver.kind=hybrid", "hybrid.fem_spheres=0"]),
                   series=("velocities",))
    d, h = discrete.series["velocities"], hybrid.series["velocities"]
    v0 = 10.0
    end = min(d.t_us[-1], h.t_us[-1])
    keep = d.t_us <= end
    for i in range(3):
        diff = np.interp(d.t_us[keep], h.t_us, h.values[:, i]) - d.values[keep, i]
        assert np.max(np.abs(diff)) / v0 < 1e-9  # measured
    assert hybrid.observables.E_K == pytest.approx(discrete.observables.E_K, rel=1e-6)  # measured
    # the same Verlet ends with the same energy (measured 8e-16 apart); along the way its energy swings O(Δt²)
    # inside the contacts, which the hybrid's samples (10 per discrete interval) see: measured 2.3e-7 of KE_in
    assert hybrid.observables.energy_final_J == pytest.approx(discrete.observables.energy_final_J, rel=1e-12)
    assert hybrid.observables.energy_error < 1e-6


@pytest.fixture(scope="module")
def coupled():
    return run("hybrid", k=1)


def test_the_energy_account_closes_over_both_parts(coupled):
    o, e = coupled.observables, coupled.series["energy"]
    assert o.energy_error < 1e-6  # measured
    columns = e.columns
    for term in ("tail_kinetic_J", "tail_contact_J", "interface_J"):
        assert term in columns
    total = e.column("E_J")
    parts = sum(e.column(c) for c in columns if c.endswith("_J") and c != "E_J" and not c.startswith("vibration"))
    assert np.allclose(parts, total, rtol=1e-12, atol=1e-15)
    tail = e.column("tail_kinetic_J")
    assert tail[0] == 0.0 and tail[-1] > 0.5 * o.KE_in_J  # most of the energy has reached the discrete grains
    assert coupled.details["momentum_error"] < 1e-10  # measured (the same impulse on both sides each step)


def test_the_run_has_every_body_and_contact_and_e_k_on_the_real_tail_grain(coupled):
    v = coupled.series["velocities"]
    assert v.columns == ("v_1_m_s", "v_2_m_s", "v_3_m_s")
    assert coupled.series["contact_forces"].columns == ("F_1_2_kN", "F_2_3_kN")
    ke = coupled.series["kinetic_energy"]
    tail_ke = ke.column("ke_3_J")
    assert coupled.observables.E_K == pytest.approx(tail_ke.max() / coupled.observables.KE_in_J, rel=1e-3)
    assert coupled.observables.E_K > 0.5
    assert coupled.details["grains"] == 3 and coupled.details["tail_grains"] == 2


BAD = [
    (["--set", "solver.kind=hybrid", "--set", "hybrid.fem_spheres=11"], "hybrid.fem_spheres", "[0, 10]"),
    (["--set", "solver.kind=hybrid", "--set", "hybrid.fem_spheres=-1"], "hybrid.fem_spheres", "[0,"),
    (["--set", "solver.kind=hybrid", "--set", "hybrid.fem_spheres=1.5"], "hybrid.fem_spheres", "integer"),
    (["--set", "hybrid.fem_spheres=2"], "hybrid.fem_spheres", "applies to the hybrid solver only"),
    (["--set", "solver.kind=hybrid", "--set", "hybrid.fem_sphere=2"], "hybrid.fem_sphere", "did you mean"),
    (["--set", "solver.kind=hybrid", "--set", "contact.exponent=3"], "contact.exponent",
     "applies to the discrete solver only"),
    (["--set", "solver.kind=hybrid", "--set", "outputs.series=['positions']"], "outputs.series", "not recorded by the hybrid solver"),
    (["--set", "solver.kind=hybrid", "--set", "contact.law=continuum-elastic", "--set", "hybrid.finite_grain=false"],
     "hybrid.finite_grain", 'applies to contact.law = "hertz" only'),
    (["--set", "solver.kind=hybrid", "--set", "hybrid.fem_spheres=1", "--set", "walls.head=none", "--set", "chain.material=Cu",
      "--set", "effects.plasticity=johnson-cook", "--set", "effects.finite_strain=true", "--set", "mesh.patch_factor=1",
      "--set", "impact.velocity_m_s=100"], "mesh.patch_factor", "patch at the interface of FEM sphere 1 and grain 2"),
]


@pytest.mark.parametrize("argv, key, phrase", BAD, ids=[" ".join(b[0][1::2]) for b in BAD])
def test_bad_hybrid_input_is_one_line_exit_2(capsys, tmp_path, argv, key, phrase):
    out_dir = tmp_path / "out"
    code = main(["run", *argv, "--out", str(out_dir)])
    _, err = capsys.readouterr()
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("taperchain: error: "), err
    assert key in lines[0] and phrase in lines[0], lines[0]
    assert not out_dir.exists()


def test_a_coupled_hybrid_is_estimated_as_the_fem_run_is(monkeypatch):
    # a finite-strain hybrid's step falls as its cells thin: like a FEM run, it must be probed (fem/cost.py), or its
    # estimate is the first step's (scenes/hybrid_cu_n20.toml: 23 s at the first step, 1e4 s by the probe)
    import fem.run

    class Asked(Exception):
        pass

    def record(problem, *, comm, progress=None, probe=False):
        raise Asked(probe)

    monkeypatch.setattr(fem.run, "run_problem", record)
    with pytest.raises(Asked) as asked:
        run("hybrid", "run.duration_us=1", k=1)
    assert asked.value.args == (True,)
