"""``taperchain run``: one scene, its solver, a JSON summary and (with --out) its series."""
from __future__ import annotations

import json
import logging
import sys

from taperchain import api, solvers
from taperchain.commands.scene_args import add_scene_arguments
from taperchain.errors import InstabilityError, SceneError
from taperchain.model.scene import load_scene
from taperchain.output import staged_directory
from taperchain.parallel import is_writer

log = logging.getLogger(__name__)

#: Runs estimated to take longer than this say so on stderr before they start (TTY or not).
LONG_RUN_S = 5.0


def add_arguments(parser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.add_argument("--out", metavar="DIR", help="write the scene's series (CSV + NPZ), summary and scene to DIR")
    parser.add_argument("--plot", action="store_true", help="with --out: also overview.png of the recorded series")


def main(args) -> int:
    if args.plot and args.out is None:
        raise SceneError("--plot", "needs --out DIR to write overview.png into")
    scene = load_scene(args.scene, args.overrides)
    module = solvers.check(scene)
    recording = args.out is not None
    cost = None
    if hasattr(module, "estimate"):  # say up front what a long run will cost (refusals come from check)
        cost = module.estimate(scene, series=scene.outputs.series if recording else ())
        message = f"{cost.describe()} of {scene.chain.grains} grains ({scene.run.stepping} step); Ctrl-C keeps " \
                  "the steps done"
        if cost.wall_s > LONG_RUN_S:
            print(f"taperchain: {message}", file=sys.stderr)
        else:
            log.info(message)
    writer = is_writer()   # under mpiexec: every rank solves, rank 0 prints and writes
    try:
        run = api.solve(scene, series=scene.outputs.series if recording else ())
    except InstabilityError as exc:   # stopped with the time, the place and the reason: keep what was done
        kept = recording and exc.run is not None
        if kept and writer:
            _write(exc.run, exc.run.summary(), args, cost)
        raise _saying_where_kept(exc, args.out if kept else None) from None
    if not writer:
        return 130 if run.interrupted else 0
    summary = run.summary()
    for warning in run.warnings:
        log.warning(warning)
    if recording:
        _write(run, summary, args, cost)
    elif cost is not None:
        summary |= {"estimated_steps": cost.steps, "estimated_kernel_s": cost.wall_s}
    if args.json:
        print(json.dumps(summary))
    else:
        _print_human(summary, scene)
    if run.interrupted:
        print(f"taperchain: interrupted; kept the {run.cost.steps} steps done"
              + (f" in {args.out}" if recording else ""), file=sys.stderr)
        return 130
    return 0


#: How a solver's hint says that the partial output is kept; the command says where (or nothing, without --out).
KEPT = "the output up to then is kept"


def _saying_where_kept(exc: InstabilityError, out) -> InstabilityError:
    """``exc`` with its hint saying where the output up to the stop was written (``out``), or not claiming it was
    kept at all when nothing was written."""
    hint = "; ".join(part for part in (p.strip() for p in exc.hint.split(";")) if part and part != KEPT)
    if out is not None:
        hint = "; ".join(filter(None, (hint, f"{KEPT} in {out}")))
    return type(exc)(exc.what, t_us=exc.t_us, where=exc.where, hint=hint, run=exc.run)


def _write(run, summary: dict, args, cost) -> None:
    """The run's files into ``args.out`` (all or nothing); ``summary`` gains the file names."""
    if cost is not None:
        summary |= {"estimated_steps": cost.steps, "estimated_kernel_s": cost.wall_s}
    from taperchain.provenance import provenance

    with staged_directory(args.out) as stage:
        files = run.write(stage, summary=summary, resolved=solvers.resolved_keys(run.scene), provenance=provenance())
        if args.plot:
            from .overview import plot_overview

            plot_overview(run, stage / "overview.png")
            files.append("overview.png")
    summary["files"] = files


def _print_human(s: dict, scene) -> None:
    def fmt(x, spec):
        return "n/a" if x is None else format(x, spec)

    c = scene.chain
    grains = s.get("grains", c.grains)
    print(f"{s['solver']}: {c.kind} chain, N = {grains}, q = {c.taper:g}, {c.material}, "
          f"{scene.impact.velocity_m_s:g} m/s into the {scene.impact.end} end")
    print(f"  E_K      = {fmt(s['E_K'], '.6f')}   (tail KE first peak / KE_in, at {fmt(s['t_peak_us'], '.3f')} µs)")
    print(f"  F_out    = {fmt(s['F_out_kN'], '.5g')} kN (first peak on the tail wall, at {fmt(s['t_F_out_us'], '.3f')} µs)")
    print(f"  F_tail   = {fmt(s['F_tail_net_kN'], '.5g')} kN (the seed's F_out: first peak of the net force on the "
          f"tail grain, at {fmt(s['t_F_tail_net_us'], '.3f')} µs)")
    if s.get("t_contact_us") is not None or s.get("F_max_kN") is not None:   # one or two bodies (model/impact.py)
        print(f"  impact   = e {fmt(s['restitution_e'], '.6f')}, t_c {fmt(s['t_contact_us'], '.4f')} µs, "
              f"F_max {fmt(s['F_max_kN'], '.5g')} kN, δ_p {fmt(s['delta_p_mm'], '.4g')} mm (the struck contact)")
    if s["energy_error"] is not None:
        balance = f"energy error = {s['energy_error']:.2e}"
    else:  # lossy: what the losses have left by the end of the run
        balance = f"energy left at {s['t_end_us']:.4g} µs = {100 * s['energy_final_J'] / s['KE_in_J']:.2f} % of KE_in"
    print(f"  KE_in    = {s['KE_in_J']:.6g} J;  {balance}")
    line = f"  {s['steps']} steps of {s['dt_us']:.4g} µs, {s['kernel_s'] * 1e3:.2f} ms in the kernel"
    if "ns_per_grain_step" in s:
        line += f" ({s['ns_per_grain_step']:.2f} ns per grain-step)"
    if "elements" in s:
        line += f"; {s['elements']} elements, {s['dofs']} dofs"
    print(line)
