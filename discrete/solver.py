"""The discrete Hertz-chain solver: its entry in the solver registry.

    >>> from taperchain.model.scene import load_scene
    >>> run = solve(load_scene(overrides=["chain.grains=20", "chain.taper=0"]))
    >>> round(run.observables.E_K, 4)
    0.3554

``check(scene)`` and ``solve(scene, *, series, progress) -> Run`` are the
interface every solver offers; ``solve_many(scenes)`` runs many chains at
once through the batched kernel (batch.py), for sweeps. The orchestration is
plain Python: translate the scene (problem.py), compile the kernel the
problem needs (kernel.py), run it in chunks (progress, Ctrl-C safe) and
refine the first-peak observables (observables.py).

Units inside: mm, µs, mg, kN, J; outputs say theirs in their names.
"""
from __future__ import annotations

import logging
import time

import numpy as np

from taperchain.model.peaks import PEAK_THRESHOLD
from taperchain.model.run import Cost, Observables, Run, Series
from taperchain.model.scene import Scene
from taperchain.model.units import M_S_PER_MM_US

from . import gaps
from . import kernel as K
from .batch import ChainSetup, prepare_kernel, solve_problems
from .observables import first_peaks
from .problem import ChainProblem, problem_of
from .restitution import new_history

log = logging.getLogger(__name__)

NAME = "discrete"
#: Steps per kernel call: long runs report progress between chunks.
CHUNK_STEPS = 2_000_000


def check(scene: Scene) -> None:
    """Raise a SceneError if the discrete solver cannot run ``scene``."""
    problem_of(scene)


def potential_energy_J(chain, u: np.ndarray, exponent: float, tail_offset_mm: float = 0.0) -> float:
    """Σ a·δⁿ over the closed contacts of displacement ``u`` (seed eq. 1.3; the tail wall moved in by Δ)."""
    d = np.concatenate((u[:-1] - u[1:], [-u[0], u[-1] + tail_offset_mm if tail_offset_mm else u[-1]]))
    a = np.concatenate((chain.pair_strengths, [chain.wall_strength("head"), chain.wall_strength("tail")]))
    closed = d > 0
    return float(np.sum(a[closed] * d[closed] ** exponent))


def kernel_spec(problem: ChainProblem, series=()) -> K.KernelSpec:
    """The compile-time content of the kernel for a problem (only what it calls for)."""
    wanted = set(series)
    wants_grains = bool(wanted & {"positions", "velocities", "kinetic_energy", "energy"})
    return K.KernelSpec(
        exponent=problem.exponent,
        lossy=problem.lossy,
        switch=problem.switch,
        head_wall=problem.chain.head_wall != "none",
        tail_wall=problem.chain.tail_wall != "none",
        record=(2 if wants_grains else 1) if wanted else 0,
        record_forces="contact_forces" in wanted,
        record_energy="energy" in wanted,
        stop_at_peaks=(not wanted) or problem.stop_at_peaks,
        integrator=problem.integrator,
        preload=problem.preload_kN > 0.0,
        damping=problem.damping,
        watch_gaps=problem.watch_gaps,
    )


class KernelState:
    """The arrays a kernel integrates (kernel.py's arguments), at rest but for the head grain.

    u, v, acc (N,) displacement, velocity, acceleration; k (N−1,) and
    k_head, k_tail the force prefactors n·a; inv_mass (N,); previous (3, N+1)
    the restitution history (restitution.py); keep = 1 − ω; features (3, N+1)
    the preload's tail offset, the dashpots and the gaps (kernel.feature_arrays);
    forces (N+1,); events the first-peak brackets; ke_in the input kinetic energy (J).
    At rest is the static state under a preload (preload.py), else just touching.
    """

    def __init__(self, problem: ChainProblem):
        chain, n_exp = problem.chain, problem.exponent
        grains = chain.grains
        self.u = np.zeros(grains) if problem.u0_mm is None else np.array(problem.u0_mm, dtype=float)
        self.v = np.zeros(grains)
        self.v[0] = problem.v0_mm_us
        self.acc = np.zeros(grains)
        self.k = n_exp * chain.pair_strengths
        self.k_head = n_exp * chain.wall_strength("head")
        self.k_tail = n_exp * chain.wall_strength("tail")
        self.inv_mass = 1.0 / chain.masses_mg
        self.previous = new_history(grains + 1)
        self.keep = 1.0 - problem.restitution
        self.features = K.feature_arrays(grains, tail_offset_mm=problem.tail_offset_mm, damping=problem.dashpots,
                                         gaps_mm=gaps.thresholds_mm(chain) if problem.watch_gaps else None)
        self.forces = np.zeros(grains + 1)
        self.ke_in = problem.ke_in_J
        self.events = np.zeros(K.EV_SIZE)
        self.events[K.EV_THRESHOLD] = PEAK_THRESHOLD * self.ke_in
        if grains == 1:  # the head is the tail: its kinetic energy peaks at t = 0
            self.events[K.EV_KE_FOUND] = 1.0

    def contacts(self) -> tuple:
        """(k, k_head, k_tail, inv_mass, previous, keep, features), in the kernels' argument order."""
        return self.k, self.k_head, self.k_tail, self.inv_mass, self.previous, self.keep, self.features


def solve(scene: Scene, *, series=(), progress=None) -> Run:
    """Integrate the scene's chain; ``series`` names the time series to record (outputs.series)."""
    start_wall = time.perf_counter()
    return integrate(problem_of(scene), scene, series=series, progress=progress, start_wall=start_wall)


def integrate(problem: ChainProblem, scene: Scene, *, series=(), progress=None, start_wall=None) -> Run:
    """Run a translated problem (``scene`` is carried into the Run for the record only)."""
    start_wall = time.perf_counter() if start_wall is None else start_wall
    series = tuple(dict.fromkeys(("head_velocity",) + tuple(series))) if series else ()
    chain, dt, nsteps = problem.chain, problem.dt_us, problem.steps
    spec = kernel_spec(problem, series)
    grains = chain.grains
    rec_every = max(1, int(round(problem.interval_us / dt))) if series else nsteps + 1
    rows = nsteps // rec_every + 1
    rec_u, rec_v, rec_f, rec_pe = K.empty_records(spec, grains, rows)

    st = KernelState(problem)
    u, v, acc, forces, events, ke_in = st.u, st.v, st.acc, st.forces, st.events, st.ke_in
    contacts = st.contacts()

    step_fn, accelerations = K.build_kernel(spec)
    pe0 = accelerations(u, v, acc, *contacts, forces)
    if spec.record:
        if spec.record == 1:
            rec_v[0, 0] = v[0]
        else:
            rec_u[0], rec_v[0] = u, v
    if spec.record_forces:   # row 0: the state at t = 0 (all 0 but under a preload)
        rec_f[0] = forces
    if spec.record_energy:
        rec_pe[0] = pe0

    # compile (or fetch) before timing: zero steps
    step_fn(u, v, acc, *contacts, dt, 0, rec_every, rec_u, rec_v, rec_f, rec_pe, forces, events, 0)
    done = 0
    kernel_s = 0.0
    interrupted = False
    try:
        while done < nsteps:
            chunk = min(CHUNK_STEPS, nsteps - done)
            start = time.perf_counter()
            last = step_fn(u, v, acc, *contacts, dt, chunk, rec_every, rec_u, rec_v, rec_f, rec_pe, forces, events,
                           done)
            kernel_s += time.perf_counter() - start
            stopped = last < done + chunk
            done = last
            if progress is not None:
                progress(done, nsteps)
            if stopped:
                break
    except KeyboardInterrupt:  # keep the finished steps: the caller writes them
        interrupted = True
        log.warning("interrupted at t = %.6g µs; keeping the %d steps done", done * dt, done)

    masses = chain.masses_mg
    e_k, t_peak, f_out, t_f, f_net, t_net = first_peaks(events, grains=grains, tail_mass_mg=masses[-1],
                                                        ke_in_J=ke_in, k_tail=st.k_tail, exponent=problem.exponent,
                                                        dt_us=dt, tail_offset_mm=problem.tail_offset_mm,
                                                        preload_kN=problem.preload_kN)
    energy = 0.5 * float(np.sum(masses * v * v)) + potential_energy_J(chain, u, problem.exponent,
                                                                      problem.tail_offset_mm)
    if problem.preload_kN > 0.0:  # the impact's energy: what is there beyond the static state
        energy -= problem.static_energy_J
    energy_error = None if problem.dissipative else (energy - ke_in) / ke_in
    observables = Observables(KE_in_J=ke_in, E_K=e_k, t_peak_us=t_peak, F_out_kN=f_out, t_F_out_us=t_f,
                              F_tail_net_kN=f_net, t_F_tail_net_us=t_net, energy_error=energy_error,
                              energy_final_J=energy)
    recorded = {}
    if series:
        used = done // rec_every + 1
        recorded = recorded_series(series, spec, chain, dt * rec_every, used, rec_u, rec_v, rec_f, rec_pe,
                                   static_energy_J=problem.static_energy_J)
    cost = Cost(steps=done, dt_us=dt, kernel_s=kernel_s, wall_s=time.perf_counter() - start_wall,
                grain_steps=done * grains)
    details = {"grains": grains, "integrator": problem.integrator,
               "ns_per_grain_step": 1e9 * kernel_s / max(done * grains, 1)}
    warnings = first_peak_warnings(e_k, grains)
    if problem.preload_kN > 0.0:
        details["preload_kN"] = problem.preload_kN
    if events[K.EV_GAP_FOUND] > 0.0:  # the first peaks may not have come: that is not the warning to give
        stopped = gap_stop(problem, events)
        details["stopped"] = stopped
        warnings = [stopped["message"]]
    return Run(NAME, scene, chain, observables, cost, recorded, details, interrupted, tuple(warnings))


def gap_stop(problem: ChainProblem, events) -> dict:
    """Why and where a run stopped at a contact beyond the nearest neighbour (gaps.py), for ``details``."""
    step, which = int(events[K.EV_GAP_STEP]), int(events[K.EV_GAP_WHICH])
    t = step * problem.dt_us
    n = problem.chain.grains
    if which < n - 2:
        grains = [which + 1, which + 3]
    elif which == n - 2:
        grains = ["head wall", 2]
    else:
        grains = [n - 1, "tail wall"]
    message = (f"stopped at t = {t:.6g} µs (step {step}): {gaps.describe(problem.chain, which)}; "
               "the results up to then are kept")
    return {"t_us": t, "step": step, "contact": grains, "reason": "contact beyond the nearest neighbour",
            "message": message}


#: A first peak this close to the detection threshold is not a clear pulse.
CLEAR_PEAK_FACTOR = 10.0


def first_peak_warnings(e_k, grains: int) -> list[str]:
    """Why E_K may not mean what the seed means by it (empty when it does)."""
    if grains == 1:
        return []
    if e_k is None:
        return ["the tail grain's kinetic energy had no first peak above "
                f"{PEAK_THRESHOLD:g}·KE_in in the simulated time (raise run.duration_us)"]
    if e_k < CLEAR_PEAK_FACTOR * PEAK_THRESHOLD:
        return [f"E_K = {e_k:.3g} is within {CLEAR_PEAK_FACTOR:g}× of the peak-detection threshold "
                f"{PEAK_THRESHOLD:g}: the pulse reaches the tail as noise, with no clear first peak"]
    return []


def force_columns(grains: int) -> tuple[str, ...]:
    """Contact-force column names in chain order: head wall, pairs, tail wall."""
    return (("F_headwall_1_kN",) + tuple(f"F_{i + 1}_{i + 2}_kN" for i in range(grains - 1))
            + (f"F_{grains}_tailwall_kN",))


def recorded_series(wanted, spec, chain, interval, rows, rec_u, rec_v, rec_f, rec_pe, *, static_energy_J=0.0) -> dict:
    """The ``wanted`` recorded arrays as named :class:`Series` in output units (head_velocity first).

    Under a preload the potential energy is what the impact adds to the static
    state (PE − PE_static ≥ 0: the static state minimises PE between the walls).
    """
    t = interval * np.arange(rows)
    v = rec_v[:rows]
    n = chain.grains
    labels = [str(i + 1) for i in range(n)]
    out = {"head_velocity": Series("head_velocity", t, ("v_m_s",), M_S_PER_MM_US * v[:, 0])}
    if "positions" in wanted:
        out["positions"] = Series("positions", t, tuple(f"z_{i}_mm" for i in labels),
                                  chain.centres_mm[None, :] + rec_u[:rows])
    if "velocities" in wanted:
        out["velocities"] = Series("velocities", t, tuple(f"v_{i}_m_s" for i in labels), M_S_PER_MM_US * v)
    if "kinetic_energy" in wanted:
        out["kinetic_energy"] = Series("kinetic_energy", t, tuple(f"ke_{i}_J" for i in labels),
                                       0.5 * chain.masses_mg[None, :] * v * v)
    if spec.record_forces:
        f = rec_f[:rows]   # kernel layout: pairs, head wall, tail wall
        chain_order = np.column_stack((f[:, n - 1], f[:, :n - 1], f[:, n]))
        out["contact_forces"] = Series("contact_forces", t, force_columns(n), chain_order)
    if spec.record_energy:
        ke = 0.5 * np.sum(chain.masses_mg[None, :] * v * v, axis=1)
        pe = rec_pe[:rows] - static_energy_J if static_energy_J else rec_pe[:rows]
        out["energy"] = Series("energy", t, ("KE_J", "PE_J", "E_J"), np.column_stack((ke, pe, ke + pe)))
    return out


def solve_many(scenes) -> list[Run]:
    """First-peak observables of many scenes through the batched kernel (batch.py), in the order given.

    Each Run's cost carries its share of the batch's kernel time; ``details["lane_steps"]``
    its share of the lane-rows the kernel swept.
    """
    start = time.perf_counter()
    problems = [problem_of(s) for s in scenes]
    # a chain where a contact beyond the nearest neighbour could close runs through the single-chain
    # kernel, which watches for it (gaps.py); the others share the batch
    single = {i: integrate(p, scenes[i]) for i, p in enumerate(problems) if p.watch_gaps}
    batched = [i for i in range(len(problems)) if i not in single]
    outcomes, timing = solve_problems([problems[i] for i in batched])
    count = max(len(batched), 1)
    wall = (time.perf_counter() - start) / max(len(problems), 1)
    runs = [None] * len(problems)
    for i, run in single.items():
        runs[i] = run
    for i, o in zip(batched, outcomes):
        scene, problem = scenes[i], problems[i]
        obs = Observables(KE_in_J=o.KE_in_J, E_K=o.E_K, t_peak_us=o.t_peak_us, F_out_kN=o.F_out_kN,
                          t_F_out_us=o.t_F_out_us, F_tail_net_kN=o.F_tail_net_kN,
                          t_F_tail_net_us=o.t_F_tail_net_us)
        cost = Cost(steps=o.steps, dt_us=o.dt_us, kernel_s=timing.kernel_s / count, wall_s=wall,
                    grain_steps=o.steps * problem.chain.grains)
        runs[i] = Run(NAME, scene, problem.chain, obs, cost, {},
                      {"grains": problem.chain.grains, "lane_steps": timing.lane_steps / count})
    return runs


def batch_key(scene: Scene) -> tuple:
    """Scenes with the same key can share a batch of :func:`solve_many` (same N and compiled kernel)."""
    problem = problem_of(scene)
    key = ChainSetup.of(problem).group
    return key + ("single-chain",) if problem.watch_gaps else key


def cost_estimate(scene: Scene) -> float:
    """A cheap guess at a scene's work (grain-steps to its first peaks), for ordering batches."""
    setup = ChainSetup.of(problem_of(scene))
    return setup.estimated_steps() * setup.grains


def prepare(scene: Scene) -> None:
    """Compile (or load) the batched kernel a scene needs, e.g. before forking workers."""
    problem = problem_of(scene)
    if not problem.watch_gaps:   # those run through the single-chain kernel (solve_many)
        prepare_kernel(ChainSetup.of(problem))
