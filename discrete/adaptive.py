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
from functools import lru_cache

import numba
import numpy as np

from taperchain.errors import BreakdownError, InstabilityError
from taperchain.model.peaks import hermite_extremum, parabola_extremum
from taperchain.model.run import Cost, Observables, Run

from . import kernel as K
from .observables import brackets
from .problem import ChainProblem
from .cost import estimate
from .solver import (NAME, KernelState, crossing_warning, first_peak_warnings, gap_stop, kernel_spec, potential_energy_J,
                     progress_total, recorded_series, restitution_details)
from .survey import (ENERGY_TOLERANCE, RESOLVE_ENERGY, S_BAD, S_CROSS, S_CROSS_AT, S_KE, S_PE, S_SIZE, S_TAU,
                     S_WORST, UNRESOLVED_STEPS, Contacts, survey, survey_verdict)
from .timestep import contact_times_us

log = logging.getLogger(__name__)

#: Chunks per shortest active contact time at ``fraction`` (M = 1/(SAMPLES_PER_CONTACT·fraction) steps).
SAMPLES_PER_CONTACT = 20.0
#: Work per call of the compiled driver (grain-steps); Python shows progress between calls.
BLOCK_GRAIN_STEPS = 20_000_000

# columns of the chunk log and of the event rows
L_T, L_H, L_STEP0, L_STEPS = 0, 1, 2, 3
# which event row: tail kinetic energy, tail-wall overlap, net tail force
E_KE, E_WALL, E_NET = 0, 1, 2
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
    """The compiled chunk loop around the kernel of ``spec``."""
    integrate, _ = K.build_kernel(spec)

    @numba.njit(error_model="numpy")
    def drive(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features,
              masses, reduced, strength, scale, reach, n_exp, power, floor_j, tail_offset,
              ke_in, static_j, lossless, stop_crossing, dt0, top, fraction, per_chunk, max_chunks, state,
              rec_u, rec_v, rec_f, rec_pe, forces, events, chunk_log, event_rows, check):
        """Up to ``max_chunks`` chunks; returns (chunks done, status).

        ``state`` (6,) = [t, level, h of the last chunk (0 before the first), t_end,
        time and contact of the first crossing seen (−1: none)], updated.
        Row c + 1 of the records is the state after chunk c (when it ran to its end).
        ``event_rows`` (3, 4): the chunk-log row of the chunk in which each first peak was seen.
        ``check``: the last survey (survey.py layout).
        """
        t, level, h_prev = state[0], int(state[1]), state[2]
        t_end = state[3]
        significant = RESOLVE_ENERGY * ke_in
        status = RUNNING
        done = 0
        for c in range(max_chunks):
            survey(u, v, masses, reduced, strength, scale, reach, n_exp, power, floor_j, tail_offset, significant,
                   check)
            if h_prev > 0.0:  # judge the state the previous chunk reached (survey_verdict's rules)
                change = (check[S_KE] + check[S_PE] - static_j - ke_in) / ke_in
                if not lossless:
                    change = max(change, 0.0)
                if (check[S_BAD] >= 0.0 or not math.isfinite(change) or abs(change) > ENERGY_TOLERANCE
                        or check[S_WORST] < UNRESOLVED_STEPS * h_prev or (stop_crossing and check[S_CROSS] > 1.0)):
                    status = UNSTABLE
                    break
                if check[S_CROSS] > 1.0 and state[4] < 0.0:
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
            found = (events[K.EV_KE_FOUND], events[K.EV_F_FOUND], events[K.EV_N_FOUND])
            last = integrate(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features, h, m,
                             per_chunk, rec_u, rec_v, rec_f, rec_pe, forces, events, step0)
            chunk_log[c, L_T] = t
            chunk_log[c, L_H] = h
            chunk_log[c, L_STEP0] = step0
            chunk_log[c, L_STEPS] = last - step0
            now = (events[K.EV_KE_FOUND], events[K.EV_F_FOUND], events[K.EV_N_FOUND])
            for e in range(3):
                if now[e] > 0.0 and not found[e] > 0.0:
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

    return drive


def integrate_adaptive(problem: ChainProblem, scene, *, series=(), progress=None, start_wall=None) -> Run:
    """Integrate ``problem`` with the adaptive step; the same Run as solver.integrate."""
    start_wall = time.perf_counter() if start_wall is None else start_wall
    series = tuple(dict.fromkeys(("head_velocity",) + tuple(series))) if series else ()
    chain = problem.chain
    grains = chain.grains
    spec = kernel_spec(problem, series)
    per_chunk = chunk_steps(problem.fraction)
    top = top_level(problem)
    st = KernelState(problem)
    u, v, acc, forces, events, ke_in = st.u, st.v, st.acc, st.forces, st.events, st.ke_in
    kernel_args = (u, v, acc) + st.contacts()
    contacts = Contacts.of(chain, problem.exponent, ke_in, tail_offset_mm=problem.tail_offset_mm)
    drive = build_driver(spec)
    _, accelerations = K.build_kernel(spec)
    accelerations(u, v, acc, *st.contacts(), forces)

    def call(max_chunks, records, chunk_log):
        return drive(*kernel_args, *contacts.args(), ke_in, problem.static_energy_J, not problem.dissipative,
                     problem.stop_crossing, problem.dt_us,
                     top, problem.fraction, per_chunk, max_chunks, state, *records, forces, events, chunk_log,
                     event_rows, check)

    state = np.array([0.0, 0.0, 0.0, problem.duration_us, -1.0, -1.0])
    check = np.zeros(S_SIZE)
    event_rows = np.zeros((3, 4))
    call(0, K.empty_records(spec, grains, 1), np.zeros((1, 4)))  # compile (or fetch) before timing
    first = K.empty_records(spec, grains, 1)
    if spec.record == 1:
        first[1][0, 0] = v[0]
    elif spec.record == 2:
        first[0][0], first[1][0] = u, v
    blocks = [(first, np.zeros((0, 4)))]
    block_chunks = max(1, BLOCK_GRAIN_STEPS // (per_chunk * max(grains, 1)))
    expected_us = estimate(problem).t_us if problem.stop_at_peaks else problem.duration_us
    steps, kernel_s, status = 0, 0.0, RUNNING
    interrupted = budget_hit = False
    failure = None    # raised after the Run up to the stop is made (taperchain run --out keeps it)
    try:
        while status == RUNNING:
            chunks = max(1, min(block_chunks, -(-(problem.max_steps - steps) // per_chunk)))  # the step budget
            records = K.empty_records(spec, grains, chunks + 1)
            chunk_log = np.zeros((chunks, 4))
            start = time.perf_counter()
            done, status = call(chunks, records, chunk_log)
            kernel_s += time.perf_counter() - start
            blocks.append((records, chunk_log[:done].copy()))
            steps += int(chunk_log[:done, L_STEPS].sum())
            if status == UNSTABLE:
                try:
                    _raise(check, state, problem, ke_in)
                except InstabilityError as exc:
                    failure = exc
                break
            if progress is not None:   # in µs of simulated time
                t_now = float(f"{state[0]:.6g}")
                progress(t_now, float(f"{progress_total(t_now, problem.duration_us, expected_us):.6g}"))
            if status == RUNNING and steps >= problem.max_steps:
                budget_hit = True
                break
        if status != UNSTABLE and not events[K.EV_GAP_FOUND] > 0.0:  # the last state too (the driver judges
            survey(u, v, *contacts.args(), RESOLVE_ENERGY * ke_in, check)   # a state before the next chunk)
            try:
                _judge(check, state, problem, ke_in)
            except InstabilityError as exc:
                failure = exc
    except KeyboardInterrupt:
        interrupted = True
        log.warning("interrupted at t = %.6g µs; keeping the %d steps done", state[0], steps)

    t_end = float(state[0])
    chunk_table = np.concatenate([b[1] for b in blocks])
    observables = _observables(events, event_rows, chain, st, problem)
    recorded = _recorded(series, spec, chain, blocks, per_chunk) if series else {}
    h = chunk_table[:, L_H] if len(chunk_table) else np.array([problem.dt_us])
    cost = Cost(steps=steps, dt_us=float(h.min()), kernel_s=kernel_s, wall_s=time.perf_counter() - start_wall,
                grain_steps=steps * grains)
    details = {"grains": grains, "integrator": problem.integrator, "stepping": "adaptive",
               "dt_fixed_us": problem.dt_us, "dt_max_us": float(h.max()), "t_end_us": t_end,
               "chunks": int(len(chunk_table)), "levels_used": int(round(math.log2(h.max() / h.min()))) + 1,
               "ns_per_grain_step": 1e9 * kernel_s / max(steps * grains, 1)}
    if problem.variable:
        details["restitution"] = restitution_details(problem)
    warnings = first_peak_warnings(observables.E_K, grains)
    if events[K.EV_GAP_FOUND] > 0.0:  # a contact beyond the nearest neighbour closed (gaps.py)
        stopped = gap_stop(problem, events, t_us=_event_time(chunk_table, events[K.EV_GAP_STEP]))
        details["stopped"] = stopped
        warnings = [stopped["message"]]
        failure = BreakdownError(stopped["what"], t_us=stopped["t_us"], where=stopped["where"],
                                 hint="the output up to then is kept")
    elif failure is not None:
        details["stopped"] = {"t_us": failure.t_us, "where": failure.where, "reason": failure.what,
                              "message": str(failure)}
    if state[4] >= 0.0:
        warnings.append(crossing_warning(float(state[4]), int(state[5]), grains))
    if budget_hit and observables.E_K is None:
        warnings.append(f"stopped at run.max_steps = {problem.max_steps} steps (t = {t_end:.6g} µs) before the "
                        "first peaks")
    run = Run(NAME, scene, chain, observables, cost, recorded, details, interrupted, tuple(warnings))
    if failure is not None:
        failure.run = run
        raise failure
    return run


def _event_time(chunk_table, step: float) -> float:
    """The time of the kernel's virtual step ``step`` (chunk-log rows: t, h, step0, steps)."""
    for t, h, step0, steps in chunk_table:
        if step0 < step <= step0 + steps:
            return float(t + (step - step0) * h)
    return float(chunk_table[-1, 0]) if len(chunk_table) else 0.0


def _judge(check, state, problem, ke_in) -> None:
    survey_verdict(check, h_us=float(state[2]) or problem.dt_us, t_us=float(state[0]), ke_in_J=ke_in,
                   lossless=not problem.dissipative, grains=problem.chain.grains, radii_mm=problem.chain.radii_mm,
                   stop_crossing=problem.stop_crossing, static_energy_J=problem.static_energy_J)


def _raise(check, state, problem, ke_in) -> None:
    _judge(check, state, problem, ke_in)
    raise AssertionError("the adaptive driver and survey_verdict disagree about instability")  # pragma: no cover


def _observables(events, event_rows, chain, st, problem) -> Observables:
    """First peaks from the kernel's brackets, each refined with the step of the chunk it fell in.

    A chunk-log row (t, h, step0, steps) turns the kernel's virtual step j of that chunk into the
    time t + (j − step0)·h.
    """
    ke_b, wall_b, net_s = brackets(events)
    masses = chain.masses_mg
    e_k = t_peak = f_out = t_f = f_net = t_net = None

    def at(row, steps_after):
        return row[L_T] + (steps_after - row[L_STEP0]) * row[L_H]

    if chain.grains == 1:
        e_k, t_peak = 1.0, 0.0
    elif ke_b is not None:
        row = event_rows[E_KE]
        tau, v_peak = hermite_extremum(ke_b.y0, ke_b.slope0, ke_b.y1, ke_b.slope1, row[L_H])
        t_peak, e_k = at(row, ke_b.step - 1) + tau, 0.5 * masses[-1] * v_peak**2 / st.ke_in
    if wall_b is not None:
        row = event_rows[E_WALL]
        tau, u_peak = hermite_extremum(wall_b.y0, wall_b.slope0, wall_b.y1, wall_b.slope1, row[L_H])
        t_f, f_out = at(row, wall_b.step - 1) + tau, st.k_tail * u_peak ** (problem.exponent - 1.0)
    if net_s is not None:
        row = event_rows[E_NET]
        steps_after, a_max = parabola_extremum(net_s, dt_us=1.0)  # (step − 1 + s) in steps
        t_net, f_net = at(row, steps_after), masses[-1] * a_max
    u, v = st.u, st.v
    energy = 0.5 * float(np.sum(masses * v * v)) + potential_energy_J(chain, u, problem.exponent)
    energy_error = None if problem.dissipative else (energy - st.ke_in) / st.ke_in
    return Observables(KE_in_J=st.ke_in, E_K=e_k, t_peak_us=t_peak, F_out_kN=f_out, t_F_out_us=t_f,
                       F_tail_net_kN=f_net, t_F_tail_net_us=t_net, energy_error=energy_error,
                       energy_final_J=energy)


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
