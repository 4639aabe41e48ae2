"""The patch nodes every rank sees: their displacement gathered each step, in node-id order.

The two sides of a contact may live on different ranks. The contact patches
are small, so every rank gathers the displacements of all patch nodes
(MPI Allgatherv of the owners' values) and puts them in one canonical order,
sorted by the partition-independent node id (:mod:`fem.layout`). Every rank
then computes the same contact forces from the same numbers in the same order,
which is what keeps a parallel run equal to the serial one; each rank applies
the forces of the nodes it owns.

Arrays: canonical (n_patch, bs); ``own_local`` / ``own_canonical`` (n_own,)
pair each owned patch node's local index with its canonical position.
"""
from __future__ import annotations

import numba
import numpy as np


class PatchExchange:
    """Gather patch-node displacements (and reference coordinates) in canonical order."""

    def __init__(self, layout, patch_ids: np.ndarray, comm):
        self.comm = comm
        self.bs = layout.bs
        self.ids = np.asarray(patch_ids, dtype=np.int64)
        local = layout.local_nodes_of_ids(self.ids)
        self.own_local = local[local < layout.n_owned].astype(np.int32)
        own_ids = layout.node_id[self.own_local]
        counts = np.array(comm.allgather(len(own_ids)), dtype=np.int64)
        gathered = np.concatenate(comm.allgather(own_ids)) if comm.size > 1 else own_ids
        if len(gathered) != len(self.ids) or not np.array_equal(np.sort(gathered), self.ids):
            raise RuntimeError("patch nodes are not owned exactly once across ranks")
        self.order = np.searchsorted(self.ids, gathered).astype(np.int64)  # canonical slot of each gathered row
        self.own_canonical = np.searchsorted(self.ids, own_ids).astype(np.int32)
        self.counts = counts * self.bs
        self.displs = np.concatenate(([0], np.cumsum(self.counts)[:-1]))
        self._send = np.zeros(len(self.own_local) * self.bs)
        self._recv = np.zeros(len(self.ids) * self.bs)
        self.coords = self.gather_rows(layout.coords)

    @property
    def size(self) -> int:
        return len(self.ids)

    def gather_rows(self, node_array: np.ndarray) -> np.ndarray:
        """(n_patch, bs) canonical copy of a (n_local, bs) node array."""
        out = np.zeros((self.size, self.bs))
        self.gather(np.ascontiguousarray(node_array).ravel(), out)
        return out

    def gather(self, u: np.ndarray, out: np.ndarray) -> None:
        """out (n_patch, bs) = u (n_local·bs,) at the patch nodes, canonical order (collective)."""
        if self.comm.size == 1:
            _pack_direct(u, self.own_local, self.own_canonical, self.bs, out)
            return
        _pack(u, self.own_local, self.bs, self._send)
        self.comm.Allgatherv(self._send, [self._recv, self.counts, self.displs, _MPI_DOUBLE()])
        _unpack(self._recv, self.order, self.bs, out)

    def add_owned(self, patch_force: np.ndarray, force: np.ndarray) -> None:
        """force[owned dofs] += patch_force (n_patch, bs) of the nodes this rank owns."""
        _scatter_add(patch_force, self.own_local, self.own_canonical, self.bs, force)


def _MPI_DOUBLE():
    from mpi4py import MPI

    return MPI.DOUBLE


@numba.njit(cache=True)
def _pack_direct(u, local, canonical, bs, out):
    for k in range(len(local)):
        for a in range(bs):
            out[canonical[k], a] = u[bs * local[k] + a]


@numba.njit(cache=True)
def _pack(u, local, bs, send):
    for k in range(len(local)):
        for a in range(bs):
            send[bs * k + a] = u[bs * local[k] + a]


@numba.njit(cache=True)
def _unpack(recv, order, bs, out):
    for k in range(len(order)):
        for a in range(bs):
            out[order[k], a] = recv[bs * k + a]


@numba.njit(cache=True)
def _scatter_add(patch_force, local, canonical, bs, force):
    for k in range(len(local)):
        for a in range(bs):
            force[bs * local[k] + a] += patch_force[canonical[k], a]
