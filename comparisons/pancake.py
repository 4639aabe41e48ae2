"""The shapes of a flattened chain (seed Fig. 4.5's copper "pancakes"), read from a FEM run's fields.

    python -m comparisons.pancake RUN_DIR [--times 10,30,60]

For each sphere at each stored field time (default: the last) its deformed axial length L (the
extent along the chain axis of its nodes at x + u), its diameter D = 2 max r (axisymmetric runs),
the aspect ratio D/L (1 for the undeformed sphere; a pancake is ≫ 1) and its centre-of-mass
speed from the run's ``velocities`` series. Nodes belong to the sphere whose reference span
[c_i − R_i, c_i + R_i] along the axis holds them (the chain's centres and radii from the run's
``series.npz`` and scene). Prints a Markdown table; reads only what ``taperchain run --out`` wrote.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from taperchain.errors import SceneError


def sphere_of_nodes(z_mm: np.ndarray, radii_mm: np.ndarray) -> np.ndarray:
    """(n,) sphere index of each reference node along the axis (spheres touching in a row from z = 0)."""
    tops = np.cumsum(2.0 * radii_mm)
    return np.minimum(np.searchsorted(tops, z_mm - 1e-9 * tops[-1]), len(radii_mm) - 1)


def shapes(run_dir: Path, times_us=None) -> list[dict]:
    """Rows {t_us, sphere, L_mm, D_mm, aspect, speed_m_s} at the stored field times nearest ``times_us``."""
    from .render.xdmf import read_fields

    run_dir = Path(run_dir)
    xdmf = run_dir / "fields" / "fields.xdmf"
    series = run_dir / "series.npz"
    if not xdmf.is_file() or not series.is_file():
        raise SceneError("RUN_DIR", f"{run_dir}: needs fields/fields.xdmf and series.npz (a FEM run with "
                         "outputs.series including \"fields\" and \"velocities\")")
    fields = read_fields(xdmf)
    if fields.dim != 2:
        raise SceneError("RUN_DIR", f"{run_dir}: the shapes are read from axisymmetric runs (mesh.dim = 2)")
    data = np.load(series)
    if "velocities" not in data:
        raise SceneError("RUN_DIR", f"{run_dir}: no velocities series (outputs.series = [..., \"velocities\"])")
    radii = np.asarray(data["radii_mm"], dtype=float)
    stored = fields.times_us("displacement_mm")
    wanted = [stored[-1]] if not times_us else times_us
    points = fields.points[:, :2]
    body = sphere_of_nodes(points[:, 1], radii)
    on_sphere = points[:, 1] <= np.sum(2.0 * radii) + 1e-9  # not the wall blocks (none in free chains)
    t_v, v = data["velocities__t_us"], data["velocities"]
    rows = []
    for t in wanted:
        k = int(np.argmin(np.abs(stored - t)))
        x = points + fields.values("displacement_mm", k)[:, :2]
        speed = v[int(np.argmin(np.abs(t_v - stored[k])))]
        for i in range(len(radii)):
            mine = x[(body == i) & on_sphere]
            length = float(mine[:, 1].max() - mine[:, 1].min())
            diameter = 2.0 * float(mine[:, 0].max())
            rows.append({"t_us": float(stored[k]), "sphere": i + 1, "L_mm": length, "D_mm": diameter,
                         "aspect": diameter / length, "speed_m_s": float(speed[i])})
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| t (µs) | sphere | L (mm) | D (mm) | D/L | speed (m/s) |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['t_us']:.1f} | {r['sphere']} | {r['L_mm']:.2f} | {r['D_mm']:.2f} | {r['aspect']:.2f} | "
              f"{r['speed_m_s']:.0f} |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m comparisons.pancake", description=__doc__.split("\n")[0])
    parser.add_argument("run_dir", help="a FEM run folder (taperchain run --out)")
    parser.add_argument("--times", default="", help="field times, µs (default: the last)")
    args = parser.parse_args(argv)
    try:
        times = [float(t) for t in args.times.split(",")] if args.times else None
    except ValueError:
        print(f"pancake: error: --times must be numbers separated by commas (got {args.times!r})", file=sys.stderr)
        return 2
    try:
        table = markdown(shapes(Path(args.run_dir), times))
    except SceneError as exc:
        print(f"pancake: error: {exc}", file=sys.stderr)
        return 2
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
