"""Accuracy versus cost of the discrete solvers' knobs.

For a few representative scenes and every integrator worth having —

- ``verlet``  velocity Verlet (seed §1.3.5), knob ``run.contact_time_fraction``
  (dt = fraction × shortest contact time, timestep.py);
- ``yoshida4`` its 4th-order symplectic composition (lossless only), same knob;
- ``verlet-seed`` (lossy scenes) Verlet with the seed's unloading switch
  (``contact.unloading_switch = "seed"``: first order) instead of the
  default located switch (second order, restitution.py);
- ``DOP853``, ``RK45`` adaptive Runge–Kutta with event location (odeint.py),
  knob ``rtol`` —

it measures the errors of the headline observables against a tight reference,

    E_K error        |E_K − E_K,ref|                    (E_K is already a ratio)
    F_out error      |F_out − F_out,ref| / F_out,ref
    energy error     |E_end − KE_in| / KE_in            (lossless only)

and the cost: force evaluations, kernel time (numba kernels only, compiled
before timing) and whole-call wall time (best of a few repeats: the machine
is shared, ratios measured in one run are what counts).

The reference of a lossless scene is yoshida4 at fraction 1e-5, cross-checked
against DOP853 at rtol 1e-13; of a lossy scene DOP853 at 1e-13 cross-checked
against RK45 at 1e-12 (the continuous-time restitution of odeint.py; the
kernel's located switch converges to it at second order in dt, the seed's
rule at first order). The two
references' disagreement is the floor below which no error is resolved.

Observed orders are slopes of log(error) against log(dt) (fixed-step
methods) and against log(force evaluations) for all methods, fitted where the
error lies well above the reference floor.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from taperchain.model.scene import Scene, load_scene

from .odeint import solve_ivp_chain
from .solver import solve

log = logging.getLogger(__name__)

FIXED_STEP = ("verlet", "yoshida4", "verlet-seed")
ADAPTIVE = ("DOP853", "RK45")
METHODS = ("verlet", "yoshida4") + ADAPTIVE
#: Accuracy levels of the verdict.
LEVELS = tuple(10.0 ** -k for k in range(3, 11))
#: Errors are fitted for orders only where they exceed the reference floor by this factor.
FLOOR_FACTOR = 30.0
#: Repeat cheap runs until they have taken this long in total (then keep the fastest).
TIMING_BUDGET_S = 0.3


@dataclass(frozen=True)
class AccuracyScene:
    """One representative scene: its overrides and the methods that apply."""

    name: str
    overrides: tuple[str, ...]
    methods: tuple[str, ...] = METHODS

    def scene(self) -> Scene:
        return load_scene(overrides=list(self.overrides))


SCENES = (
    AccuracyScene("default", ()),
    AccuracyScene("N20_q0", ("chain.grains=20", "chain.taper=0")),
    AccuracyScene("lossy", ("contact.restitution=0.05", 'chain.material="SiC"'), ("verlet", "verlet-seed") + ADAPTIVE),
    AccuracyScene("decorated", ('chain.kind="decorated"', "chain.grains=5", "chain.interstitial=0.3",
                                "chain.taper=0.1")),
)

LADDERS = {
    "verlet": (1 / 20, 1 / 50, 1 / 100, 1 / 200, 1 / 500, 1 / 1000, 1 / 1500, 1 / 3000, 1 / 10000, 1 / 30000, 1e-5),
    "yoshida4": (1 / 20, 1 / 50, 1 / 100, 1 / 200, 1 / 500, 1 / 1000, 1 / 3000, 1 / 10000),
    "verlet-seed": (1 / 50, 1 / 200, 1 / 1000, 1 / 3000, 1 / 10000, 1 / 30000),
    "DOP853": tuple(10.0 ** -k for k in range(3, 14)),
    "RK45": tuple(10.0 ** -k for k in range(3, 13)),
}
QUICK_LADDERS = {
    "verlet": (1 / 50, 1 / 200, 1 / 1000, 1 / 5000),
    "yoshida4": (1 / 50, 1 / 200, 1 / 1000),
    "verlet-seed": (1 / 50, 1 / 1000),
    "DOP853": (1e-4, 1e-7, 1e-10),
    "RK45": (1e-4, 1e-7, 1e-10),
}
REFERENCE_FRACTION, QUICK_REFERENCE_FRACTION = 1e-5, 1e-4


def _one_run(scene: Scene, method: str, knob: float) -> dict:
    start = time.perf_counter()
    if method in FIXED_STEP:
        switch = "seed" if method == "verlet-seed" else "located"
        integrator = "yoshida4" if method == "yoshida4" else "verlet"
        run = solve(scene.replace(**{"run.integrator": integrator, "run.contact_time_fraction": knob,
                                     "contact.unloading_switch": switch}))
        wall = time.perf_counter() - start
        stages = 3 if method == "yoshida4" else 1
        o = run.observables
        return {"E_K": o.E_K, "F_out_kN": o.F_out_kN, "energy_error": o.energy_error,
                "dt_us": run.cost.dt_us, "nfev": run.cost.steps * stages, "kernel_s": run.cost.kernel_s,
                "wall_s": wall}
    run = solve_ivp_chain(scene, method=method, rtol=knob)
    wall = time.perf_counter() - start
    o = run.observables
    return {"E_K": o.E_K, "F_out_kN": o.F_out_kN, "energy_error": o.energy_error,
            "dt_us": math.nan, "nfev": run.details["nfev"], "kernel_s": math.nan, "wall_s": wall}


def run_method(scene: Scene, method: str, knob: float, *, repeats: bool = True) -> dict:
    """One run's observables and cost; cheap runs are repeated and the fastest times kept."""
    runs = []
    while not runs or (repeats and sum(r["wall_s"] for r in runs) < TIMING_BUDGET_S and len(runs) < 5):
        runs.append(_one_run(scene, method, knob))
    best = dict(min(runs, key=lambda r: r["wall_s"]))
    best["kernel_s"] = min(r["kernel_s"] for r in runs)
    return best


def reference(scene: Scene, *, quick: bool = False) -> tuple[dict, dict]:
    """The tight reference and its disagreement with the cross-check (both dicts of observables)."""
    lossless = not scene.contact.lossy
    if lossless:
        fraction = QUICK_REFERENCE_FRACTION if quick else REFERENCE_FRACTION
        ref = run_method(scene, "yoshida4", fraction, repeats=False)
        check = run_method(scene, "DOP853", 1e-13, repeats=False)
        ref["label"], check["label"] = f"yoshida4 fraction {fraction:g}", "DOP853 rtol 1e-13"
    else:
        ref = run_method(scene, "DOP853", 1e-13, repeats=False)
        check = run_method(scene, "RK45", 1e-11 if quick else 1e-12, repeats=False)
        ref["label"], check["label"] = "DOP853 rtol 1e-13", f"RK45 rtol {1e-11 if quick else 1e-12:g}"
    agreement = errors(check, ref)
    agreement["label"] = f"{ref['label']} vs {check['label']}"
    return ref, agreement


def errors(row: dict, ref: dict) -> dict:
    """E_K, F_out and energy errors of ``row`` against ``ref`` (definitions in the module docstring)."""
    def rel(a, b):
        return math.nan if a is None or b is None else abs(a - b) / abs(b)
    e_k = math.nan if row["E_K"] is None or ref["E_K"] is None else abs(row["E_K"] - ref["E_K"])
    energy = math.nan if row["energy_error"] is None else abs(row["energy_error"])
    return {"E_K_error": e_k, "F_out_rel_error": rel(row["F_out_kN"], ref["F_out_kN"]),
            "energy_error_abs": energy}


def warm_up(scene: Scene, methods) -> None:
    """Compile the numba kernels a scene's methods use (so no timing includes compilation)."""
    for method in methods:
        if method in FIXED_STEP:
            _one_run(scene, method, 1 / 20)


def measure_scene(case: AccuracyScene, *, quick: bool = False) -> tuple[list[dict], dict]:
    """Every method × knob of one scene: rows of the table, and the reference agreement."""
    scene = case.scene()
    warm_up(scene, case.methods)
    ref, agreement = reference(scene, quick=quick)
    ladders = QUICK_LADDERS if quick else LADDERS
    rows = []
    for method in case.methods:
        for knob in ladders[method]:
            row = run_method(scene, method, knob)
            row.update(errors(row, ref))
            row.update(scene=case.name, method=method, knob=knob)
            rows.append(row)
            log.info("%s %s %g: E_K error %.2e, F_out %.2e, wall %.4f s", case.name, method, knob,
                     row["E_K_error"], row["F_out_rel_error"], row["wall_s"])
    agreement["E_K_ref"] = ref["E_K"]
    agreement["F_out_ref_kN"] = ref["F_out_kN"]
    return rows, agreement


def fitted_order(x, err, *, floor: float) -> float:
    """Slope of log(err) against log(x) over the points with err > FLOOR_FACTOR·floor (nan if < 3)."""
    x, err = np.asarray(x, float), np.asarray(err, float)
    keep = np.isfinite(err) & (err > max(FLOOR_FACTOR * floor, 1e-14)) & (err < 1e-2)
    if keep.sum() < 3:
        return math.nan
    return float(np.polyfit(np.log(x[keep]), np.log(err[keep]), 1)[0])


def convergence_orders(rows: list[dict], agreements: dict) -> list[dict]:
    """Per scene and method: order in dt (fixed step) and work exponent (−slope against nfev)."""
    out = []
    for scene in dict.fromkeys(r["scene"] for r in rows):
        for method in dict.fromkeys(r["method"] for r in rows if r["scene"] == scene):
            sel = [r for r in rows if r["scene"] == scene and r["method"] == method]
            entry = {"scene": scene, "method": method}
            for metric, floor_key in (("E_K_error", "E_K_error"), ("F_out_rel_error", "F_out_rel_error")):
                floor = agreements[scene][floor_key]
                floor = 0.0 if not math.isfinite(floor) else floor
                err = [r[metric] for r in sel]
                if method in FIXED_STEP:
                    entry[f"{metric}_dt_order"] = fitted_order([r["dt_us"] for r in sel], err, floor=floor)
                else:
                    entry[f"{metric}_rtol_slope"] = fitted_order([r["knob"] for r in sel], err, floor=floor)
                entry[f"{metric}_work_exponent"] = -fitted_order([r["nfev"] for r in sel], err, floor=floor)
            if method in FIXED_STEP:
                energy = [r["energy_error_abs"] for r in sel]
                entry["energy_dt_order"] = fitted_order([r["dt_us"] for r in sel], energy, floor=0.0)
            out.append(entry)
    return out


def worst_error(row: dict) -> float:
    """max(E_K error, F_out relative error): the accuracy of the two headline observables together."""
    vals = [row["E_K_error"], row["F_out_rel_error"]]
    vals = [v for v in vals if math.isfinite(v)]
    return max(vals) if vals else math.nan


def verdict(rows: list[dict], agreements: dict, *, metric: str = "E_K_error", levels=LEVELS) -> list[dict]:
    """For each scene and accuracy level: the cheapest run (whole-call wall time) reaching it."""
    out = []
    for scene in dict.fromkeys(r["scene"] for r in rows):
        agr = agreements[scene]
        floor = max(agr["E_K_error"], agr["F_out_rel_error"] if metric == "worst" else 0.0)
        sel = [r for r in rows if r["scene"] == scene]
        for level in levels:
            ok = [r for r in sel if (worst_error(r) if metric == "worst" else r[metric]) <= level]
            entry = {"scene": scene, "metric": metric, "level": level, "resolved": level > 3.0 * floor}
            if ok:
                best = min(ok, key=lambda r: r["wall_s"])
                per_method = {}
                for r in ok:
                    if r["method"] not in per_method or r["wall_s"] < per_method[r["method"]]["wall_s"]:
                        per_method[r["method"]] = r
                entry.update(method=best["method"], knob=best["knob"], wall_s=best["wall_s"],
                             per_method={m: (r["knob"], r["wall_s"]) for m, r in per_method.items()})
            else:
                entry.update(method=None, knob=math.nan, wall_s=math.nan, per_method={})
            out.append(entry)
    return out


AUTO_TIMESTEP_SCENES = (
    AccuracyScene("default", ()),
    AccuracyScene("N20_q0", ("chain.grains=20", "chain.taper=0")),
    AccuracyScene("lossy_N20_q0.1_w0.1", ("chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1")),
    AccuracyScene("decorated_f0.1_N11", ('chain.kind="decorated"', "chain.grains=11", "chain.interstitial=0.1")),
)
FINE_TIMESTEP_US = 1e-5
AUTO_TIMESTEP_TOLERANCE = 1e-6


def auto_timestep_check(case: AccuracyScene, *, tolerance: float = AUTO_TIMESTEP_TOLERANCE) -> dict:
    """E_K at the default ``run.contact_time_fraction`` against a dt = 1e-5 µs run.

    When the difference exceeds ``tolerance``, the fraction that would meet it
    is found by halving (``fraction_needed``).
    """
    scene = case.scene()
    auto = solve(scene)
    fine = solve(scene.replace(**{"run.timestep_us": FINE_TIMESTEP_US}))
    e_auto, e_fine = auto.observables.E_K, fine.observables.E_K
    diff = abs(e_auto - e_fine)
    out = {"scene": case.name, "fraction": scene.run.contact_time_fraction, "dt_us": auto.cost.dt_us,
           "E_K_auto": e_auto, "E_K_fine": e_fine, "difference": diff, "fraction_needed": math.nan}
    if diff > tolerance:
        fraction = scene.run.contact_time_fraction
        while diff > tolerance and fraction > 1e-6:
            fraction /= 2.0
            diff = abs(solve(scene.replace(**{"run.contact_time_fraction": fraction})).observables.E_K - e_fine)
        out["fraction_needed"] = fraction
    return out


def plot_error_vs_wall(rows: list[dict], path) -> None:
    """Log-log error against whole-call wall time, one column per scene (matplotlib Agg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    metrics = (("E_K_error", "|ΔE_K|"), ("F_out_rel_error", "|ΔF_out|/F_out"), ("energy_error_abs", "|energy error|"))
    fig, axes = plt.subplots(len(metrics), len(scenes), figsize=(4 * len(scenes), 3.2 * len(metrics)),
                             squeeze=False, sharex="col")
    markers = {"verlet": "o", "verlet-seed": "x", "yoshida4": "s", "DOP853": "^", "RK45": "v"}
    for j, scene in enumerate(scenes):
        for i, (metric, label) in enumerate(metrics):
            ax = axes[i, j]
            for method in dict.fromkeys(r["method"] for r in rows if r["scene"] == scene):
                sel = [r for r in rows if r["scene"] == scene and r["method"] == method
                       and math.isfinite(r[metric]) and r[metric] > 0]
                if sel:
                    ax.loglog([r["wall_s"] for r in sel], [r[metric] for r in sel],
                              marker=markers.get(method, "."), label=method)
            ax.grid(True, which="both", alpha=0.3)
            if i == 0:
                ax.set_title(scene)
            if j == 0:
                ax.set_ylabel(label)
            if i == len(metrics) - 1:
                ax.set_xlabel("wall time per call (s)")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
