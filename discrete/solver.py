"""The discrete Hertz-chain solver: its entry in the solver registry.

    >>> from taperchain.model.scene import load_scene
    >>> run = solve(load_scene(overrides=["chain.grains=20", "chain.taper=0"]))
    >>> round(run.observables.E_K, 4)
    0.3554

``check(scene)`` and ``solve(scene, *, series, progress) -> Run`` are the
interface every solver offers; ``solve_many(scenes)`` runs many chains at
once through the batched kernel (batch.py), for sweeps; ``estimate(scene)``
says what a run will cost (cost.py). The orchestration is plain Python:
translate the scene (problem.py, which refuses runs above ``run.max_steps``),
compile the kernel the problem needs (kernel.py), run it in chunks (progress,
Ctrl-C safe, a stability survey between chunks: survey.py) and refine the
first-peak observables (observables.py). ``run.stepping = "adaptive"`` runs
the same kernel with a step that follows the active contacts (adaptive.py).

Units inside: mm, µs, mg, kN, J; outputs say theirs in their names.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from taperchain.errors import BreakdownError, InstabilityError, SceneError
from taperchain.model.run import Cost, Observables, Run
from taperchain.model.scene import Scene

from . import events as EV
from . import kernel as K
from .adaptive import build_driver, integrate_adaptive
from .batch import ChainSetup, prepare_kernel, solve_problems
from .continuum import account_energy_J
from .cost import CRUSH_SCREEN, MAX_RECORD_BYTES, Estimate, crush_ratio
from .cost import estimate as estimate_problem
from .driver import (IMPACT_MAX_ROWS, IMPACT_SERIES, NAME, KernelState, RunStart, budget_warning, crossing_warning,
                     energy_warnings, finish, first_peak_warnings, impact_every, impact_of, kernel_spec,
                     observables_of, progress_total, recorded_series, start, wall_force, with_head_velocity)
from .observables import first_peaks
from .problem import ChainProblem, problem_of
from .timestep import contact_times_us
from .survey import RESOLVE_ENERGY, S_CROSS_AT, S_PE, S_SIZE, crossed, survey, survey_verdict

log = logging.getLogger(__name__)

#: Steps per kernel call at most: long runs report progress and survey their state between chunks,
#: every longest contact time (so that a crushed tail is seen within one, survey.py), and every
#: CHUNK_GRAIN_STEPS grain-steps (≈ 0.1 s) at most, MIN_CHUNK_GRAIN_STEPS (≈ 1 ms) at least.
CHUNK_STEPS = 2_000_000
CHUNK_GRAIN_STEPS = 40_000_000
MIN_CHUNK_GRAIN_STEPS = 400_000


def chunk_steps(problem: ChainProblem) -> int:
    """Steps per kernel call (the chunking changes no number: the kernel carries its state across calls)."""
    grains = max(problem.chain.grains, 1)
    times = contact_times_us(problem.chain, problem.v0_mm_us, problem.exponent)
    per_contact = int(times.max() / problem.dt_us) if times.size else CHUNK_STEPS
    most = min(CHUNK_STEPS, CHUNK_GRAIN_STEPS // grains)
    return max(1, min(most, max(per_contact, MIN_CHUNK_GRAIN_STEPS // grains)))


def check(scene: Scene) -> None:
    """Raise a SceneError if the discrete solver cannot run ``scene``."""
    problem_of(scene)


def solve(scene: Scene, *, series=(), progress=None) -> Run:
    """Integrate the scene's chain; ``series`` names the time series to record (outputs.series)."""
    start_wall = time.perf_counter()
    problem = problem_of(scene)
    try:
        if problem.stepping == "adaptive":
            return integrate_adaptive(problem, scene, series=series, progress=progress, start_wall=start_wall)
        return integrate(problem, scene, series=series, progress=progress, start_wall=start_wall)
    except SceneError:
        raise
    except NUMERICAL_FAILURES as exc:  # after the steps (their observables) or in the adaptive loop: no state here
        raise numerical_failure(exc, t_us=math.nan, u=None, v=None) from None


#: What numpy or a kernel raises when the state has gone bad where the survey did not look: the run stops with
#: InstabilityError "numerical failure" (exit 3) instead of a traceback.
NUMERICAL_FAILURES = (ArithmeticError, ValueError, IndexError, np.linalg.LinAlgError)


def numerical_failure(exc: BaseException, *, t_us: float, u, v) -> InstabilityError:
    """The stop for an unexpected exception ``exc`` at ``t_us``: in the first grain with a non-finite position or
    velocity when the state is given, else the chain."""
    where = "the chain"
    if u is not None and v is not None:
        bad = np.flatnonzero(~(np.isfinite(u) & np.isfinite(v)))
        if len(bad):
            where = f"grain {int(bad[0]) + 1}"
    message = " ".join(str(exc).split())[:200] or "no message"
    return InstabilityError(f"numerical failure ({type(exc).__name__}: {message})", t_us=t_us, where=where,
                            hint="lower run.contact_time_fraction (and please report the scene); the output up to then is kept")


def estimate(scene: Scene, *, series=()) -> Estimate:
    """What running ``scene`` will cost (cost.py), recording ``series``; SceneError if the records would not
    fit in memory (outputs.interval_us)."""
    problem = problem_of(scene)
    series = with_head_velocity(series)
    if series and problem.stepping == "fixed":
        _, _, first = record_rows(problem)
        _refuse_large_records(problem, first, record_columns(problem, series))
    return estimate_problem(problem, recording=bool(series), record_columns=record_columns(problem, series))


def record_rows(problem: ChainProblem) -> tuple[int, int, int]:
    """(steps between records, rows at most, rows allocated first) of a recording fixed-step run.

    An auto-duration run ends at its first peaks, long before its cap: its records start at four
    times the rows of the estimated time (cost.py) and double when the run needs more, so that
    memory follows the run, not the cap.
    """
    rec_every = max(1, int(round(problem.interval_us / problem.dt_us)))
    most = problem.steps // rec_every + 1
    if not problem.stop_at_peaks:
        return rec_every, most, most
    expected = estimate_problem(problem).t_us / (rec_every * problem.dt_us)
    return rec_every, most, int(min(most, max(1024, 4 * expected + 2)))


def _grown(arrays, rows: int):
    """The record arrays with ``rows`` rows, the old ones copied in (zero-size ones unchanged)."""
    out = []
    for a in arrays:
        if a.shape[0] == 0:
            out.append(a)
            continue
        b = np.zeros((rows,) + a.shape[1:])
        b[:a.shape[0]] = a
        out.append(b)
    return out


def record_columns(problem: ChainProblem, series) -> int:
    """float64 columns a recorded row takes for ``series``."""
    spec = kernel_spec(problem, tuple(series))
    n = problem.chain.grains
    return ((2 * n if spec.record == 2 else 1 if spec.record else 0) + (n + 1 if spec.record_forces else 0)
            + (1 if spec.record_energy else 0))


def _refuse_large_records(problem: ChainProblem, rows: int, columns: int) -> None:
    size = 8.0 * rows * columns
    if size > MAX_RECORD_BYTES:
        raise SceneError("outputs.interval_us", f"recording {rows:.3g} rows of {columns} columns every "
                                                f"{problem.interval_us:.3g} µs over {problem.duration_us:.4g} µs "
                                                f"would take {size / 1024**3:.3g} GiB (> "
                                                f"{MAX_RECORD_BYTES / 1024**3:g}): set a larger outputs.interval_us "
                                                "or run.duration_us, fewer outputs.series, or "
                                                'run.stepping = "adaptive"')


class FixedRecords:
    """The record arrays of a fixed-step run, row r the state after step r·every (row 0: t = 0); they grow
    with the run (:func:`record_rows`). Nothing is recorded without series (one unused row).

    A one- or two-body scene (model/impact.py, ChainProblem.single_impact) also records its velocities and
    contact forces, every ``stride``-th row being one of the series asked for (:func:`impact_every`):
    ``series`` are those asked for, ``recording`` what the kernel records.
    """

    def __init__(self, problem: ChainProblem, series: tuple):
        self.series = series
        self.stride = 1
        self.recording = series
        if problem.single_impact:
            self.recording = with_head_velocity(series + IMPACT_SERIES)
        self.spec = kernel_spec(problem, self.recording)
        if self.recording:
            self.every, self.most, self.rows = record_rows(problem)
            if self.recording != series:   # the impact's steps, and the series' every stride-th of them
                every = impact_every(problem)
                common = math.gcd(self.every, every) if series else every
                if problem.steps // common <= IMPACT_MAX_ROWS:   # else the series' interval serves both
                    self.stride = self.every // common if series else 1
                    self.every = common
                self.most = problem.steps // self.every + 1
                self.rows = self.most
            _refuse_large_records(problem, self.rows, record_columns(problem, self.recording))
        else:
            self.every, self.most, self.rows = problem.steps + 1, 1, 1
        self.arrays = K.empty_records(self.spec, problem.chain.grains, self.rows)

    def first(self, st: KernelState, pe0: float) -> None:
        """Row 0: the state at rest (forces all 0 but under a preload)."""
        rec_u, rec_v, rec_f, rec_pe = self.arrays
        if self.spec.record == 1:
            rec_v[0, 0] = st.v[0]
        elif self.spec.record == 2:
            rec_u[0], rec_v[0] = st.u, st.v
        if self.spec.record_forces:
            rec_f[0] = st.forces
        if self.spec.record_energy:
            rec_pe[0] = pe0

    def room_for(self, steps: int) -> None:
        """Enough rows for the state after ``steps`` steps (at least doubled when they grow)."""
        needed = steps // self.every + 1
        if self.series and needed > self.rows:
            self.rows = min(self.most, max(needed, 2 * self.rows))
            self.arrays = tuple(_grown(self.arrays, self.rows))

    def recorded(self, problem: ChainProblem, done: int) -> dict:
        """The series asked for, of the rows written up to step ``done`` (every ``stride``-th row)."""
        if not self.series:
            return {}
        rows = done // self.every // self.stride + 1
        arrays = [a[::self.stride] if a.shape[0] else a for a in self.arrays]
        out = recorded_series(self.series, self.spec, problem.chain, problem.dt_us * self.every * self.stride,
                              rows, *arrays, static_energy_J=problem.static_energy_J)
        return {name: s for name, s in out.items() if name in self.series}

    def impact(self, problem: ChainProblem, done: int) -> dict:
        """The impact observables (model/impact.py) of a one- or two-body run from its records, {} for chains."""
        if not problem.single_impact:
            return {}
        rows = done // self.every + 1
        return impact_of(problem, problem.dt_us * self.every * np.arange(rows), self.arrays[1][:rows],
                         self.arrays[2][:rows])


@dataclass
class Stepped:
    """How the steps went: steps done, kernel seconds, Ctrl-C, the first crossing (t, contact) seen with
    run.pass_through = "warn", and the instability that stopped the run (raised once the Run is made)."""

    done: int = 0
    kernel_s: float = 0.0
    interrupted: bool = False
    crossing: tuple | None = None
    failure: InstabilityError | None = None


def _step(problem: ChainProblem, run: RunStart, records: FixedRecords, progress) -> Stepped:
    """The kernel in chunks of :func:`chunk_steps` up to the first peaks or the duration; between chunks
    the stability survey (survey.py) and progress."""
    st, dt = run.state, problem.dt_us
    contacts = st.contacts()
    out = Stepped()
    budget = min(problem.steps, problem.max_steps)
    per_call = chunk_steps(problem)
    expected = estimate_problem(problem).steps if problem.stop_at_peaks else problem.steps
    check = np.zeros(S_SIZE)
    run.integrate(st.u, st.v, st.acc, *contacts, dt, 0, records.every, *records.arrays, st.forces, st.events, 0)
    try:   # (zero steps above: compile or fetch before timing)
        while out.done < budget:
            chunk = min(per_call, budget - out.done)
            records.room_for(out.done + chunk)
            start = time.perf_counter()
            last = run.integrate(st.u, st.v, st.acc, *contacts, dt, chunk, records.every, *records.arrays,
                                 st.forces, st.events, out.done)
            out.kernel_s += time.perf_counter() - start
            stopped = last < out.done + chunk
            out.done = last
            if st.events[EV.EV_GAP_FOUND] > 0.0:   # a contact beyond the nearest neighbour closed: driver.finish
                break
            survey(st.u, st.v, *run.watched.args(), RESOLVE_ENERGY * st.ke_in, check)   # NaN, energy, resolution
            if not problem.power_law:   # its energy account, not a·δⁿ: KE + K·H(δ) or KE + the contacts' work
                check[S_PE] = account_energy_J(problem.continuum, st.u, st.previous)
            try:
                survey_verdict(check, h_us=dt, t_us=out.done * dt, ke_in_J=st.ke_in, lossless=not problem.dissipative or not problem.power_law,
                               grains=problem.chain.grains, radii_mm=problem.chain.radii_mm,
                               stop_crossing=problem.stop_crossing, static_energy_J=problem.static_energy_J)
            except InstabilityError as exc:
                out.failure = exc
                break
            if out.crossing is None and crossed(check):
                out.crossing = (out.done * dt, int(check[S_CROSS_AT]))
            if progress is not None:
                progress(out.done, progress_total(out.done, problem.steps, expected))
            if stopped:
                break
    except KeyboardInterrupt:  # keep the finished steps: the caller writes them
        out.interrupted = True
        log.warning("interrupted at t = %.6g µs; keeping the %d steps done", out.done * dt, out.done)
    except NUMERICAL_FAILURES as exc:  # the last resort: a state the survey did not catch broke a kernel
        out.failure = numerical_failure(exc, t_us=out.done * dt, u=st.u, v=st.v)
    return out


def integrate(problem: ChainProblem, scene: Scene, *, series=(), progress=None, start_wall=None) -> Run:
    """Run a translated problem (``scene`` is carried into the Run for the record only)."""
    start_wall = time.perf_counter() if start_wall is None else start_wall
    records = FixedRecords(problem, with_head_velocity(series))
    run = start(problem, records.recording)
    records.first(run.state, run.pe0_J)
    out = _step(problem, run, records, progress)
    st, chain, dt, done = run.state, problem.chain, problem.dt_us, out.done
    peaks = first_peaks(st.events, grains=chain.grains, tail_mass_mg=chain.masses_mg[-1], ke_in_J=st.ke_in,
                        k_tail=st.k_tail, exponent=problem.exponent, dt_us=dt, tail_offset_mm=problem.tail_offset_mm,
                        preload_kN=problem.preload_kN, wall_force=wall_force(problem, st))
    observables = observables_of(problem, st, peaks | records.impact(problem, done))
    cost = Cost(steps=done, dt_us=dt, kernel_s=out.kernel_s, wall_s=time.perf_counter() - start_wall,
                grain_steps=done * chain.grains)
    details = {"grains": chain.grains, "integrator": problem.integrator,
               "ns_per_grain_step": 1e9 * out.kernel_s / max(done * chain.grains, 1)}
    warnings = first_peak_warnings(observables.E_K, chain.grains) + energy_warnings(observables.energy_error)
    if out.crossing is not None:
        warnings.append(crossing_warning(*out.crossing, chain.grains))
    if done >= problem.max_steps and done < problem.steps and observables.E_K is None:
        warnings.append(budget_warning(done * dt, problem.max_steps))
    return finish(problem, scene, st, observables=observables, cost=cost, recorded=records.recorded(problem, done),
                  details=details, warnings=warnings, interrupted=out.interrupted, failure=out.failure)


def solve_many(scenes) -> list[Run]:
    """First-peak observables of many scenes through the batched kernel (batch.py), in the order given.

    Each Run's cost carries its share of the batch's kernel time; ``details["lane_steps"]``
    its share of the lane-rows the kernel swept.
    """
    start = time.perf_counter()
    alone = [i for i, s in enumerate(scenes) if _alone(s)]
    if alone:  # the batched kernel neither adapts its step nor watches for crushed chains (survey.py)
        runs = dict(zip(alone, (_solve_alone(scenes[i]) for i in alone)))
        rest = [i for i in range(len(scenes)) if i not in runs]
        runs |= dict(zip(rest, solve_many([scenes[i] for i in rest]) if rest else []))
        return [runs[i] for i in range(len(scenes))]
    problems = [problem_of(s) for s in scenes]
    outcomes, timing = solve_problems(problems)
    for scene, o in zip(scenes, outcomes):
        values = [x for x in (o.E_K, o.F_out_kN, o.F_tail_net_kN) if x is not None]
        if not all(np.isfinite(values)):
            raise InstabilityError("a first-peak observable is not a finite number (batched kernel)",
                                   t_us=o.steps * o.dt_us, where="the tail grain",
                                   hint=f"run this point alone (taperchain run) to locate it: {scene.source}")
    count = max(len(problems), 1)
    wall = (time.perf_counter() - start) / count
    runs = []
    for scene, problem, o in zip(scenes, problems, outcomes):
        cost = Cost(steps=o.steps, dt_us=o.dt_us, kernel_s=timing.kernel_s / count, wall_s=wall,
                    grain_steps=o.steps * problem.chain.grains)
        runs.append(Run(NAME, scene, problem.chain, o.observables, cost, {},
                        {"grains": problem.chain.grains, "lane_steps": timing.lane_steps / count}))
    return runs


def _alone(scene: Scene) -> bool:
    """Points solved one at a time by the single-chain solver: adaptive ones, chains that may be crushed
    (cost.crush_ratio) and chains where a contact beyond the nearest neighbour could close (gaps.py,
    watched by the single-chain kernel only)."""
    if scene.run.stepping == "adaptive":
        return True
    problem = problem_of(scene)
    if not problem.power_law:   # the batched kernel has only the power law so far (issue 22)
        return True
    return problem.watch_gaps or crush_ratio(problem.chain, problem.v0_mm_us, problem.exponent) > CRUSH_SCREEN


def _solve_alone(scene: Scene) -> Run:
    """:func:`solve`; a chain that breaks down gives a Run without observables (empty cells in a sweep table)."""
    try:
        return solve(scene)
    except BreakdownError as exc:
        problem = problem_of(scene)
        cost = Cost(steps=0, dt_us=problem.dt_us, kernel_s=0.0, wall_s=0.0, grain_steps=0)
        return Run(NAME, scene, problem.chain, Observables(KE_in_J=problem.ke_in_J), cost, {},
                   {"grains": problem.chain.grains, "lane_steps": 0.0}, False, (str(exc),))


def batch_key(scene: Scene) -> tuple:
    """Scenes with the same key can share a batch of :func:`solve_many` (same N and compiled kernel)."""
    problem = problem_of(scene)
    if _alone(scene):
        return ("alone", problem.chain.grains)
    return ChainSetup.of(problem).group


def cost_estimate(scene: Scene) -> float:
    """A cheap guess at a scene's work (grain-steps to its first peaks), for ordering batches."""
    problem = problem_of(scene)
    if problem.stepping == "adaptive" or not problem.power_law:
        return estimate_problem(problem).grain_steps
    setup = ChainSetup.of(problem)
    return setup.estimated_steps() * setup.grains


def prepare(scene: Scene) -> None:
    """Compile (or load) the batched kernel a scene needs, e.g. before forking workers."""
    problem = problem_of(scene)
    if problem.stepping == "adaptive":
        build_driver(kernel_spec(problem))
        return
    if not (problem.watch_gaps or not problem.power_law):   # those run through the single-chain kernel (_alone)
        prepare_kernel(ChainSetup.of(problem))
