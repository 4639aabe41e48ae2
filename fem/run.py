"""Solve one :class:`fem.problem.FemProblem`: mesh, mass, K, contact, step, integrate, observe.

    >>> from mpi4py import MPI
    >>> result = run_problem(FemProblem(radii_mm=(5.0,), tail_wall="rigid", duration_us=25.0), comm=MPI.COMM_WORLD)
    >>> result.contact_time_us(0)      # doctest: +SKIP  (≈ Hertz 16.8 µs, a few % shorter)

Plain-Python orchestration of the modules of :mod:`fem`; the step loop runs in
chunks up to each sample time (progress, fields, Ctrl-C keeps what is done).
Every number in :class:`FemResult` is a full-sphere one (3-D half/quarter
models are scaled by 1/model fraction) in the units its name says.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .contact_kernels import STAT_ENERGY, STAT_PENETRATION
from .integrator import CentralDifference, SimulationStopped
from .observables import PEAK_THRESHOLD, body_sums, energy_error, first_peak, smoothed_rate, worst_jacobian_ratio
from .problem import FemProblem

log = logging.getLogger(__name__)

#: Stop when a cell's Jacobian falls to this fraction of its initial value (inverted or nearly).
MIN_JACOBIAN_RATIO = 0.05


@dataclass
class FemResult:
    """What one FEM run produced (plain arrays and numbers; full-sphere values).

    Series (n_samples rows): t_us; head_v_m_s; sphere_v_m_s, sphere_ke_J (total),
    sphere_ke_trans_J, sphere_strain_J, sphere_vibration_J (n, N); contact_force_kN
    (penalty sum at the sample step), contact_force_smooth_kN (impulse rate over
    force_window_us), contact_impulse_kN_us, penetration_mm (n, n_contacts);
    kinetic_J, strain_J, contact_J, absorbed_J, total_J, momentum_mg_mm_us (n,).
    contacts : (n_contacts,) (left, right, kind) of the resolved contacts.
    Scalars: E_K, t_peak_us (first peak of the tail's translational KE / KE_in),
    F_out_kN, t_F_out_us (first peak of the smoothed tail-wall force), KE_in_J (the head sphere's
    initial kinetic energy with the mesh's masses), first_contact_us ((closed, opened) per contact),
    energy_error, momentum_error (free ends only), steps, dt_us, stable_dt_us,
    elements, dofs, kernel_s (time in the step loop), wall_s (whole run).
    """

    problem: FemProblem
    series: dict = field(default_factory=dict)
    contacts: tuple = ()
    first_contact_us: tuple = ()
    E_K: float | None = None
    t_peak_us: float | None = None
    F_out_kN: float | None = None
    t_F_out_us: float | None = None
    KE_in_J: float = 0.0
    energy_error: float | None = None
    momentum_error: float | None = None
    steps: int = 0
    dt_us: float = 0.0
    stable_dt_us: float = 0.0
    elements: int = 0
    dofs: int = 0
    nodes: int = 0
    kernel_s: float = 0.0
    wall_s: float = 0.0
    max_penetration_fraction: float | None = None
    interrupted: bool = False
    warnings: list = field(default_factory=list)

    @property
    def t_us(self) -> np.ndarray:
        return self.series.get("t_us", np.zeros(0))

    @property
    def head_v_m_s(self) -> np.ndarray:
        return self.series.get("head_v_m_s", np.zeros(0))

    def contact_index(self, left: int, right: int) -> int:
        return [c[:2] for c in self.contacts].index((left, right))

    def contact_time_us(self, k: int) -> float | None:
        """Duration of contact k's first closure: from the step it closed to the step it opened (±Δt);
        an opening counts once it has lasted force_window_us (single nodes flickering do not end it)."""
        on, off = self.first_contact_us[k]
        return None if math.isnan(off) else float(off - on)

    def peak_force_kN(self, k: int) -> float:
        """Largest smoothed force of contact k."""
        return float(np.max(self.series["contact_force_smooth_kN"][:, k]))

    def summary(self) -> dict:
        keys = ("E_K", "t_peak_us", "F_out_kN", "t_F_out_us", "KE_in_J", "energy_error", "momentum_error", "steps",
                "dt_us", "stable_dt_us", "elements", "dofs", "nodes", "kernel_s", "wall_s", "max_penetration_fraction",
                "interrupted")
        return {k: getattr(self, k) for k in keys} | {"warnings": list(self.warnings)}


def contact_duration(t_us: np.ndarray, force: np.ndarray, *, fraction: float = 1e-3) -> float | None:
    """Time the first pulse of ``force`` spends above ``fraction`` of its peak (linear at the crossings)."""
    force = np.asarray(force)
    if len(force) < 3 or force.max() <= 0:
        return None
    level = fraction * force.max()
    on = np.flatnonzero(force > level)
    start = on[0]
    after = np.flatnonzero(force[start:] <= level)
    if len(after) == 0:
        return None
    end = start + after[0]

    def cross(i0, i1):
        f0, f1 = force[i0] - level, force[i1] - level
        return t_us[i0] + (t_us[i1] - t_us[i0]) * f0 / (f0 - f1)

    t0 = cross(start - 1, start) if start > 0 else t_us[0]
    return float(cross(end - 1, end) - t0)


class FemModel:
    """Everything one run sets up, in order: mesh, node layout, lumped mass, K (constraints applied),
    dashpots, contact, stable step, initial velocity (head sphere +z), integrator. Used by
    :func:`run_problem`, the benchmarks and the tests that look inside (stable step, parallel parts)."""

    def __init__(self, problem: FemProblem, comm):
        from dolfinx import fem

        from .constraints import absorbing_dashpots, constrained_dofs, fixed_far_dofs
        from .contact import PenaltyContact, hertz_overlaps_mm
        from .elastic import ElasticForce, assemble_stiffness
        from .layout import node_layout
        from .mass import lumped_mass
        from .mesh import fem_mesh
        from .timestep import choose_step, stable_step

        self.problem, self.comm = problem, comm
        self.fem_mesh = fm = fem_mesh(problem, comm)
        self.layout = layout = node_layout(fm, problem.spheres)
        bs = layout.bs
        self.mass = lumped_mass(layout.V, problem.material.density_mg_mm3, axisymmetric=fm.axisymmetric)
        self.stiffness = assemble_stiffness(layout.V, problem.material, axisymmetric=fm.axisymmetric)
        fixed = constrained_dofs(fm, layout)
        dashpots = None
        if problem.wall_far == "fixed":
            fixed = np.union1d(fixed, fixed_far_dofs(fm, layout))
        elif problem.wall_far == "absorbing":
            dashpots = absorbing_dashpots(fm, layout, problem.material)
        self.fixed = fixed
        self.stiffness.zero_dofs(fixed)
        inv = np.repeat(1.0 / self.mass[: layout.n_owned], bs)
        free = np.ones(layout.n_local * bs, dtype=bool)
        free[fixed] = False
        self.free = free
        inv *= free[: layout.n_owned * bs]
        self.internal = ElasticForce(self.stiffness, layout.V)
        self.contact = PenaltyContact(fm, layout, problem)
        if len(self.contact.contacts) == 0:
            self.contact = None
        self.step = stable_step(layout, problem.material, self.mass, self.contact, comm)
        self.dt = choose_step(problem, self.step)
        self.u_fn = fem.Function(layout.V, name="displacement_mm")
        self.v_fn = fem.Function(layout.V, name="velocity_mm_us")
        v0 = np.zeros(layout.n_owned * bs)
        head = np.flatnonzero(layout.body[: layout.n_owned] == 0)
        v0[bs * head + bs - 1] = problem.velocity_mm_us
        limits = None
        if self.contact is not None:
            sites = [fm.contacts[c.site] for c in self.contact.contacts]
            limits = problem.max_penetration_fraction * np.array(hertz_overlaps_mm(problem, sites))
            self.hertz_overlap_mm = np.array(hertz_overlaps_mm(problem, sites))
        self.integrator = CentralDifference(u_vector=self.u_fn.x, v0=v0, mass_inv=inv, internal=self.internal,
                                            contact=self.contact, dashpots=dashpots, dt_us=self.dt, bs=bs,
                                            penetration_limit_mm=limits, open_hold_us=problem.force_window_us)
        self.n_bodies = problem.spheres + 2
        imap = fm.mesh.topology.index_map(fm.dim)
        self.n_cells_owned = imap.size_local
        self.elements = imap.size_global
        self.nodes = layout.V.dofmap.index_map.size_global
        self.dofs = self.nodes * bs


class _Recorder:
    """Samples of the observables (lists of rows), collective."""

    def __init__(self, model: FemModel):
        self.model = model
        self.rows: dict = {k: [] for k in ("t_us", "bodies", "force", "impulse", "energy", "penetration", "absorbed")}

    def sample(self) -> None:
        m = self.model
        it, layout = m.integrator, m.layout
        from mpi4py import MPI

        strain = m.internal.energy(it.u)
        local = body_sums(m.mass, it.v, layout.body, strain, m.n_bodies, layout.bs)
        bodies = m.comm.allreduce(local, op=MPI.SUM)
        if not np.all(np.isfinite(bodies)):
            bad = np.flatnonzero(~np.all(np.isfinite(bodies), axis=1))
            raise SimulationStopped("NaN", t_us=it.t_us, sphere=int(bad[0]) if bad[0] < m.problem.spheres else None,
                                    detail="non-finite velocity or strain energy")
        ratio, cell = worst_jacobian_ratio(layout.coords, it.u, layout.cell_nodes, m.n_cells_owned)
        body = int(layout.body[layout.cell_nodes[cell, 0]]) if cell >= 0 else -1
        worst = m.comm.allreduce((ratio, m.comm.rank, body), op=MPI.MIN)
        if worst[0] < MIN_JACOBIAN_RATIO:
            sphere = worst[2] if 0 <= worst[2] < m.problem.spheres else None
            raise SimulationStopped("inverted element", t_us=it.t_us, sphere=sphere,
                                    detail=f"det J fell to {worst[0]:.3g} of its initial value")
        c = m.contact
        self.rows["t_us"].append(it.t_us)
        self.rows["bodies"].append(bodies)
        self.rows["force"].append(it.contact_force.copy())
        self.rows["impulse"].append(it.impulse.copy())
        self.rows["energy"].append(c.stats[:, STAT_ENERGY].sum() if c is not None else 0.0)
        self.rows["penetration"].append(c.stats[:, STAT_PENETRATION].copy() if c is not None else np.zeros(0))
        self.rows["absorbed"].append(m.comm.allreduce(it.absorbed_J, op=MPI.SUM))


def _assemble_result(model: FemModel, recorder: _Recorder, wall_s: float, interrupted: bool) -> FemResult:
    p = model.problem
    frac = p.model_fraction
    n = p.spheres
    rows = recorder.rows
    t = np.array(rows["t_us"])
    bodies = np.array(rows["bodies"]).reshape(len(t), model.n_bodies, 4) / frac
    n_contacts = 0 if model.contact is None else len(model.contact.contacts)
    force = np.array(rows["force"]).reshape(len(t), n_contacts) / frac
    impulse = np.array(rows["impulse"]).reshape(len(t), n_contacts) / frac
    mass, momentum, ke, strain = (bodies[:, :, k] for k in range(4))
    with np.errstate(invalid="ignore", divide="ignore"):
        velocity = np.where(mass > 0, momentum / mass, 0.0)
        ke_trans = np.where(mass > 0, 0.5 * momentum**2 / mass, 0.0)
    contact_J = np.array(rows["energy"]) / frac
    absorbed = np.array(rows["absorbed"]) / frac
    total = ke.sum(axis=1) + strain.sum(axis=1) + contact_J + absorbed
    series = {
        "t_us": t,
        "head_v_m_s": 1000.0 * velocity[:, 0],
        "sphere_v_m_s": 1000.0 * velocity[:, :n],
        "sphere_ke_J": ke[:, :n],
        "sphere_ke_trans_J": ke_trans[:, :n],
        "sphere_strain_J": strain[:, :n],
        "sphere_vibration_J": ke[:, :n] - ke_trans[:, :n] + strain[:, :n],
        "wall_ke_J": ke[:, n:],
        "wall_strain_J": strain[:, n:],
        "contact_force_kN": force,
        "contact_impulse_kN_us": impulse,
        "contact_force_smooth_kN": smoothed_rate(t, impulse, p.force_window_us),
        "penetration_mm": np.array(rows["penetration"]).reshape(len(t), n_contacts),
        "kinetic_J": ke.sum(axis=1),
        "strain_J": strain.sum(axis=1),
        "contact_J": contact_J,
        "absorbed_J": absorbed,
        "total_J": total,
        "momentum_mg_mm_us": momentum.sum(axis=1),
    }
    contacts = tuple((c.left, c.right, c.kind) for c in model.contact.contacts) if model.contact is not None else ()
    it = model.integrator
    first = tuple(zip(it.first_on_us.tolist(), it.first_off_us.tolist()))
    ke_in = float(ke[0, 0]) if len(t) else p.ke_in_J
    result = FemResult(p, series, contacts, first, KE_in_J=ke_in, steps=model.integrator.steps, dt_us=model.dt,
                       stable_dt_us=model.step.stable_us, elements=model.elements, dofs=model.dofs, nodes=model.nodes,
                       kernel_s=model.integrator.kernel_s, wall_s=wall_s, interrupted=interrupted)
    if len(t) == 0:
        return result
    result.energy_error = energy_error(total, total[0])
    if p.head_wall == "none" and p.tail_wall == "none":
        p0 = momentum[0, 0]
        result.momentum_error = float(np.max(np.abs(series["momentum_mg_mm_us"] - p0)) / p0)
    if n_contacts:
        result.max_penetration_fraction = float(np.max(series["penetration_mm"] / model.hertz_overlap_mm[None, :]))
    tail_ke = ke_trans[:, n - 1]
    if n == 1:
        result.E_K, result.t_peak_us = 1.0, 0.0
    else:
        t_peak, value, plateau = first_peak(t, tail_ke, threshold=PEAK_THRESHOLD * ke_in)
        if value is not None:
            result.E_K, result.t_peak_us = value / ke_in, t_peak
            if plateau:
                result.warnings.append("the tail sphere's kinetic energy had not fallen after its peak by the end of the "
                                       "run (a free tail sphere flying off: E_K is its plateau)")
        else:
            result.warnings.append("no first peak of the tail sphere's kinetic energy in the simulated time")
    if p.tail_wall != "none" and n_contacts:
        k = result.contact_index(n - 1, n)
        f_s = series["contact_force_smooth_kN"][:, k]
        t_f, f_peak, plateau = first_peak(t, f_s, threshold=PEAK_THRESHOLD * max(f_s.max(), 1e-300))
        if f_peak is not None and not plateau:
            result.F_out_kN, result.t_F_out_us = f_peak, t_f
        else:
            result.warnings.append("no first peak of the tail-wall force in the simulated time")
    return result


def run_problem(problem: FemProblem, *, comm, progress=None) -> FemResult:
    """Run ``problem`` on ``comm`` (collective); ``progress(t_us, duration_us)`` is called between chunks.

    Ctrl-C returns what was done (``interrupted=True``). A run that goes wrong
    (penetration beyond the limit, inverted element, NaN) raises
    :class:`fem.integrator.SimulationStopped` with ``.partial`` holding the
    FemResult up to then.
    """
    from .output import FieldWriter

    start = time.perf_counter()
    model = FemModel(problem, comm)
    log.info("fem: %d cells, %d dofs, dt = %.4g µs (stable %.4g)", model.elements, model.dofs, model.dt,
             model.step.stable_us)
    it = model.integrator
    recorder = _Recorder(model)
    every = max(1, int(round(problem.sample_interval_us / model.dt)))
    total_steps = int(math.ceil(problem.duration_us / model.dt - 1e-9))
    field_every = None
    writer = None
    if problem.field_interval_us is not None:
        field_every = max(1, int(round(problem.field_interval_us / model.dt)))
        writer = FieldWriter(comm, problem.field_dir, [model.u_fn, model.v_fn])
    interrupted = False
    try:
        recorder.sample()
        _write_fields(model, writer, 0.0)
        while it.steps < total_steps:
            n = min(every - it.steps % every, total_steps - it.steps)
            if field_every is not None:
                n = min(n, field_every - it.steps % field_every)
            it.advance(n)
            if it.steps % every == 0 or it.steps == total_steps:
                recorder.sample()
            if field_every is not None and it.steps % field_every == 0:
                _write_fields(model, writer, it.t_us)
            if progress is not None:
                progress(it.t_us, problem.duration_us)
    except KeyboardInterrupt:
        interrupted = True
    except SimulationStopped as stop:
        stop.partial = _assemble_result(model, recorder, time.perf_counter() - start, True)
        stop.partial.warnings.append(str(stop))
        raise
    finally:
        if writer is not None:
            writer.close()
    return _assemble_result(model, recorder, time.perf_counter() - start, interrupted)


def _write_fields(model, writer, t_us):
    if writer is None:
        return
    bs = model.layout.bs
    n = model.layout.n_owned * bs
    model.v_fn.x.array[:n] = model.integrator.v
    model.v_fn.x.scatter_forward()
    writer.write(t_us)
