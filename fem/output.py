"""Field and series output: VTX (ADIOS2 .bp) and XDMF for ParaView, plain arrays for series.

Fields are dolfinx Functions written at an interval: displacement (mm) and
velocity (mm/µs) on the P1 space now; other fields (plastic strain, von
Mises stress on a DG space) go in their own writer because a VTX file holds
Functions of one element only — :class:`FieldWriter` groups what it is given
by element.

Files in ``directory``: ``fields_<element>.bp`` (VTX, opened in ParaView with
the ADIOS2VTXReader) and ``fields.xdmf``/``.h5`` (the XDMF reader). Both are
flushed at every write, so a run that stops keeps what it wrote.
Series: :func:`write_series` stores a result's arrays in one ``.npz``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


class FieldWriter:
    """Write ``functions`` to VTX and/or XDMF at the times :meth:`write` is called."""

    def __init__(self, comm, directory: str | Path, functions: list, *, formats=("vtx", "xdmf")):
        from dolfinx import io

        self.directory = Path(directory)
        if comm.rank == 0:
            self.directory.mkdir(parents=True, exist_ok=True)
        comm.barrier()
        self.functions = list(functions)
        self.writers = []
        self.xdmf = None
        if "vtx" in formats:
            groups: dict = {}
            for f in self.functions:
                groups.setdefault(_element_key(f), []).append(f)
            for key, group in groups.items():
                self.writers.append(io.VTXWriter(comm, self.directory / f"fields_{key}.bp", group, engine="BP4"))
        if "xdmf" in formats:
            mesh = self.functions[0].function_space.mesh
            self.xdmf = io.XDMFFile(comm, self.directory / "fields.xdmf", "w")
            self.xdmf.write_mesh(mesh)

    def write(self, t_us: float) -> None:
        for w in self.writers:
            w.write(t_us)
        if self.xdmf is not None:
            for f in self.functions:
                self.xdmf.write_function(f, t_us)

    def close(self) -> None:
        for w in self.writers:
            w.close()
        self.writers = []
        if self.xdmf is not None:
            self.xdmf.close()
            self.xdmf = None


def _element_key(function) -> str:
    element = function.function_space.ufl_element()
    return f"{element.family_name}{element.embedded_superdegree}".replace(" ", "_").lower()


def write_series(path: str | Path, series: dict) -> None:
    """Save a dict of arrays (a FemResult's series) as one .npz."""
    np.savez(Path(path), **{k: np.asarray(v) for k, v in series.items()})
