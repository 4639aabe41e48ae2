"""Block-CSR matrices (bs × bs blocks) and their compiled mat-vec.

DOLFINx assembles a vector-valued form into a blocked :class:`dolfinx.la.MatrixCSR`
(one column index per node pair, a bs × bs block of values). After
``scatter_reverse`` the owned block rows hold the complete rows; the columns
are local nodes (owned and ghost). The mat-vec y = A·x on the owned rows then
needs only x with current ghosts::

    y[bs·i + a] = Σ_{k ∈ row i} Σ_b A_k[a, b] · x[bs·indices[k] + b]

One index load per block instead of per entry is what makes this faster than
the scalar CSR (bs = 2: 4 values per index, bs = 3: 9). The rows may be all
local rows (owned and ghost, :func:`fem.elastic.assemble_stiffness`).

Arrays: indptr (n_rows + 1,) int64, indices (n_blocks,) int32, data (n_blocks, bs, bs) float64.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class BlockCSR:
    """Block rows of a block matrix: n_rows × n_cols nodes, bs × bs blocks."""

    indptr: np.ndarray
    indices: np.ndarray
    data: np.ndarray
    n_cols: int

    @property
    def bs(self) -> int:
        return self.data.shape[1]

    @property
    def n_rows(self) -> int:
        return len(self.indptr) - 1

    def matvec(self, x: np.ndarray, out: np.ndarray) -> None:
        """out = A·x; x (n_cols·bs,), out (n_rows·bs,)."""
        (bsr_matvec_2 if self.bs == 2 else bsr_matvec_3)(self.indptr, self.indices, self.data, x, out)

    def to_scipy(self):
        import scipy.sparse as sp

        bs = self.bs
        return sp.bsr_matrix((self.data, self.indices, self.indptr), shape=(bs * self.n_rows, bs * self.n_cols))

    def zero_dofs(self, dofs: np.ndarray) -> None:
        """Zero the rows and columns of the local ``dofs`` (bs·node + component) in place."""
        bs = self.bs
        mask = np.ones(bs * self.n_cols, dtype=bool)
        mask[dofs] = False
        keep = mask.reshape(-1, bs)
        rows = np.repeat(np.arange(self.n_rows), np.diff(self.indptr))
        np.multiply(self.data, keep[self.indices][:, None, :], out=self.data)
        np.multiply(self.data, keep[rows][:, :, None], out=self.data)


@numba.njit(cache=True, nogil=True)
def bsr_matvec_2(indptr, indices, data, x, out):
    for i in range(len(indptr) - 1):
        s0 = 0.0
        s1 = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = 2 * indices[k]
            x0 = x[j]
            x1 = x[j + 1]
            s0 += data[k, 0, 0] * x0 + data[k, 0, 1] * x1
            s1 += data[k, 1, 0] * x0 + data[k, 1, 1] * x1
        out[2 * i] = s0
        out[2 * i + 1] = s1


@numba.njit(cache=True, nogil=True)
def bsr_matvec_3(indptr, indices, data, x, out):
    for i in range(len(indptr) - 1):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = 3 * indices[k]
            x0 = x[j]
            x1 = x[j + 1]
            x2 = x[j + 2]
            s0 += data[k, 0, 0] * x0 + data[k, 0, 1] * x1 + data[k, 0, 2] * x2
            s1 += data[k, 1, 0] * x0 + data[k, 1, 1] * x1 + data[k, 1, 2] * x2
            s2 += data[k, 2, 0] * x0 + data[k, 2, 1] * x1 + data[k, 2, 2] * x2
        out[3 * i] = s0
        out[3 * i + 1] = s1
        out[3 * i + 2] = s2


@numba.njit(cache=True, nogil=True)
def half_dot_by_node(u, f, bs, out):
    """out[i] = ½ Σ_a u[bs·i + a] f[bs·i + a] for the owned nodes i < len(out)."""
    for i in range(len(out)):
        s = 0.0
        for a in range(bs):
            s += u[bs * i + a] * f[bs * i + a]
        out[i] = 0.5 * s
