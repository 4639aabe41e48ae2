"""The hard-case matrix of the discrete solver (``taperchain bench --hard-cases``).

Question: does every hard case either run stably or get refused up front with
the reason? For each case of :data:`CASES` (docs/hard_cases.md says why each
is hard) the scene is

1. translated (discrete/problem.py): a refusal (``run.max_steps``, radii out of
   range) is a row with its one-line reason;
2. run with the automatic step, timed (whole ``solve`` call, kernels compiled
   beforehand); an instability or a breakdown detected during the run
   (survey.py) is a row with its time, place and reason;
3. run again with a 10× smaller step (``run.contact_time_fraction`` / 10).

Stable means: every number finite, the energy error ≤ ENERGY_LIMIT when
lossless (the energy only falls when lossy), and E_K of the automatic step
within AGREEMENT of the 10× smaller one.

:func:`stepping_study` measures the adaptive step against the fixed one
(accuracy against wall time, both ladders against a fixed-step reference at
fraction 1/30000), and :func:`target_rows` the issue's two targets:
N = 40, q = 0.3 to its first tail peak, and adaptive against fixed at
N = 25, q = 0.3.

Units: µs, kN, J, s.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

from taperchain.errors import InstabilityError, SceneError
from taperchain.model.scene import Scene, load_scene

from .problem import problem_of
from .solver import solve

log = logging.getLogger(__name__)

#: A lossless run is stable when its relative energy error stays below this.
ENERGY_LIMIT = 1.0e-4
#: ... and E_K of the automatic step agrees with a 10× smaller step to this (absolute: E_K is a ratio).
AGREEMENT = 1.0e-6
#: Repeat runs shorter than this (s) and keep the fastest.
REPEAT_BELOW_S = 0.3


@dataclass(frozen=True)
class HardCase:
    """One row of the matrix: its scene (full and CI-sized) and why it is hard."""

    name: str
    overrides: tuple[str, ...]
    why: str
    quick: tuple[str, ...] | None = None   # the CI-sized scene (None: the same)
    compare_fine: bool = True              # also run a 10× smaller step

    def scene(self, *, quick: bool = False) -> Scene:
        return load_scene(overrides=list(self.quick if quick and self.quick is not None else self.overrides))


ADAPTIVE = ("run.stepping=adaptive",)
CASES = (
    HardCase("decorated f = 0.05", ("chain.kind=decorated", "chain.grains=21", "chain.taper=0.05",
                                    "chain.interstitial=0.05"),
             "interstitials weigh f³ = 1.25e-4 of their neighbours; contact times 20× shorter"),
    HardCase("q = 0.3, N = 13", ("chain.grains=13", "chain.taper=0.3"),
             "the strongest taper the model survives at q = 0.3 (N = 14 is crushed); mass ratio 0.34 a contact"),
    HardCase("q = 0.3, N = 13, adaptive", ("chain.grains=13", "chain.taper=0.3") + ADAPTIVE,
             "the same with the adaptive step"),
    HardCase("q = 0.3, N = 40", ("chain.grains=40", "chain.taper=0.3"),
             "the issue's case: tail radius 4.5e-6 mm, contact times 1e-6 of the head's", compare_fine=False),
    HardCase("q = 0.3, N = 40, adaptive", ("chain.grains=40", "chain.taper=0.3") + ADAPTIVE,
             "the same with the adaptive step", compare_fine=False),
    HardCase("q = 0.2, N = 25, adaptive", ("chain.grains=25", "chain.taper=0.2") + ADAPTIVE,
             "a strong taper whose pulse stays clean: radius ratio 4.7e-3"),
    HardCase("N = 10 000", ("chain.grains=10000", "chain.taper=0"),
             "a long monodisperse chain: 10⁴ grains, the pulse crosses 10⁴ contacts",
             quick=("chain.grains=500", "chain.taper=0")),
    HardCase("N = 10 000, q = 0.08", ("chain.grains=10000",),
             "the default taper over 10⁴ grains: radii down to 1e-362 mm", compare_fine=False),
    HardCase("n = 10", ("contact.exponent=10",), "a stiff power law: force ∝ δ⁹"),
    HardCase("ω = 0.1, N = 200, q = 0", ("chain.grains=200", "chain.taper=0", "contact.restitution=0.1"),
             "lossy over 200 contacts", quick=("chain.grains=60", "chain.taper=0", "contact.restitution=0.1")),
    HardCase("ω = 0.1, N = 200, q = 0.08", ("chain.grains=200", "contact.restitution=0.1"),
             "lossy and tapered over 200 grains: radii down to 3e-7 mm", compare_fine=False),
    HardCase("ω = 0.1, N = 200, q = 0.08, adaptive", ("chain.grains=200", "contact.restitution=0.1") + ADAPTIVE,
             "the same with the adaptive step", compare_fine=False,
             quick=("chain.grains=60", "contact.restitution=0.1") + ADAPTIVE),
    HardCase("500 m/s", ("impact.velocity_m_s=500",), "50× the seed's impact speed"),
    HardCase("µm radii", ("chain.head_radius_mm=0.005",), "a 5 µm head grain: times ×1e-3, forces ×1e-6"),
)


def _timed(scene: Scene):
    """(run, wall s): the fastest of a few calls when they are short."""
    best, runs = math.inf, None
    total = 0.0
    while runs is None or (total < REPEAT_BELOW_S and best < REPEAT_BELOW_S / 3):
        start = time.perf_counter()
        run = solve(scene)
        wall = time.perf_counter() - start
        total += wall
        if wall < best:
            best, runs = wall, run
    return runs, best


def warm_up(scene: Scene) -> None:
    """Compile the kernels ``scene`` needs (a run of a few µs), so no timing includes compilation."""
    try:
        problem = problem_of(scene)
    except SceneError:
        return
    short = scene.replace(**{"run.duration_us": max(problem.dt_us * 50, 1e-9)})
    try:
        solve(short)
    except (SceneError, InstabilityError):
        pass


def measure(scene: Scene, *, compare_fine: bool = True) -> dict:
    """One case: its outcome ("stable", "unstable", "refused", "stopped") and measured figures."""
    row: dict = {"stepping": scene.run.stepping}
    try:
        problem_of(scene)
    except SceneError as exc:
        return row | {"outcome": "refused", "reason": str(exc)}
    warm_up(scene)
    start = time.perf_counter()
    try:
        run, wall = _timed(scene)
    except InstabilityError as exc:
        return row | {"outcome": "stopped", "reason": str(exc), "wall_s": time.perf_counter() - start,
                      "t_us": exc.t_us}
    o, c = run.observables, run.cost
    row |= {"E_K": o.E_K, "F_out_kN": o.F_out_kN, "t_peak_us": o.t_peak_us, "energy_error": o.energy_error,
            "energy_left": None if o.energy_final_J is None else o.energy_final_J / o.KE_in_J,
            "steps": c.steps, "dt_us": c.dt_us, "wall_s": wall, "warnings": list(run.warnings),
            "dt_max_us": run.details.get("dt_max_us")}
    finite = all(x is None or math.isfinite(x) for x in (o.E_K, o.F_out_kN, o.energy_error))
    energy_ok = (abs(o.energy_error) <= ENERGY_LIMIT if o.energy_error is not None
                 else o.energy_final_J <= o.KE_in_J)
    agrees = True
    if compare_fine:
        fine_scene = scene.replace(**{"run.contact_time_fraction": scene.run.contact_time_fraction / 10})
        warm_up(fine_scene)
        start = time.perf_counter()
        fine = solve(fine_scene)
        row["fine_wall_s"] = time.perf_counter() - start
        fo = fine.observables
        row["E_K_fine"] = fo.E_K
        row["dE_K"] = None if o.E_K is None or fo.E_K is None else abs(o.E_K - fo.E_K)
        row["dF_rel"] = (None if o.F_out_kN is None or fo.F_out_kN is None
                         else abs(o.F_out_kN - fo.F_out_kN) / abs(fo.F_out_kN))
        agrees = row["dE_K"] is not None and row["dE_K"] <= AGREEMENT
    row["outcome"] = "stable" if finite and energy_ok and agrees else "unstable"
    return row


def size_independence(*, quick: bool = False) -> dict:
    """E_K, t_peak and F_out of the default chain at head radius 5 mm, 5 µm (and 5 nm): the seed's
    self-similarity, t ∝ R and F ∝ R² at a given impact speed."""
    radii = (5.0, 0.005) if quick else (5.0, 0.005, 5e-6)
    runs = {r: solve(load_scene(overrides=[f"chain.head_radius_mm={r}"])).observables for r in radii}
    ref = runs[5.0]
    return {f"{r:g}": {"E_K": o.E_K, "dE_K": abs(o.E_K - ref.E_K), "t_peak_ratio": o.t_peak_us / ref.t_peak_us,
                       "F_out_ratio": o.F_out_kN / ref.F_out_kN, "R_ratio": r / 5.0}
            for r, o in runs.items()}


def run_matrix(*, quick: bool = False) -> list[dict]:
    rows = []
    for case in CASES:
        log.info("hard case: %s", case.name)
        row = measure(case.scene(quick=quick), compare_fine=case.compare_fine)
        scene_text = " ".join(f"--set {o}" for o in (case.quick if quick and case.quick else case.overrides))
        rows.append({"case": case.name, "why": case.why, "command": f"taperchain run {scene_text}"} | row)
    return rows


STUDY_SCENES = {
    "q = 0.2, N = 25": ("chain.grains=25", "chain.taper=0.2"),
    "q = 0.3, N = 13": ("chain.grains=13", "chain.taper=0.3"),
    "q = 0.1, N = 20, ω = 0.1": ("chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1"),
    "decorated f = 0.05": ("chain.kind=decorated", "chain.grains=21", "chain.taper=0.05", "chain.interstitial=0.05"),
}
STUDY_FRACTIONS = (1 / 100, 1 / 300, 1 / 1000, 1 / 1500, 1 / 3000, 1 / 10000)
REFERENCE_FRACTION = 1 / 30000


def stepping_study(*, quick: bool = False) -> list[dict]:
    """Fixed and adaptive step over a ladder of fractions: |ΔE_K|, |ΔF_out|/F_out against the fixed step at
    REFERENCE_FRACTION, steps and wall time."""
    scenes = dict(list(STUDY_SCENES.items())[:1]) if quick else STUDY_SCENES
    fractions = (1 / 300, 1 / 1500) if quick else STUDY_FRACTIONS
    rows = []
    for name, overrides in scenes.items():
        base = load_scene(overrides=list(overrides))
        ref = solve(base.replace(**{"run.contact_time_fraction": 1 / 3000 if quick else REFERENCE_FRACTION}))
        for stepping in ("fixed", "adaptive"):
            for fraction in fractions:
                scene = base.replace(**{"run.stepping": stepping, "run.contact_time_fraction": fraction})
                warm_up(scene)
                run, wall = _timed(scene)
                o, r = run.observables, ref.observables
                rows.append({"scene": name, "stepping": stepping, "fraction": fraction, "steps": run.cost.steps,
                             "wall_s": wall, "E_K": o.E_K, "dE_K": abs(o.E_K - r.E_K),
                             "dF_rel": abs(o.F_out_kN - r.F_out_kN) / r.F_out_kN,
                             "energy_error": o.energy_error})
    return rows


def target_rows(*, quick: bool = False) -> dict:
    """The issue's targets: N = 40, q = 0.3 to its first tail peak (adaptive), and adaptive against the
    fixed-step reference at N = 25, q = 0.3 (the largest the reference still runs, beyond the breakdown:
    run.pass_through = "warn")."""
    out = {}
    n40 = load_scene(overrides=["chain.grains=40", "chain.taper=0.3", "run.stepping=adaptive"])
    out["N40_adaptive"] = measure(n40, compare_fine=False)
    if quick:
        return out
    budget = 200_000_000
    warn = n40.replace(**{"run.pass_through": "warn", "run.max_steps": budget})
    start = time.perf_counter()
    run = solve(warn)
    out["N40_adaptive_warn"] = {"steps": run.cost.steps, "t_reached_us": run.details["t_end_us"],
                                "dt_us": run.cost.dt_us, "wall_s": time.perf_counter() - start,
                                "max_steps": budget, "E_K": run.observables.E_K}
    n25 = ["chain.grains=25", "chain.taper=0.3", "run.pass_through=warn"]
    for stepping in ("fixed", "adaptive"):
        scene = load_scene(overrides=n25 + [f"run.stepping={stepping}"])
        warm_up(scene)
        start = time.perf_counter()
        run = solve(scene)
        out[f"N25_{stepping}"] = {"E_K": run.observables.E_K, "F_out_kN": run.observables.F_out_kN,
                                  "t_peak_us": run.observables.t_peak_us, "steps": run.cost.steps,
                                  "wall_s": time.perf_counter() - start}
    a, f = out["N25_adaptive"]["E_K"], out["N25_fixed"]["E_K"]
    out["N25_dE_K"] = None if a is None or f is None else abs(a - f)
    return out


def survey_cost(*, quick: bool = False) -> list[dict]:
    """What the stability survey (survey.py) costs the fixed-step solver: µs per survey of a state in mid-run,
    the steps between surveys (solver.chunk_steps) and the share of the kernel time that makes."""
    import numpy as np

    from . import kernel as K
    from .solver import KernelState, chunk_steps, kernel_spec
    from .survey import S_SIZE, Contacts, survey

    cases = ((("chain.grains=13", "chain.taper=0.3"), 20_000), (("chain.grains=20", "chain.taper=0.2"), 200_000),
             (("chain.grains=2000" if quick else "chain.grains=10000", "chain.taper=0"), 200_000))
    rows = []
    for overrides, steps in cases:
        problem = problem_of(load_scene(overrides=list(overrides)))
        st = KernelState(problem)
        spec = kernel_spec(problem)
        integrate, accelerations = K.build_kernel(spec)
        accelerations(st.u, st.acc, *st.contacts(), st.forces)
        records = K.empty_records(spec, problem.chain.grains, 1)
        integrate(st.u, st.v, st.acc, *st.contacts(), problem.dt_us, 0, steps + 1, *records, st.forces, st.events, 0)
        start = time.perf_counter()
        integrate(st.u, st.v, st.acc, *st.contacts(), problem.dt_us, steps, steps + 1, *records, st.forces,
                  st.events, 0)
        per_step = (time.perf_counter() - start) / steps
        contacts = Contacts.of(problem.chain, problem.exponent, problem.ke_in_J)
        out = np.zeros(S_SIZE)
        survey(st.u, st.v, *contacts.args(), 0.0, out)
        start = time.perf_counter()
        for _ in range(100):
            survey(st.u, st.v, *contacts.args(), 0.0, out)
        per_survey = (time.perf_counter() - start) / 100
        chunk = chunk_steps(problem)
        rows.append({"scene": " ".join(overrides), "survey_us": 1e6 * per_survey, "steps_per_survey": chunk,
                     "kernel_step_us": 1e6 * per_step, "share": per_survey / (chunk * per_step)})
    return rows


#: (taper, first N, step) of the crush-boundary scan.
CRUSH_SCAN = ((0.3, 12, 1), (0.25, 15, 1), (0.2, 25, 1), (0.15, 26, 2), (0.1, 30, 5), (0.08, 40, 10))


def crush_boundary(*, quick: bool = False) -> list[dict]:
    """For each taper, the longest chain scanned whose grains stay apart and the first that is crushed
    (adaptive step; survey.py), with the crush screen of sweeps (cost.crush_ratio) at both."""
    from .cost import crush_ratio
    from .problem import translate

    rows = []
    for taper, first, step in CRUSH_SCAN[:1] if quick else CRUSH_SCAN:
        last_ok = None
        for grains in range(first, 100_000, step):
            scene = load_scene(overrides=[f"chain.grains={grains}", f"chain.taper={taper}", "run.stepping=adaptive"])
            p = translate(scene)
            ratio = crush_ratio(p.chain, p.v0_mm_us, p.exponent)
            try:
                solve(scene)
            except InstabilityError as exc:
                rows.append({"taper": taper, "last_ok": last_ok, "crushed": grains, "t_us": exc.t_us,
                             "where": exc.where, "ratio_crushed": ratio,
                             "ratio_ok": None if last_ok is None else last_ok[1]})
                break
            last_ok = (grains, ratio)
    for r in rows:
        r["last_ok"] = None if r["last_ok"] is None else r["last_ok"][0]
    return rows


ESTIMATE_SCENES = (
    (), ("chain.grains=20", "chain.taper=0"), ("chain.grains=20", "chain.taper=0.2"), ("chain.grains=13", "chain.taper=0.3"),
    ("chain.kind=decorated", "chain.grains=21", "chain.taper=0.05", "chain.interstitial=0.05"),
    ("contact.exponent=10",), ("chain.grains=20", "chain.taper=0.1", "contact.restitution=0.1"),
    ("impact.end=small", "chain.grains=8"), ("chain.grains=500", "chain.taper=0"),
    ("chain.grains=20", "chain.taper=0.2", "run.stepping=adaptive"),
    ("chain.grains=13", "chain.taper=0.3", "run.stepping=adaptive"),
    ("chain.grains=25", "chain.taper=0.2", "run.stepping=adaptive"),
)


def estimate_accuracy(*, quick: bool = False) -> list[dict]:
    """The up-front estimate (cost.py) against the run: simulated time to the first peak, steps, kernel time."""
    from .cost import estimate

    rows = []
    for overrides in ESTIMATE_SCENES[:4] if quick else ESTIMATE_SCENES:
        scene = load_scene(overrides=list(overrides))
        guess = estimate(problem_of(scene))
        warm_up(scene)
        run = solve(scene)
        rows.append({"scene": " ".join(overrides) or "default", "t_est_us": guess.t_us,
                     "t_peak_us": run.observables.t_peak_us, "steps_est": guess.steps, "steps": run.cost.steps,
                     "kernel_est_s": guess.wall_s, "kernel_s": run.cost.kernel_s})
    return rows


def hard_cases(*, quick: bool = False) -> dict:
    """Everything ``taperchain bench --hard-cases`` reports."""
    return {"quick": quick, "matrix": run_matrix(quick=quick), "size": size_independence(quick=quick),
            "stepping": stepping_study(quick=quick), "targets": target_rows(quick=quick),
            "estimate": estimate_accuracy(quick=quick), "crush": crush_boundary(quick=quick),
            "survey": survey_cost(quick=quick)}


def _g(x, spec=".3g") -> str:
    return "—" if x is None else format(x, spec)


def format_report(result: dict) -> str:
    lines = ["# Hard cases of the discrete solver" + (" (quick: CI-sized scenes)" if result["quick"] else ""), "",
             f"stable = finite, |energy error| ≤ {ENERGY_LIMIT:g} (lossless) or energy only falling (lossy), and "
             f"|ΔE_K| ≤ {AGREEMENT:g} against a 10× smaller step", "",
             "| case | outcome | E_K | energy error / left | steps | dt (µs) | wall (s) | |ΔE_K| 10× | |ΔF|/F 10× |",
             "|---|---|---|---|---|---|---|---|---|"]
    reasons = []
    for r in result["matrix"]:
        if r["outcome"] in ("refused", "stopped"):
            lines.append(f"| {r['case']} | **{r['outcome']}** ({len(reasons) + 1}) | | | | | {_g(r.get('wall_s'), '.2g')} | | |")
            reasons.append(f"({len(reasons) + 1}) {r['case']}: {r['reason']}")
            continue
        energy = (f"{r['energy_error']:.1e}" if r["energy_error"] is not None
                  else f"{100 * r['energy_left']:.1f} % left")
        dt = _g(r["dt_us"]) + (f" … {_g(r['dt_max_us'])}" if r.get("dt_max_us") else "")
        lines.append(f"| {r['case']} | {r['outcome']} | {_g(r['E_K'], '.6g')} | {energy} | {r['steps']:.3g} | {dt} | "
                     f"{r['wall_s']:.3g} | {_g(r.get('dE_K'), '.1e')} | {_g(r.get('dF_rel'), '.1e')} |")
    lines += [""] + reasons + ["", "Commands: " + "; ".join(f"{r['case']}: `{r['command']}`" for r in result["matrix"])]
    lines += ["", "## Size independence (default chain, head radius R; seed §2.3: E_K is size-independent)", "",
              "| R (mm) | E_K | |ΔE_K| vs 5 mm | t_peak / t_peak(5 mm) | F_out / F_out(5 mm) | (R/5 mm), (R/5 mm)² |",
              "|---|---|---|---|---|---|"]
    for r, s in result["size"].items():
        lines.append(f"| {r} | {s['E_K']:.12f} | {s['dE_K']:.1e} | {s['t_peak_ratio']:.6g} | {s['F_out_ratio']:.6g} | "
                     f"{s['R_ratio']:.3g}, {s['R_ratio'] ** 2:.3g} |")
    lines += ["", f"## Adaptive against fixed step (reference: fixed, fraction 1/{1 / REFERENCE_FRACTION:.0f})", "",
              "| scene | stepping | fraction | steps | wall (s) | |ΔE_K| | |ΔF_out|/F_out |", "|---|---|---|---|---|---|---|"]
    for r in result["stepping"]:
        lines.append(f"| {r['scene']} | {r['stepping']} | 1/{1 / r['fraction']:.0f} | {r['steps']:.3g} | "
                     f"{r['wall_s']:.3g} | {r['dE_K']:.1e} | {r['dF_rel']:.1e} |")
    if "estimate" in result:
        lines += ["", "## The estimate against the run (cost.py)", "",
                  "| scene | t estimated (µs) | t_peak (µs) | steps estimated | steps | kernel s estimated | kernel s |",
                  "|---|---|---|---|---|---|---|"]
        for r in result["estimate"]:
            lines.append(f"| {r['scene']} | {r['t_est_us']:.4g} | {_g(r['t_peak_us'], '.4g')} | {r['steps_est']:.3g} | "
                         f"{r['steps']:.3g} | {r['kernel_est_s']:.2g} | {r['kernel_s']:.2g} |")
    if "survey" in result:
        lines += ["", "## What the stability survey costs the fixed step (survey.py)", "",
                  "| scene | µs per survey | steps between surveys | µs per kernel step | share of the kernel time |",
                  "|---|---|---|---|---|"]
        for r in result["survey"]:
            lines.append(f"| {r['scene']} | {r['survey_us']:.3g} | {r['steps_per_survey']} | {r['kernel_step_us']:.3g} | "
                         f"{r['share']:.1e} |")
    if "crush" in result:
        lines += ["", "## Where tapered tails are crushed (adaptive step; survey.py)", "",
                  "| q | longest chain scanned that holds | first crushed | at t (µs) | where | crush_ratio held / crushed |",
                  "|---|---|---|---|---|---|"]
        for r in result["crush"]:
            lines.append(f"| {r['taper']:g} | {r['last_ok']} | {r['crushed']} | {r['t_us']:.4g} | {r['where']} | "
                         f"{_g(r['ratio_ok'])} / {r['ratio_crushed']:.3g} |")
    t = result["targets"]
    lines += ["", "## The issue's targets", ""]
    n40 = t["N40_adaptive"]
    lines.append(f"- N = 40, q = 0.3, adaptive: {n40['outcome']} after {_g(n40.get('wall_s'), '.2g')} s: "
                 f"{n40.get('reason', '')}")
    if "N40_adaptive_warn" in t:
        w = t["N40_adaptive_warn"]
        lines.append(f"- the same with run.pass_through = \"warn\": {w['steps']:.3g} steps in {w['wall_s']:.3g} s reach "
                     f"only t = {w['t_reached_us']:.4g} µs (step down to {w['dt_us']:.2g} µs in the crushed tail); "
                     f"E_K = {w['E_K']}")
    if "N25_fixed" in t:
        f, a = t["N25_fixed"], t["N25_adaptive"]
        lines.append(f"- N = 25, q = 0.3 (run.pass_through = \"warn\"): fixed E_K = {f['E_K']:.6g} ({f['steps']:.3g} steps, "
                     f"{f['wall_s']:.3g} s), adaptive E_K = {a['E_K']:.6g} ({a['steps']:.3g} steps, {a['wall_s']:.3g} s): "
                     f"|ΔE_K| = {_g(t['N25_dE_K'], '.2e')}")
    return "\n".join(lines) + "\n"
