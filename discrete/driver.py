"""What a single-chain run does before and after its steps, for the fixed step and the adaptive one alike.

A run of one chain (solver.integrate with ``run.stepping = "fixed"``,
adaptive.integrate_adaptive with ``"adaptive"``) is three parts:

1. :func:`start`: the series asked for, the compiled kernel of the problem
   (:func:`kernel_spec`: only what it calls for), its arrays at rest but for
   the head grain (:class:`KernelState`), the first force evaluation and the
   contacts the stability survey watches (survey.py);
2. the steps, which is where the two differ (a fixed step in chunks, or a
   chunk loop whose step follows the active contacts);
3. :func:`finish`: the final energy and its error (:func:`final_energy`), the
   :class:`~taperchain.model.run.Observables`, why the run stopped early (a
   contact beyond the nearest neighbour, gaps.py, or an instability,
   survey.py) and the :class:`~taperchain.model.run.Run`, raising the error
   with the Run attached so that the output up to then is kept.

Neither stepper imports the other: both import this module (and solver.py,
the registry's entry point, imports both).

Units inside: mm, µs, mg, kN, J.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taperchain.errors import BreakdownError
from taperchain.model import impact
from taperchain.model.peaks import PEAK_THRESHOLD
from taperchain.model.run import Observables, Run, Series, force_columns
from taperchain.model.units import M_S_PER_MM_US

from . import gaps
from . import events as EV
from . import kernel as K
from .events import initial_events
from .problem import ChainProblem
from .continuum import account_energy_J, overlaps_mm, stored_energy_J
from .contact_law import C_PEAK_VC, C_WORK, continuum_history
from .restitution import new_history
from .survey import Contacts, contact_name

NAME = "discrete"
#: A lossless run whose energy error exceeds this is warned about (the step resolves the contacts poorly).
ENERGY_WARNING = 1.0e-4
#: A first peak this close to the detection threshold is not a clear pulse.
CLEAR_PEAK_FACTOR = 10.0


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
        variable=problem.variable,
        law=problem.law,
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
        law = problem.continuum
        if law is None:
            self.k = n_exp * chain.pair_strengths
            self.k_head = n_exp * chain.wall_strength("head")
            self.k_tail = n_exp * chain.wall_strength("tail")
            self.previous = new_history(grains + 1, variable=problem.variable)
        else:   # the continuum-calibrated law's K = (4/3)E*√R* (continuum.py) and its history (contact_law.C_*)
            self.k = law.K[:grains - 1].copy()
            self.k_head, self.k_tail = float(law.K[grains - 1]), float(law.K[grains])
            self.previous = continuum_history(grains + 1)
        self.inv_mass = 1.0 / chain.masses_mg
        self.keep = 1.0 - problem.restitution
        self.features = K.feature_arrays(grains, tail_offset_mm=problem.tail_offset_mm, damping=problem.dashpots,
                                         gaps_mm=gaps.thresholds_mm(chain) if problem.watch_gaps else None,
                                         speed_scales=problem.speed_scales, omega_tables=problem.omega_tables,
                                         continuum=law)
        self.forces = np.zeros(grains + 1)
        self.ke_in = problem.ke_in_J
        self.events = initial_events(grains, self.ke_in, chain.masses_mg[-1])

    def contacts(self) -> tuple:
        """(k, k_head, k_tail, inv_mass, previous, keep, features), in the kernels' argument order."""
        return self.k, self.k_head, self.k_tail, self.inv_mass, self.previous, self.keep, self.features


@dataclass
class RunStart:
    """What :func:`start` made: the series, spec, state, compiled kernel, the first forces' energy and the
    survey's contacts."""

    series: tuple
    spec: K.KernelSpec
    state: KernelState
    integrate: object
    pe0_J: float
    watched: Contacts


def with_head_velocity(series) -> tuple:
    """The series to record: head_velocity first, each once; none when none is asked for."""
    return tuple(dict.fromkeys(("head_velocity",) + tuple(series))) if series else ()


def start(problem: ChainProblem, series=()) -> RunStart:
    """Compile the problem's kernel and evaluate the forces of the state at rest (t = 0)."""
    series = with_head_velocity(series)
    spec = kernel_spec(problem, series)
    st = KernelState(problem)
    integrate, accelerations = K.build_kernel(spec)
    pe0 = accelerations(st.u, st.v, st.acc, *st.contacts(), st.forces)
    watched = Contacts.of(problem.chain, problem.exponent, st.ke_in, tail_offset_mm=problem.tail_offset_mm)
    return RunStart(series, spec, st, integrate, pe0, watched)


#: What a one- or two-body run records for its impact observables (model/impact.py), asked for or not.
IMPACT_SERIES = ("velocities", "contact_forces")
#: Its records hold every step, or every k-th where the run has more than this many steps.
IMPACT_MAX_ROWS = 1_000_000


def impact_every(problem: ChainProblem) -> int:
    """Steps between the records of a one- or two-body run: 1 (the contact time to the step), coarser only
    where the run has more than IMPACT_MAX_ROWS steps (records of at most 7 columns: ≤ 56 MB)."""
    return max(1, -(-problem.steps // IMPACT_MAX_ROWS))


def impact_of(problem: ChainProblem, t_us: np.ndarray, rec_v: np.ndarray, rec_f: np.ndarray) -> dict:
    """The impact observables (:func:`taperchain.model.impact.impact_observables`) of a one- or two-body run
    from its records: velocities (rows, N) and forces in the kernels' layout (pairs, head wall, tail wall), for
    a problem with ``single_impact`` (the caller's to check: under a preload every contact is closed at rest,
    and there is no single impact). Residual indentation where the contact can open beyond zero overlap: a
    continuum-plastic law or a dashpot (Walton–Braun unloads to δ = 0: (1 − ω) times the loading curve)."""
    n = problem.chain.grains
    forces = np.column_stack((rec_f[:, n - 1], rec_f[:, :n - 1], rec_f[:, n]))   # chain order
    contacts = tuple((i - 1, i) for i in range(n + 1))   # head wall, pairs, tail wall
    record = impact.ImpactRecord(t_us=t_us, velocity_mm_us=rec_v[:, :n], contacts=contacts, force_kN=forces)
    plastic = (problem.continuum is not None and problem.continuum.plastic) or problem.damping != "none"
    return impact.impact_observables(record, plastic=plastic)


def potential_energy_J(chain, u: np.ndarray, exponent: float, tail_offset_mm: float = 0.0) -> float:
    """Σ a·δⁿ over the closed contacts of displacement ``u`` (seed eq. 1.3; the tail wall moved in by Δ)."""
    d = np.concatenate((u[:-1] - u[1:], [-u[0], u[-1] + tail_offset_mm if tail_offset_mm else u[-1]]))
    a = np.concatenate((chain.pair_strengths, [chain.wall_strength("head"), chain.wall_strength("tail")]))
    closed = d > 0
    return float(np.sum(a[closed] * d[closed] ** exponent))


def final_energy(problem: ChainProblem, st: KernelState) -> tuple[float, float | None]:
    """(E_final, its relative error against KE_in, None when dissipative) of the state reached.

    Under a preload the impact's energy: what is there beyond the static state. A continuum-calibrated law:
    E_final = KE + the energy its contacts hold (continuum.stored_energy_J); the error is that of the account
    KE + K·H(δ) (elastic) or KE + Σ W, the work done on the contacts (plastic: stored and dissipated,
    contact_law.C_WORK), against KE_in.
    """
    chain = problem.chain
    if problem.continuum is not None:
        kinetic = 0.5 * float(np.sum(chain.masses_mg * st.v * st.v))
        stored = stored_energy_J(problem.continuum, overlaps_mm(st.u), st.previous)
        account = kinetic + account_energy_J(problem.continuum, st.u, st.previous)
        return kinetic + stored, (account - st.ke_in) / st.ke_in
    energy = 0.5 * float(np.sum(chain.masses_mg * st.v * st.v)) + potential_energy_J(chain, st.u, problem.exponent,
                                                                                     problem.tail_offset_mm)
    if problem.preload_kN > 0.0:
        energy -= problem.static_energy_J
    return energy, None if problem.dissipative else (energy - st.ke_in) / st.ke_in


def wall_force(problem: ChainProblem, st: KernelState):
    """F(u) of the tail-wall contact's virgin loading curve for F_out at the refined overlap peak u
    (observables.first_peaks), None for the power law (k_tail·u^(n−1) there). Plastic: at the yield factor of the
    contact's v_c when its first overlap peak was found (contact_law.C_PEAK_VC)."""
    law = problem.continuum
    if law is None or law.laws[-1] is None:
        return None
    tail = law.laws[-1]
    speed = float(st.previous[C_PEAK_VC, -1]) if law.plastic else 0.0
    return lambda u: float(tail.loading(u, speed))


def contact_work_J(problem: ChainProblem, st: KernelState) -> float | None:
    """Σ W of a continuum-plastic chain's contacts (J, stored and dissipated), None otherwise."""
    law = problem.continuum
    return float(np.sum(st.previous[C_WORK])) if law is not None and law.plastic else None


def observables_of(problem: ChainProblem, st: KernelState, peaks: dict) -> Observables:
    """The run's Observables from its refined first ``peaks`` (observables.first_peaks: by name) and its
    final state."""
    energy, energy_error = final_energy(problem, st)
    return Observables(KE_in_J=st.ke_in, **peaks, energy_error=energy_error, energy_final_J=energy)


def finish(problem: ChainProblem, scene, st: KernelState, *, observables: Observables, cost, recorded: dict,
           details: dict, warnings: list, interrupted: bool, failure=None, gap_t_us=None, kept_warnings=()) -> Run:
    """The Run; raised inside the error that stopped it (``failure``, or a contact beyond the nearest
    neighbour that the kernel saw: it replaces ``warnings``, not ``kept_warnings``)."""
    if problem.preload_kN > 0.0:
        details["preload_kN"] = problem.preload_kN
    if problem.variable:
        details["restitution"] = restitution_details(problem)
    if problem.continuum is not None:   # the law, and where the energy went (J)
        details["contact_law"] = problem.contact_law
        work = contact_work_J(problem, st)
        if work is not None:
            stored = stored_energy_J(problem.continuum, overlaps_mm(st.u), st.previous)
            details["contact_work_J"] = work
            details["dissipated_J"] = work - stored
    if st.events[EV.EV_GAP_FOUND] > 0.0:  # the first peaks may not have come: that is not the warning to give
        stopped = gap_stop(problem, st.events, t_us=gap_t_us)
        warnings = [stopped["message"]]
        failure = BreakdownError(stopped["what"], t_us=stopped["t_us"], where=stopped["where"],
                                 hint="the output up to then is kept")
        details["stopped"] = stopped
    elif failure is not None:
        details["stopped"] = {"t_us": failure.t_us, "where": failure.where, "reason": failure.what,
                              "message": str(failure)}
    run = Run(NAME, scene, problem.chain, observables, cost, recorded, details, interrupted,
              tuple(warnings) + tuple(kept_warnings))
    if failure is not None:
        failure.run = run
        raise failure
    return run


def restitution_details(problem: ChainProblem) -> dict:
    """What an ω(v) run read: the law and its two tables' sources (grain–grain, grain–wall)."""
    return {"law": problem.restitution_law, "sphere_sphere": problem.restitution_sources[0],
            "sphere_wall": problem.restitution_sources[1]}


def gap_stop(problem: ChainProblem, events, *, t_us: float | None = None) -> dict:
    """Why and where a run stopped at a contact beyond the nearest neighbour (gaps.py), for ``details``."""
    step, which = int(events[EV.EV_GAP_STEP]), int(events[EV.EV_GAP_WHICH])
    t = step * problem.dt_us if t_us is None else t_us
    n = problem.chain.grains
    if which < n - 2:
        grains = [which + 1, which + 3]
    elif which == n - 2:
        grains = ["head wall", 2]
    else:
        grains = [n - 1, "tail wall"]
    what = gaps.describe(problem.chain, which)
    where = " and ".join(g if isinstance(g, str) else f"grain {g}" for g in grains)
    message = f"stopped at t = {t:.6g} µs (step {step}): {what}; the results up to then are kept"
    return {"t_us": t, "step": step, "contact": grains, "where": where, "what": what,
            "reason": "contact beyond the nearest neighbour", "message": message}


def crossing_warning(t_us: float, contact: int, grains: int) -> str:
    """run.pass_through = "warn": say where the chain stopped meaning anything."""
    return (f"by t = {t_us:.6g} µs the centres of the {contact_name(contact, grains)} had passed each other "
            "(overlap > R_i + R_i+1): the numbers after that mean nothing physical")


def progress_total(done: float, most: float, expected: float) -> float:
    """The total a progress bar shows: the estimate (cost.py) of a run that stops at its first peaks rather
    than its duration cap, stretched once the run outgrows it (never past ``most``)."""
    return min(most, max(expected, 1.25 * done))


def energy_warnings(energy_error) -> list[str]:
    """A lossless run whose energy error exceeds ENERGY_WARNING is not a well-resolved one."""
    if energy_error is not None and abs(energy_error) > ENERGY_WARNING:
        return [f"energy error {energy_error:.2e} exceeds {ENERGY_WARNING:g}: the step resolves the contacts "
                "poorly (lower run.contact_time_fraction)"]
    return []


def first_peak_warnings(e_k, grains: int) -> list[str]:
    """Why E_K may not mean what the seed means by it (empty when it does)."""
    if grains == 1:
        return impact.warnings(grains)
    if e_k is None:
        return ["the tail grain's kinetic energy had no first peak above "
                f"{PEAK_THRESHOLD:g}·KE_in in the simulated time (raise run.duration_us)"]
    if e_k < CLEAR_PEAK_FACTOR * PEAK_THRESHOLD:
        return [f"E_K = {e_k:.3g} is within {CLEAR_PEAK_FACTOR:g}× of the peak-detection threshold "
                f"{PEAK_THRESHOLD:g}: the pulse reaches the tail as noise, with no clear first peak"]
    return []


def budget_warning(t_us: float, max_steps: int) -> str:
    """A run cut by run.max_steps before its first peaks."""
    return f"stopped at run.max_steps = {max_steps} steps (t = {t_us:.6g} µs) before the first peaks"


def recorded_series(wanted, spec, chain, interval, rows, rec_u, rec_v, rec_f, rec_pe, *, static_energy_J=0.0,
                    t_us=None) -> dict:
    """The ``wanted`` recorded arrays as named :class:`Series` in output units (head_velocity first).

    Row r is at ``interval``·r, or at ``t_us[r]`` when given (adaptive runs). Under a preload the
    potential energy is what the impact adds to the static state (PE − PE_static ≥ 0: the static
    state minimises PE between the walls).
    """
    t = interval * np.arange(rows) if t_us is None else np.asarray(t_us, dtype=float)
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
