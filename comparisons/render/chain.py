"""Discrete frames: the chain's spheres at their recorded positions, coloured by speed or force.

Reads a discrete run folder (``taperchain run --out``): the radii from
``series.npz``, the centres from ``positions.csv`` (``z_i_mm``), the speeds
from ``velocities.csv`` (``v_i_m_s``) and the contact forces from
``contact_forces.csv`` (``F_i_j_kN``, walls included). Record them with
``--set 'outputs.series=["positions","velocities","contact_forces"]'``.

Fields: ``speed`` |v_i| (m/s); ``force`` — the larger of the two contact
forces on a grain (kN), what loads it. Walls are drawn (grey plates) where the
scene has them, at the grain's rest contact (z₁ − R₁, z_N + R_N).
Picture coordinates as for the FEM frames: X along the chain axis.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from taperchain.errors import SceneError

#: field → (series file, label).
FIELDS = {"speed": ("velocities", "speed (m/s)"), "force": ("contact_forces", "contact force (kN)")}
#: Sphere tessellation (θ, φ divisions): smooth enough at 400 px, cheap for 100 grains.
SPHERE_RESOLUTION = 32


def read_series_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """(column names, values (n_times, n_columns)) of a series CSV (first column t_us)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2 or rows[0][0] != "t_us":
        raise SceneError("RUN_DIR", f"{path}: not a series written by taperchain run (header t_us,…)")
    return rows[0], np.array(rows[1:], dtype=float)


@dataclass
class ChainFrames:
    """The frames of a discrete run folder: positions (n_times, N) mm, radii (N,) mm, and the fields."""

    t: np.ndarray
    z_mm: np.ndarray
    radii_mm: np.ndarray
    values: dict
    walls: tuple[bool, bool] = (False, False)
    _ranges: dict = field(default_factory=dict)

    kind = "discrete"
    views = ("side",)
    default_field = "speed"

    @classmethod
    def open(cls, directory: str | Path) -> "ChainFrames":
        directory = Path(directory)
        if not (directory / "positions.csv").is_file():
            raise SceneError("RUN_DIR", f"{directory} has no positions.csv: rerun with --set "
                                        "'outputs.series=[\"positions\",\"velocities\",\"contact_forces\"]' --out DIR")
        _, positions = read_series_csv(directory / "positions.csv")
        radii = np.load(directory / "series.npz")["radii_mm"]
        t = positions[:, 0]
        values = {}
        for name, (series, _) in FIELDS.items():
            path = directory / f"{series}.csv"
            if not path.is_file():
                continue
            columns, data = read_series_csv(path)
            if len(data) != len(t) or not np.allclose(data[:, 0], t):
                raise SceneError("RUN_DIR", f"{path}: its times are not those of positions.csv")
            if name == "speed":
                values[name] = np.abs(data[:, 1:])
            else:
                values[name] = _grain_forces(columns[1:], data[:, 1:], len(radii))
        walls = (False, False)
        if (directory / "scene.toml").is_file():
            from taperchain.model.scene import load_scene

            scene = load_scene(directory / "scene.toml")
            walls = (scene.walls.head != "none", scene.walls.tail != "none")
        return cls(t, positions[:, 1:], np.asarray(radii, dtype=float), values, walls)

    @property
    def times_us(self) -> np.ndarray:
        return self.t

    @property
    def fields(self) -> dict:
        return {name: FIELDS[name][1] for name in self.values}

    def field(self, name: str) -> str:
        if name not in self.values:
            have = ", ".join(self.values) or "none (record velocities or contact_forces)"
            raise SceneError("--field", f"{name!r} is not recorded in this run; it has: {have}")
        return FIELDS[name][1]

    def label(self, name: str) -> str:
        return self.field(name)

    def value(self, name: str, index: int) -> np.ndarray:
        self.field(name)
        return self.values[name][index]

    def range(self, name: str) -> tuple[float, float]:
        self.field(name)
        lo, hi = float(self.values[name].min()), float(self.values[name].max())
        return lo, hi if hi > lo else lo + 1e-12 * max(1.0, abs(lo))

    def dataset(self, pv, index: int, name: str, view: str = "side"):
        """The spheres (and walls) at frame ``index``, point scalars ``value`` (walls: NaN, drawn grey)."""
        if view not in self.views:
            raise SceneError("--view", f"{view!r} is not a view of a discrete run; allowed: side")
        value = self.value(name, index)
        parts = []
        for z, r, v in zip(self.z_mm[index], self.radii_mm, value):
            s = pv.Sphere(radius=r, center=(z, 0.0, 0.0), theta_resolution=SPHERE_RESOLUTION,
                          phi_resolution=SPHERE_RESOLUTION)
            s.point_data["value"] = np.full(s.n_points, v)
            parts.append(s)
        r0 = self.radii_mm[0]
        for present, x, side in ((self.walls[0], self.z_mm[0, 0] - self.radii_mm[0], -1),
                                 (self.walls[1], self.z_mm[0, -1] + self.radii_mm[-1], 1)):
            if present:
                plate = pv.Box(bounds=(x, x + side * 0.15 * r0, -1.3 * r0, 1.3 * r0, -1.3 * r0, 1.3 * r0))
                plate.point_data["value"] = np.full(plate.n_points, np.nan)
                parts.append(plate)
        return pv.merge(parts)


def _grain_forces(columns: list[str], forces: np.ndarray, n: int) -> np.ndarray:
    """(n_times, N): per grain the larger |force| of its two contacts (columns F_a_b_kN, walls named)."""
    out = np.zeros((len(forces), n))
    for j, name in enumerate(columns):
        parts = name.split("_")[1:-1]  # F_1_2_kN → ["1", "2"]; F_headwall_1_kN → ["headwall", "1"]
        for p in parts:
            if p.isdigit():
                i = int(p) - 1
                out[:, i] = np.maximum(out[:, i], np.abs(forces[:, j]))
    return out
