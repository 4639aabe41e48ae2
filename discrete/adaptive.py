"""Adaptive stepping: the fixed-step kernel, with a step that follows the active contacts.

``run.stepping = "adaptive"``. A strongly tapered chain spans many time
scales: at N = 40, q = 0.3 the tail contact's contact time is ~10⁻⁶ of the
head's, and the fixed step (timestep.py), set for the whole run by the
shortest contact at its highest speed, would need ~10¹¹ steps, although the
tail contacts carry nothing until the pulse reaches them, just before the
first tail peak.

This stepper runs the reference kernel (kernel.py, unchanged: same force law,
integrator, restitution and first-peak detection) in chunks of
M = round(1/(20·fraction)) steps. Before every chunk it surveys the contacts
(survey.py: each active contact's contact time τ_c at its current energy) and
takes the chunk's step

    h = dt₀·2^k,   the largest with  h ≤ fraction·min τ_c,

dt₀ being the fixed step (the finest level: the adaptive run never steps
finer than the fixed one, and its steps are nested in the fixed step's
grid). k falls at once and rises by one level per chunk at most. With
M steps per chunk the survey, the stability check (survey.py) and the
sampling of recorded series happen every 1/40–1/20 of the shortest active
contact time; ``outputs.interval_us`` therefore does not apply (each row's
time is in its ``t_us``).

Velocity Verlet with a step changed between steps is still explicit,
time-symmetric step by step and second order; it is not symplectic across
the changes, which are rare (a level lasts many chunks) and only make the
step finer as the pulse moves into smaller grains. How close it comes to the
fixed step, and at what cost, is measured by ``taperchain bench --hard-cases``
(discrete/hard_cases.py; docs/hard_cases.md). The located restitution switch
assumes equally spaced overlaps; a turn that straddles a level change is
located less accurately (measured in the same study).

The driver loop is compiled (numba) and calls the kernel directly; Python
only sees blocks of chunks (progress, Ctrl-C, growing the records).

Units: mm, µs, mg, kN, J.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from taperchain.errors import InstabilityError
from taperchain.model.run import Cost, Run

from . import events as EV
from . import kernel as K
from .cache_key import cached, variant_key
from .events import FOUND_ROWS
from .observables import first_peaks
from .problem import ChainProblem
from .cost import estimate
from .driver import (RunStart, budget_warning, crossing_warning, finish, first_peak_warnings, observables_of,
                     progress_total, recorded_series, start)
from .survey import RESOLVE_ENERGY, S_CROSS_AT, S_SIZE, S_TAU, V_SOUND, crossed, survey, survey_verdict, verdict
from .timestep import contact_times_us

log = logging.getLogger(__name__)

#: Chunks per shortest active contact time at ``fraction`` (M = 1/(SAMPLES_PER_CONTACT·fraction) steps).
SAMPLES_PER_CONTACT = 20.0
#: Work per call of the compiled driver (grain-steps); Python shows progress between calls.
BLOCK_GRAIN_STEPS = 20_000_000

# columns of the chunk log and of the event rows
L_T, L_H, L_STEP0, L_STEPS = 0, 1, 2, 3
# driver status
RUNNING, PEAKS, END, UNSTABLE = 0, 1, 2, 3


def chunk_steps(fraction: float) -> int:
    """M, the steps of one chunk: 1/(SAMPLES_PER_CONTACT·fraction), at least 1."""
    return max(1, int(round(1.0 / (SAMPLES_PER_CONTACT * fraction))))


def top_level(problem: ChainProblem) -> int:
    """The coarsest level: dt₀·2^k ≤ fraction × the longest contact time at the impact speed (k ≥ 0)."""
    times = contact_times_us(problem.chain, problem.v0_mm_us, problem.exponent)
    if times.size == 0:
        return 0
    return max(0, int(math.floor(math.log2(problem.fraction * float(times.max()) / problem.dt_us))))


@lru_cache(maxsize=32)
def build_driver(spec: K.KernelSpec):
    """The compiled chunk loop around the kernel of ``spec``, kept in numba's on-disk cache (cache_key.py)."""
    integrate, _ = K.build_kernel(spec)
    key = variant_key(spec)   # the cache key: what _INTEGRATE is

    def drive(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features,
              masses, reduced, strength, scale, reach, n_exp, power, floor_j, tail_offset,
              ke_in, static_j, lossless, stop_crossing, dt0, top, fraction, per_chunk, max_chunks, state,
              rec_u, rec_v, rec_f, rec_pe, forces, events, chunk_log, event_rows, check):
        """Up to ``max_chunks`` chunks; returns (chunks done, status).

        ``state`` (6,) = [t, level, h of the last chunk (0 before the first), t_end,
        time and contact of the first crossing seen (−1: none)], updated.
        Row c + 1 of the records is the state after chunk c (when it ran to its end).
        ``event_rows`` (first events, 4): the chunk-log row of the chunk in which each first event
        (events.FOUND_ROWS) was seen.
        ``check``: the last survey (survey.py layout).
        """
        if key < 0:   # never (a compile-time constant): it only makes the cache key
            return 0, RUNNING
        t, level, h_prev = state[0], int(state[1]), state[2]
        found = np.zeros(len(FOUND_ROWS))   # the first events seen before a chunk
        t_end = state[3]
        significant = RESOLVE_ENERGY * ke_in
        status = RUNNING
        done = 0
        for c in range(max_chunks):
            survey(u, v, masses, reduced, strength, scale, reach, n_exp, power, floor_j, tail_offset, significant,
                   check)
            if h_prev > 0.0:  # judge the state the previous chunk reached (survey.verdict, as the fixed step)
                if verdict(check, h_prev, ke_in, lossless, stop_crossing, static_j) != V_SOUND:
                    status = UNSTABLE
                    break
                if crossed(check) and state[4] < 0.0:
                    state[4] = t
                    state[5] = check[S_CROSS_AT]
            tau = check[S_TAU]
            want = top
            if math.isfinite(tau) and fraction * tau < dt0 * 2.0**top:
                want = int(math.floor(math.log2(fraction * tau / dt0))) if fraction * tau > dt0 else 0
            level = min(want, level + 1)
            h = dt0 * 2.0**level
            m = per_chunk
            if t_end - t < m * h:
                m = max(1, int(math.ceil((t_end - t) / h - 1e-9)))
            step0 = (c + 1) * per_chunk - m
            for e in range(len(FOUND_ROWS)):
                found[e] = events[FOUND_ROWS[e]]
            last = _INTEGRATE(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features, h, m,
                             per_chunk, rec_u, rec_v, rec_f, rec_pe, forces, events, step0)
            chunk_log[c, L_T] = t
            chunk_log[c, L_H] = h
            chunk_log[c, L_STEP0] = step0
            chunk_log[c, L_STEPS] = last - step0
            for e in range(len(FOUND_ROWS)):
                if events[FOUND_ROWS[e]] > 0.0 and not found[e] > 0.0:
                    for j in range(4):
                        event_rows[e, j] = chunk_log[c, j]
            t += (last - step0) * h
            h_prev = h
            done = c + 1
            if last < step0 + m:
                status = PEAKS
                break
            if t >= t_end * (1.0 - 1e-12):
                status = END
                break
        state[0] = t
        state[1] = level
        state[2] = h_prev
        return done, status

    return cached(drive, {"error_model": "numpy"}, _INTEGRATE=integrate)


class _Chunks:
    """The compiled driver of one problem and the state it carries between calls: t, level, the last step,
    the first crossing (``state``), the last survey (``check``) and the chunk of each first peak
    (``event_rows``)."""

    def __init__(self, problem: ChainProblem, run: RunStart):
        self.problem, self.run = problem, run
        self.per_chunk = chunk_steps(problem.fraction)
        self.top = top_level(problem)
        self.drive = build_driver(run.spec)
        self.state = np.array([0.0, 0.0, 0.0, problem.duration_us, -1.0, -1.0])
        self.check = np.zeros(S_SIZE)
        self.event_rows = np.zeros((len(FOUND_ROWS), 4))

    def call(self, max_chunks: int, records, chunk_log):
        """Up to ``max_chunks`` chunks of the compiled driver; (chunks done, status)."""
        p, st = self.problem, self.run.state
        return self.drive(st.u, st.v, st.acc, *st.contacts(), *self.run.watched.args(), st.ke_in,
                          p.static_energy_J, not p.dissipative, p.stop_crossing, p.dt_us, self.top, p.fraction,
                          self.per_chunk, max_chunks, self.state, *records, st.forces, st.events, chunk_log,
                          self.event_rows, self.check)

    def judge(self) -> None:
        """survey.survey_verdict of the last survey, worded (the driver's own verdict is survey.verdict)."""
        p = self.problem
        survey_verdict(self.check, h_us=float(self.state[2]) or p.dt_us, t_us=float(self.state[0]),
                       ke_in_J=self.run.state.ke_in, lossless=not p.dissipative, grains=p.chain.grains,
                       radii_mm=p.chain.radii_mm, stop_crossing=p.stop_crossing, static_energy_J=p.static_energy_J)

    def first_block(self):
        """The records' row 0 (the state at t = 0), as a block without chunks."""
        spec, st = self.run.spec, self.run.state
        first = K.empty_records(spec, st.u.shape[0], 1)
        if spec.record == 1:
            first[1][0, 0] = st.v[0]
        elif spec.record == 2:
            first[0][0], first[1][0] = st.u, st.v
        return first, np.zeros((0, 4))


@dataclass
class _Outcome:
    """The blocks of (records, chunk log) run, steps, kernel seconds and how the chunks ended."""

    blocks: list
    steps: int = 0
    kernel_s: float = 0.0
    status: int = RUNNING
    interrupted: bool = False
    budget_hit: bool = False
    failure: InstabilityError | None = None   # raised after the Run up to the stop is made


def _run_chunks(chunks: _Chunks, progress) -> _Outcome:
    """Blocks of chunks until the first peaks, the end, an instability or the step budget; Python sees
    each block (progress, Ctrl-C, new record arrays)."""
    problem, spec, st = chunks.problem, chunks.run.spec, chunks.run.state
    grains = problem.chain.grains
    chunks.call(0, K.empty_records(spec, grains, 1), np.zeros((1, 4)))  # compile (or fetch) before timing
    out = _Outcome([chunks.first_block()])
    block_chunks = max(1, BLOCK_GRAIN_STEPS // (chunks.per_chunk * max(grains, 1)))
    expected_us = estimate(problem).t_us if problem.stop_at_peaks else problem.duration_us
    try:
        while out.status == RUNNING:
            count = max(1, min(block_chunks, -(-(problem.max_steps - out.steps) // chunks.per_chunk)))  # the budget
            records = K.empty_records(spec, grains, count + 1)
            chunk_log = np.zeros((count, 4))
            start_s = time.perf_counter()
            done, out.status = chunks.call(count, records, chunk_log)
            out.kernel_s += time.perf_counter() - start_s
            out.blocks.append((records, chunk_log[:done].copy()))
            out.steps += int(chunk_log[:done, L_STEPS].sum())
            if out.status == UNSTABLE:
                try:
                    chunks.judge()   # the driver's verdict, worded
                except InstabilityError as exc:
                    out.failure = exc
                break
            if progress is not None:   # in µs of simulated time
                t_now = float(f"{chunks.state[0]:.6g}")
                progress(t_now, float(f"{progress_total(t_now, problem.duration_us, expected_us):.6g}"))
            if out.status == RUNNING and out.steps >= problem.max_steps:
                out.budget_hit = True
                break
        if out.status != UNSTABLE and not st.events[EV.EV_GAP_FOUND] > 0.0:  # the last state too (the driver
            survey(st.u, st.v, *chunks.run.watched.args(), RESOLVE_ENERGY * st.ke_in, chunks.check)  # judges a
            try:                                                                  # state before the next chunk)
                chunks.judge()
            except InstabilityError as exc:
                out.failure = exc
    except KeyboardInterrupt:
        out.interrupted = True
        log.warning("interrupted at t = %.6g µs; keeping the %d steps done", chunks.state[0], out.steps)
    return out


def integrate_adaptive(problem: ChainProblem, scene, *, series=(), progress=None, start_wall=None) -> Run:
    """Integrate ``problem`` with the adaptive step; the same Run as solver.integrate."""
    start_wall = time.perf_counter() if start_wall is None else start_wall
    run = start(problem, series)
    chunks = _Chunks(problem, run)
    out = _run_chunks(chunks, progress)
    st, grains, state = run.state, problem.chain.grains, chunks.state
    t_end = float(state[0])
    chunk_table = np.concatenate([b[1] for b in out.blocks])
    chain = problem.chain
    peaks = first_peaks(st.events, grains=grains, tail_mass_mg=chain.masses_mg[-1], ke_in_J=st.ke_in,
                        k_tail=st.k_tail, exponent=problem.exponent, clock=ChunkClock(chunks.event_rows))
    observables = observables_of(problem, st, peaks)
    recorded = _recorded(run.series, run.spec, problem.chain, out.blocks, chunks.per_chunk) if run.series else {}
    h = chunk_table[:, L_H] if len(chunk_table) else np.array([problem.dt_us])
    cost = Cost(steps=out.steps, dt_us=float(h.min()), kernel_s=out.kernel_s,
                wall_s=time.perf_counter() - start_wall, grain_steps=out.steps * grains)
    details = {"grains": grains, "integrator": problem.integrator, "stepping": "adaptive",
               "dt_fixed_us": problem.dt_us, "dt_max_us": float(h.max()), "t_end_us": t_end,
               "chunks": int(len(chunk_table)), "levels_used": int(round(math.log2(h.max() / h.min()))) + 1,
               "ns_per_grain_step": 1e9 * out.kernel_s / max(out.steps * grains, 1)}
    kept = []   # after a gap's stop too
    if state[4] >= 0.0:
        kept.append(crossing_warning(float(state[4]), int(state[5]), grains))
    if out.budget_hit and observables.E_K is None:
        kept.append(budget_warning(t_end, problem.max_steps))
    gap_t = _event_time(chunk_table, st.events[EV.EV_GAP_STEP]) if st.events[EV.EV_GAP_FOUND] > 0.0 else None
    return finish(problem, scene, st, observables=observables, cost=cost, recorded=recorded, details=details,
                  warnings=first_peak_warnings(observables.E_K, grains), interrupted=out.interrupted,
                  failure=out.failure, gap_t_us=gap_t, kept_warnings=kept)


def _event_time(chunk_table, step: float) -> float:
    """The time of the kernel's virtual step ``step`` (chunk-log rows: t, h, step0, steps)."""
    for t, h, step0, steps in chunk_table:
        if step0 < step <= step0 + steps:
            return float(t + (step - step0) * h)
    return float(chunk_table[-1, 0]) if len(chunk_table) else 0.0


class ChunkClock:
    """The adaptive run's clock for observables.first_peaks: a first event's step is that of the chunk it
    fell in; the chunk-log row (t, h, step0, steps) turns the kernel's virtual step j of that chunk into
    the time t + (j − step0)·h."""

    def __init__(self, event_rows):
        self.event_rows = event_rows

    def step_us(self, peak: int) -> float:
        return self.event_rows[peak][L_H]

    def time_us(self, peak: int, steps: float) -> float:
        row = self.event_rows[peak]
        return row[L_T] + (steps - row[L_STEP0]) * row[L_H]


def _recorded(series, spec, chain, blocks, per_chunk) -> dict:
    """The recorded rows with their times: row 0 at t = 0, then the end of every chunk that ran to its end.

    The kernel writes row c + 1 of a block at virtual step (c + 1)·M, i.e. when chunk c ran its
    planned steps (it stops early only at the first peaks).
    """
    parts = [[], [], [], []]
    times = [0.0]
    for records, chunk_log in blocks:
        if not len(chunk_log):  # the initial state
            for part, rec in zip(parts, records):
                part.append(rec[:1])
            continue
        c = np.arange(len(chunk_log))
        full = chunk_log[:, L_STEP0] + chunk_log[:, L_STEPS] == (c + 1) * per_chunk
        rows = c[full] + 1
        for part, rec in zip(parts, records):
            part.append(rec[rows] if rec.shape[0] else rec[:0])
        ends = chunk_log[full]
        times += list(ends[:, L_T] + ends[:, L_STEPS] * ends[:, L_H])
    rec_u, rec_v, rec_f, rec_pe = (np.concatenate(p) for p in parts)
    t = np.array(times)
    return recorded_series(series, spec, chain, None, len(t), rec_u, rec_v, rec_f, rec_pe, t_us=t)
