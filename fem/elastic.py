"""Small-strain linear isotropic elasticity: K assembled once, f_int = K·u compiled.

Strain energy and stiffness (weight w = 2πr axisymmetric, 1 in 3-D)::

    ψ(ε) = μ ε:ε + ½ λ (tr ε)²,    σ = 2μ ε + λ (tr ε) I
    a(u, v) = ∫ σ(u) : ε(v) w dΩ,  f_int = K u,  U = ½ uᵀ K u

Axisymmetric strain in (r, θ, z) with u = (u_r, u_z)(r, z) (x = r, y = z)::

    ε = [[∂u_r/∂r, 0, ½(∂u_r/∂z + ∂u_z/∂r)],
         [0, u_r/r, 0],
         [½(∂u_r/∂z + ∂u_z/∂r), 0, ∂u_z/∂z]]

(e.g. Hughes, *The Finite Element Method*, §2.12; Zienkiewicz & Taylor vol. 1, ch. 9).
Quadrature degree 2 (the integrands of P1 are linear in r except the hoop
term u_r v_r / r, which is not polynomial; degree 2 is what the stable-step
test was measured with).

The per-step force is the compiled block-CSR mat-vec of :mod:`fem.sparse` on
the owned rows (measured against ``assemble_vector`` of the residual form
and PETSc's MatMult in :mod:`fem.bench`). No quadrature-point state.

Units: moduli GPa = kN/mm², u mm → f kN, U J.
"""
from __future__ import annotations

import numpy as np

from .sparse import BlockCSR, half_dot_by_node


def strain(u, mesh, *, axisymmetric: bool):
    """UFL small strain of the vector field u (3 × 3 in axisymmetry, incl. ε_θθ = u_r/r)."""
    import ufl

    if not axisymmetric:
        return ufl.sym(ufl.grad(u))
    r = ufl.SpatialCoordinate(mesh)[0]
    shear = 0.5 * (u[0].dx(1) + u[1].dx(0))
    return ufl.as_tensor([[u[0].dx(0), 0.0, shear], [0.0, u[0] / r, 0.0], [shear, 0.0, u[1].dx(1)]])


def stress(eps, material):
    """σ = 2μ ε + λ tr(ε) I (GPa)."""
    import ufl

    return 2.0 * material.shear_GPa * eps + material.lame_GPa * ufl.tr(eps) * ufl.Identity(eps.ufl_shape[0])


def forms(V, material, *, axisymmetric: bool):
    """(bilinear a(u, v), residual L(v) = a(u_h, v) with u_h a Function, u_h) as UFL forms."""
    import ufl
    from dolfinx import fem

    from .mass import radial_weight

    mesh = V.mesh
    w = radial_weight(mesh, axisymmetric)
    dx = ufl.dx(metadata={"quadrature_degree": 2})
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    u_h = fem.Function(V)
    eps_v = strain(v, mesh, axisymmetric=axisymmetric)
    bilinear = ufl.inner(stress(strain(u, mesh, axisymmetric=axisymmetric), material), eps_v) * w * dx
    residual = ufl.inner(stress(strain(u_h, mesh, axisymmetric=axisymmetric), material), eps_v) * w * dx
    return bilinear, residual, u_h


def assemble_stiffness(V, material, *, axisymmetric: bool) -> BlockCSR:
    """K (owned block rows × local node columns, kN/mm) assembled by dolfinx, ghost rows accumulated."""
    from dolfinx import fem, la

    bilinear, _, _ = forms(V, material, axisymmetric=axisymmetric)
    A = fem.assemble_matrix(fem.form(bilinear), block_mode=la.BlockMode.compact)
    A.scatter_reverse()
    bs = V.dofmap.index_map_bs
    n_owned = V.dofmap.index_map.size_local
    n_cols = n_owned + V.dofmap.index_map.num_ghosts
    indptr = np.asarray(A.indptr[: n_owned + 1], dtype=np.int64).copy()
    nnz = int(indptr[-1])
    indices = np.asarray(A.indices[:nnz], dtype=np.int32).copy()
    data = np.asarray(A.data[: nnz * bs * bs]).reshape(nnz, bs, bs).copy()
    return BlockCSR(indptr, indices, data, n_cols)


class ElasticForce:
    """f_int = K·u (an :class:`fem.internal_force.InternalForce`)."""

    def __init__(self, stiffness: BlockCSR):
        self.stiffness = stiffness
        self._scratch = np.zeros(stiffness.n_rows * stiffness.bs)

    def force(self, u: np.ndarray, out: np.ndarray) -> None:
        self.stiffness.matvec(u, out)

    def energy(self, u: np.ndarray) -> np.ndarray:
        """(n_owned,) ½ u_i·(K u)_i per node: sums over a body to ½ uᵀKu of that body (bodies share no node)."""
        self.stiffness.matvec(u, self._scratch)
        out = np.empty(self.stiffness.n_rows)
        half_dot_by_node(u, self._scratch, self.stiffness.bs, out)
        return out
