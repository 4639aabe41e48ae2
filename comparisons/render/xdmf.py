"""The FEM field files, read without DOLFINx: ``fields.xdmf`` names the arrays, ``fields.h5`` holds them.

``fem/output.py`` writes (through dolfinx's XDMFFile) one mesh grid and, for
every Function, a temporal collection of grids, each with one attribute: its
values at the mesh nodes (``Center="Node"``, P1) or per cell (``"Cell"``, DG0).
:func:`read_fields` returns the mesh and an index of what is stored where;
the arrays themselves are read one frame at a time (:meth:`FieldFile.values`).

Units are those of the names (``displacement_mm``, ``velocity_mm_us``, and
whatever else the run wrote, e.g. ``von_mises_GPa``).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taperchain.errors import SceneError

#: XDMF topology names → (VTK cell type, nodes per cell).
TOPOLOGY = {"triangle": (5, 3), "tetrahedron": (10, 4), "quadrilateral": (9, 4), "hexahedron": (12, 8)}


@dataclass(frozen=True)
class Stored:
    """One Function at one time: its HDF5 dataset and where its values sit (``"Node"`` or ``"Cell"``)."""

    t_us: float
    dataset: str
    center: str


@dataclass(frozen=True)
class FieldFile:
    """The mesh of a run's fields and, per Function name, its stored frames in time order.

    points : (n_nodes, gdim) reference coordinates, mm (2-D: x = r, y = z; 3-D: x, y, z with z the chain axis)
    cells : (n_cells, k) node indices
    """

    path: Path
    points: np.ndarray
    cells: np.ndarray
    cell_type: str
    functions: dict

    @property
    def dim(self) -> int:
        """2 (axisymmetric, triangles in the r–z plane) or 3."""
        return 2 if self.cell_type in ("triangle", "quadrilateral") else 3

    def times_us(self, name: str) -> np.ndarray:
        return np.array([s.t_us for s in self.functions[name]])

    def values(self, name: str, index: int) -> np.ndarray:
        """Values of Function ``name`` at its ``index``-th stored time: (n, components)."""
        import h5py

        stored = self.functions[name][index]
        with h5py.File(self.path.with_suffix(".h5"), "r") as h5:
            data = np.asarray(h5[stored.dataset][...], dtype=float)
        return data if data.ndim == 2 else data[:, None]

    def center(self, name: str) -> str:
        return self.functions[name][0].center


def _dataset(item) -> str:
    """``fields.h5:/Function/u/0`` → ``/Function/u/0``."""
    return item.text.strip().split(":", 1)[1]


def read_fields(path: str | Path) -> FieldFile:
    """The index of ``path`` (a ``fields.xdmf``); SceneError naming it if it is not one fem/output.py wrote."""
    import h5py

    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise SceneError("RUN_DIR", f"{path}: not a readable XDMF file ({exc})") from None
    grids = root.find("Domain").findall("Grid") if root.find("Domain") is not None else []
    mesh = next((g for g in grids if g.get("GridType") == "Uniform"), None)
    if mesh is None or mesh.find("Topology") is None or mesh.find("Geometry") is None:
        raise SceneError("RUN_DIR", f"{path}: no mesh grid in it")
    topology = mesh.find("Topology")
    cell_type = topology.get("TopologyType", "").lower()
    if cell_type not in TOPOLOGY:
        raise SceneError("RUN_DIR", f"{path}: cells of type {cell_type!r} are not drawn (only {', '.join(TOPOLOGY)})")
    functions: dict = {}
    for collection in grids:
        if collection.get("CollectionType") != "Temporal":
            continue
        for grid in collection.findall("Grid"):
            time = grid.find("Time")
            for attribute in grid.findall("Attribute"):
                functions.setdefault(attribute.get("Name"), []).append(
                    Stored(float(time.get("Value")), _dataset(attribute.find("DataItem")), attribute.get("Center", "Node")))
    h5_path = path.with_suffix(".h5")
    if not h5_path.is_file():
        raise SceneError("RUN_DIR", f"{h5_path}: missing (the XDMF file's data)")
    with h5py.File(h5_path, "r") as h5:
        points = np.asarray(h5[_dataset(mesh.find("Geometry").find("DataItem"))][...], dtype=float)
        cells = np.asarray(h5[_dataset(topology.find("DataItem"))][...], dtype=np.int64)
    for name in functions:
        functions[name].sort(key=lambda s: s.t_us)
    return FieldFile(path, points, cells, cell_type, functions)
