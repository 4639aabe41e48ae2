"""Continuum model: explicit elastodynamics with frictionless contact of a few spheres (DOLFINx 0.11).

Replaces the seed's ALEGRA hydrocode runs (chapter 4). One module per concept:

    problem      FemProblem: what to simulate (plain, typed, frozen values; the model layer's Material)
    mesh         gmsh model (rank 0) -> dolfinx mesh with its physical groups (FemMesh)
    layout       per-node arrays: owned/ghost split, partition-independent ids, bodies
    mass         lumped (row-sum) mass, 2πr-weighted in axisymmetry
    elastic      small-strain isotropic elasticity: K assembled once, compiled K·u
    internal_force  the InternalForce protocol an integrator calls (elastic now, plastic later)
    eos          Mie–Grüneisen pressure + artificial bulk viscosity at the points (effects.eos), 1-D shock column
    finite_strain  F = Fe·Fp, Hencky, J2 in principal log strains, total Lagrangian, axisymmetric (effects.finite_strain)
    constraints  axis, symmetry planes, wall far faces (fixed / free / absorbing dashpots)
    contact      frictionless penalty contact on the deformed pole patches (kernels: contact_kernels)
    exchange     the patch nodes every rank sees each step (MPI allgather, canonical order)
    timestep     stable step from elements and contact springs
    integrator   explicit central differences (velocity Verlet form), chunks of steps
    observables  sphere velocities, energies, contact forces, E_K, F_out
    result       FemResult from the recorded samples
    output       fields (VTX / XDMF) and series
    run          run_problem(problem, comm=...) -> FemResult
    bench, accuracy  speed ratios and accuracy-versus-cost studies (not tests)

Units everywhere inside: mm, µs, mg, kN, J (stress GPa, speed mm/µs = 1000 m/s).

The Hertz closed forms it is checked against are the model layer's
(:mod:`taperchain.model.hertz`); ``solver`` is its entry in the solver registry.

``dolfinx_solver`` is imported here, first: it loads mpi4py's MPI before any
DOLFINx/PETSc binding so that the process holds a single MPI runtime. It
exists only in the ``dolfinx-solver-real`` wheel of requirements.lock; a
conda-forge DOLFINx finds its PETSc without it (README.md).
"""
from __future__ import annotations

try:
    import dolfinx_solver  # noqa: F401  (must precede every dolfinx / petsc4py import)
except ModuleNotFoundError:  # conda-forge's fenics-dolfinx: nothing to load first
    pass
