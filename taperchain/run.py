"""``taperchain run``: one scene, one solver, a JSON summary and (with --out) its series."""
from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

import numpy as np

from .errors import SceneError, UnavailableError
from .output import atomic_write_text, staged_directory, write_csv
from .scene import load_scene

log = logging.getLogger(__name__)


def add_arguments(parser) -> None:
    from .cli import add_scene_arguments

    add_scene_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.add_argument("--out", metavar="DIR", help="write the scene's series (CSV + NPZ) and summary to DIR")
    parser.add_argument("--plot", action="store_true", help="with --out: also overview.png of the recorded series")


def write_series(directory: Path, result) -> list[str]:
    """The series files of a discrete run; head_velocity.csv always."""
    s = result.series
    chain = result.chain
    t = s["t_us"]
    written = ["head_velocity.csv"]
    write_csv(directory / "head_velocity.csv", {"t_us": t, "v_m_s": s["head_v_m_s"]})
    wanted = set(result.scene.outputs.series)
    labels = [str(i + 1) for i in range(chain.grains)]
    for name, key, unit, prefix in (("positions", "z_mm", "mm", "z"), ("velocities", "v_m_s", "m_s", "v"),
                                    ("kinetic_energy", "ke_J", "J", "ke")):
        if name in wanted:
            cols = {"t_us": t} | {f"{prefix}_{lab}_{unit}": s[key][:, i] for i, lab in enumerate(labels)}
            write_csv(directory / f"{name}.csv", cols)
            written.append(f"{name}.csv")
    if "contact_forces" in wanted:
        f = s["force_kN"]
        cols = {"t_us": t, "F_headwall_1_kN": f[:, chain.grains - 1]}
        cols |= {f"F_{i + 1}_{i + 2}_kN": f[:, i] for i in range(chain.grains - 1)}
        cols[f"F_{chain.grains}_tailwall_kN"] = f[:, chain.grains]
        write_csv(directory / "contact_forces.csv", cols)
        written.append("contact_forces.csv")
    if "energy" in wanted:
        ke, pe = s["system_ke_J"], s["system_pe_J"]
        write_csv(directory / "energy.csv", {"t_us": t, "KE_J": ke, "PE_J": pe, "E_J": ke + pe})
        written.append("energy.csv")
    np.savez_compressed(directory / "series.npz", radii_mm=chain.radii_mm, masses_mg=chain.masses_mg, **s)
    written.append("series.npz")
    return written


def scene_toml(scene) -> str:
    """The full scene, defaults included, as TOML (for the record)."""
    lines = [f"# taperchain scene (from {scene.source}), every key with its value"]
    for section, keys in scene.to_dict().items():
        lines.append(f"\n[{section}]")
        for key, value in keys.items():
            if value is None:
                continue
            if isinstance(value, dict):
                value = "{ " + ", ".join(f"{k} = {json.dumps(v)}" for k, v in value.items()) + " }"
            else:
                value = json.dumps(value)
            lines.append(f"{key} = {value}")
    return "\n".join(lines) + "\n"


def main(args) -> int:
    if args.plot and args.out is None:
        raise SceneError("--plot", "needs --out DIR to write overview.png into")
    scene = load_scene(args.scene, args.overrides)
    if scene.solver.kind == "fem":
        from fem import unavailable_reason

        reason = unavailable_reason()
        if reason:
            raise UnavailableError(f"solver.kind = \"fem\": {reason}")
        raise SceneError("solver.kind", "the FEM solver is not part of this build yet; allowed here: discrete")
    from discrete.solver import solve

    from .progress import Progress

    recording = args.out is not None
    progress = Progress("run")
    result = solve(scene, recording=recording, progress=progress)
    progress.close()
    summary = result.summary()
    for warning in result.warnings:
        log.warning(warning)
    if recording:
        with staged_directory(args.out) as stage:
            files = write_series(stage, result)
            atomic_write_text(stage / "summary.json", json.dumps(summary, indent=2) + "\n")
            atomic_write_text(stage / "scene.toml", scene_toml(scene))
            files += ["summary.json", "scene.toml"]
            if args.plot:
                from .overview import plot_overview

                plot_overview(result, stage / "overview.png")
                files.append("overview.png")
        summary["files"] = files
    if args.json:
        print(json.dumps(summary))
    else:
        _print_human(summary, scene)
    if result.interrupted:
        print(f"taperchain: interrupted; kept the {result.steps} steps done"
              + (f" in {args.out}" if recording else ""), file=sys.stderr)
        return 130
    return 0


def _print_human(s: dict, scene) -> None:
    def fmt(x, spec):
        return "n/a" if x is None else format(x, spec)

    c = scene.chain
    print(f"{c.kind} chain, N = {s['grains']}, q = {c.taper:g}, {c.material if isinstance(c.material, str) else 'custom'}, "
          f"{scene.impact.velocity_m_s:g} m/s into the {scene.impact.end} end")
    print(f"  E_K      = {fmt(s['E_K'], '.6f')}   (tail KE first peak / KE_in, at {fmt(s['t_peak_us'], '.3f')} µs)")
    print(f"  F_out    = {fmt(s['F_out_kN'], '.5g')} kN (first peak on the tail wall, at {fmt(s['t_F_out_us'], '.3f')} µs)")
    if s["energy_error"] is not None:
        balance = f"energy error = {s['energy_error']:.2e}"
    else:  # lossy: what restitution has taken by the end of the run
        balance = f"energy left at {s['t_end_us']:.4g} µs = {100 * s['energy_final_J'] / s['KE_in_J']:.2f} % of KE_in"
    print(f"  KE_in    = {s['KE_in_J']:.6g} J;  {balance}")
    print(f"  {s['steps']} steps of {s['dt_us']:.4g} µs, {s['kernel_s'] * 1e3:.2f} ms in the kernel "
          f"({s['ns_per_grain_step']:.2f} ns per grain-step)")
