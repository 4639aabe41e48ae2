"""Shared set-ups of the FEM tests: CI-sized problems, the discrete reference, MPI launches."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import fem  # noqa: F401  (dolfinx_solver first)
from fem.problem import FemProblem
from taperchain.model.materials.ti6al4v import TI6AL4V

ROOT = Path(__file__).resolve().parents[2]
MPIEXEC = Path(sys.executable).parent / "mpiexec"
SCRIPT = Path(__file__).with_name("mpi_script.py")

#: Seed Fig. 4.4 chain: N = 5, q = 0.07, head radius 5 mm, Ti6Al4V (ρ, D of the seed, ν = 0.342), 10 m/s.
FIG44_RADII = tuple(5.0 * 0.93**i for i in range(5))
#: CI mesh of the chain: h_contact 0.1 mm (≈ a/4 of the first pair); its head velocity is within
#: 0.04 % RMS of h_contact = 0.02 mm over 150 µs (docs/fem.md, refinement of the chain).
FIG44_CI = dict(h_contact_mm=0.1)


def fig44_problem(walls: str, *, duration_us: float = 150.0, **extra) -> FemProblem:
    return FemProblem.of(radii_mm=FIG44_RADII, material=TI6AL4V, head_wall=walls, tail_wall=walls,
                      velocity_m_s=10.0, duration_us=duration_us, sample_interval_us=0.1, **(FIG44_CI | extra))


def discrete_head_velocity(walls: str, *, duration_us: float = 150.0, youngs_factor: float = 1.0):
    """(t_us, head_v_m_s) of the discrete solver for the Fig. 4.4 chain; E scaled by youngs_factor."""
    from taperchain.model.scene import load_scene
    from taperchain.solvers import solve

    overrides = ["chain.grains=5", "chain.taper=0.07", f'walls.head="{walls}"', f'walls.tail="{walls}"',
                 f"run.duration_us={duration_us}"]
    if youngs_factor != 1.0:
        overrides.append(f"material.E_GPa={float(TI6AL4V.youngs_GPa * youngs_factor)!r}")
    head = solve(load_scene(overrides=overrides), series=("head_velocity",)).series["head_velocity"]
    return head.t_us, head.column("v_m_s")


def rms_difference(t_ref, v_ref, t, v) -> float:
    """RMS of v − v_ref on the reference's times (v interpolated linearly)."""
    return float(np.sqrt(np.mean((np.interp(t_ref, t, v) - v_ref) ** 2)))


def script_environment() -> dict:
    """The environment for a script under tests/: this checkout's packages first (a script's sys.path[0]
    is its own folder, so without it ``import fem`` would find whatever checkout the venv was installed from)."""
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def run_mpi(command: str, out: Path, *, ranks: int = 2, **arguments) -> dict:
    """Run ``mpi_script.py command`` on ``ranks`` ranks with the venv's MPICH; returns its JSON."""
    subprocess.run([str(MPIEXEC), "-n", str(ranks), sys.executable, str(SCRIPT), command, str(out),
                    json.dumps(arguments)], check=True, cwd=ROOT, timeout=900, env=script_environment())
    return json.loads(out.read_text())


def facet_pass(x, slaves, facets, d_search: float):
    """One node-to-facet contact pass (fem/contact_kernels.py; penalty 1, unit areas) of the nodes ``slaves``
    against ``facets`` of the points ``x`` (mm): (force on every point, the pass's stats row)."""
    from fem import contact_kernels as ck

    kinds = np.array([ck.PASS_FACET])
    facet_ptr = np.array([0, len(facets)])
    slave_ptr = np.array([0, len(slaves)])
    d = np.array([d_search])
    edge = np.zeros(len(x), dtype=np.bool_)  # the facets' own ends are free (no axis or mirror plane here)
    ck.free_boundary(facets, edge)
    grids = ck.build_grids(x, kinds, facet_ptr, facets, d, float(d_search))
    force = np.zeros_like(x)
    stats = np.zeros((1, ck.N_STATS))
    ck.contact_forces(x, kinds, np.array([True]), np.array([1.0]), d, np.array([1.0]), np.zeros(1), np.zeros(1),
                      slave_ptr, slaves, np.ones(len(slaves)), facet_ptr, facets, grids, edge, force, stats, np.zeros(1),
                      np.zeros((len(slaves), x.shape[1])), np.zeros(len(slaves), dtype=np.bool_))
    return force, stats[0]
