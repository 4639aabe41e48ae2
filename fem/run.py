"""Solve one :class:`fem.problem.FemProblem`: mesh, mass, K, contact, step, integrate, observe.

    >>> from mpi4py import MPI
    >>> result = run_problem(FemProblem.of(radii_mm=(5.0,), tail_wall="rigid", duration_us=25.0), comm=MPI.COMM_WORLD)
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

import numpy as np

from taperchain.model.options import Eos, WallFar

from .behaviour import BehaviourSpec, internal_force
from .contact_kernels import STAT_BEYOND, STAT_ENERGY, STAT_PENETRATION
from .integrator import CentralDifference, SimulationStopped
from .observables import body_sums, worst_jacobian_ratio
from .problem import FemProblem, ProblemError
from .result import FemResult, account_J, assemble_result, body_energy_J, peaks_known

log = logging.getLogger(__name__)

#: Stop when a cell's Jacobian falls to this fraction of its initial value (inverted or nearly).
MIN_JACOBIAN_RATIO = 0.05
#: Stop when the energy account (kinetic + strain + contact + absorbed + plastic and friction work) has moved
#: by more than this fraction of its initial value: documented runs close it to ≤ 2.6e-3 (docs/fem.md), a penalty
#: that chatters (factor 20) to 1.7e-2; beyond this the state has gone wrong (issue 24's chain gained 3× KE_in
#: in 0.1 µs before its NaN).
ENERGY_STOP = 0.02
#: A run estimated to take longer than this says so on stderr before its first step (as the discrete one does).
LONG_RUN_S = 5.0
#: With ``stop_after_peaks`` the recorded samples are searched for the first peaks this often (µs).
PEAK_CHECK_US = 1.0


class FemModel:
    """Everything one run sets up, in order: mesh, node layout, lumped mass, K (constraints applied),
    dashpots, contact, stable step, the wall-time estimate (:mod:`fem.cost`: ProblemError on max_wall_s
    when above it, before any step or point state), the internal force of the material-point behaviour
    (:class:`fem.behaviour.BehaviourSpec`, :func:`fem.behaviour.internal_force`), the effects the problem asks for (:mod:`fem.effect`), initial velocity (head
    sphere +z), integrator. Used by :func:`run_problem`, the benchmarks and the tests that look inside."""

    def __init__(self, problem: FemProblem, comm, *, probe: bool = False):
        from dolfinx import fem

        from .constraints import absorbing_dashpots, constrained_dofs, fixed_far_dofs
        from .contact import PenaltyContact, hertz_overlaps_mm
        from .cost import estimate_run, probing
        from .effect import effects_of
        from .elastic import assemble_stiffness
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
        if problem.wall_far == WallFar.FIXED:
            fixed = np.union1d(fixed, fixed_far_dofs(fm, layout))
        elif problem.wall_far == WallFar.ABSORBING:
            dashpots = absorbing_dashpots(fm, layout, problem.material)
        self.fixed = fixed
        self.stiffness.zero_dofs(fixed)
        inv = np.repeat(1.0 / self.mass[: layout.n_owned], bs)
        free = np.ones(layout.n_local * bs, dtype=bool)
        free[fixed] = False
        self.free = free
        inv *= free[: layout.n_owned * bs]
        self.contact = PenaltyContact(fm, layout, problem)
        if len(self.contact.contacts) == 0:
            self.contact = None
        speed = None  # the elastic dilatational speed
        if problem.effects.eos == Eos.MIE_GRUNEISEN:
            from .eos import step_wave_speed

            speed = step_wave_speed(problem.material)
        self.node_springs = None  # the couplings' penalty springs on the nodes (fem/effect.py), for the step
        if problem.couplings:
            springs = [s for s in (e.node_springs(self) for e in effects_of(problem)) if s is not None]
            self.node_springs = np.sum(springs, axis=0) if springs else None
        self.step = stable_step(layout, problem.material, self.mass, self.contact, comm, wave_speed=speed,
                                springs=self.node_springs)
        self.dt = choose_step(problem, self.step)
        imap = fm.mesh.topology.index_map(fm.dim)
        #: the step loop's estimate (fem/cost.py; with ``probe``, a probe for a finite-strain run that could be long)
        self.estimate = estimate_run(problem, cells=imap.size_global, dt_us=self.dt, ranks=comm.size,
                                     comm=comm if probe else None, stable_us=self.step.stable_us)
        self.estimated_wall_s = self.estimate.seconds
        if self.estimate.seconds > LONG_RUN_S and comm.rank == 0 and not probing():
            log.warning("the FEM run will take %s", self.estimate.describe(imap.size_global))
        self.behaviour = BehaviourSpec.of(problem)
        self.internal, self.plastic, self.eos = internal_force(self.behaviour, problem, self.stiffness, layout,
                                                               imap.size_local, dt_us=self.dt)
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
        self.n_bodies = problem.spheres + 2
        self.n_cells_owned = imap.size_local
        self.elements = imap.size_global
        self.nodes = layout.V.dofmap.index_map.size_global
        self.dofs = self.nodes * bs
        self.wave_speed = speed
        self.integrator = None
        self.effects = [effect(self) for effect in effects_of(problem)]
        self.integrator = CentralDifference(u_vector=self.u_fn.x, v0=v0, mass_inv=inv, internal=self.internal,
                                            contact=self.contact, dashpots=dashpots, dt_us=self.dt, bs=bs,
                                            penetration_limit_mm=limits, open_hold_us=problem.force_window_us,
                                            forces=[e for e in self.effects if e.adds_force])
        #: a finite-strain run's step follows its deformed cells (fem.follow, fem.timestep.deformed_step) unless fixed
        self.follows_deformation = problem.effects.finite_strain and problem.timestep_us is None

    def deformed_estimate(self):
        """The :class:`fem.timestep.StableStep` estimate on the cells as deformed now (collective)."""
        from .timestep import stable_step

        return stable_step(self.layout, self.problem.material, self.mass, self.contact, self.comm,
                           wave_speed=self.wave_speed, u=self.integrator.u, springs=self.node_springs)

    def set_step(self, dt_us: float, t_us: float) -> None:
        """Step ``dt_us`` from ``t_us`` on, in the integrator and in the point updates' rates."""
        self.dt = dt_us
        self.integrator.set_step(dt_us, t_us)
        for force in {id(f): f for f in (self.internal, self.plastic, self.eos) if f is not None}.values():
            if hasattr(force, "dt"):
                force.dt = float(dt_us)

    def plastic_fields(self) -> list:
        """DG0 Functions of ε̄_p and the von Mises stress (GPa), cell averages; [] without plasticity."""
        if self.plastic is None:
            return []
        from dolfinx import fem

        from .stress_field import has_axial_stress

        W = fem.functionspace(self.fem_mesh.mesh, ("DG", 0))
        self._plastic_fns = [fem.Function(W, name="equivalent_plastic_strain"), fem.Function(W, name="von_mises_GPa")]
        self._axial = has_axial_stress(self.plastic)
        if self._axial:  # fem/stress_field.py: σ along the chain axis
            self._plastic_fns.append(fem.Function(W, name="stress_axial_GPa"))
        if self.plastic.heating is not None:  # comparisons/render/fields.py colours by "temperature…"
            self._plastic_fns.append(fem.Function(W, name="temperature_K"))
        return list(self._plastic_fns)

    def update_plastic_fields(self) -> None:
        if self.plastic is None or not hasattr(self, "_plastic_fns"):
            return
        from .stress_field import axial_stress

        values = self.plastic.cell_fields(self.integrator.u)
        if self._axial:
            values = (*values, axial_stress(self.plastic, self.integrator.u, self.problem.material))
        if self.plastic.heating is not None:
            values = (*values, self.plastic.heating.cell_temperature())
        n = len(values[0])
        for fn, value in zip(self._plastic_fns, values):
            dofs = fn.function_space.dofmap.list[:n, 0]
            fn.x.array[dofs] = value
            fn.x.scatter_forward()


class _Recorder:
    """Samples of the observables (lists of rows; each effect's under its name), collective."""

    def __init__(self, model: FemModel):
        self.model = model
        self.rows: dict = {k: [] for k in ("t_us", "bodies", "force", "impulse", "energy", "penetration", "beyond",
                                           "absorbed")}
        self.rows |= {e.name: [] for e in model.effects}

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
        ratio, cell = worst_jacobian_ratio(layout.coords, it.u, layout.cell_nodes, m.n_cells_owned,
                                           not m.problem.plane_strain)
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
        self.rows["beyond"].append(c.stats[:, STAT_BEYOND].copy() if c is not None else np.zeros(0))
        self.rows["absorbed"].append(m.comm.allreduce(it.absorbed_J, op=MPI.SUM))
        for effect in m.effects:
            self.rows[effect.name].append(effect.sample())
        self._check_energy()

    def _check_energy(self) -> None:
        """SimulationStopped "energy" once the account has moved by more than ENERGY_STOP (the same on every
        rank: the rows are sums over the ranks); the body named is the one whose kinetic + strain energy grew
        the most since the sample before."""
        m = self.model
        first, now = account_J(m, self.rows, 0), account_J(m, self.rows, -1)
        if first > 0.0 and abs(now - first) <= ENERGY_STOP * first:
            return
        gain = body_energy_J(self.rows, -1) - body_energy_J(self.rows, max(len(self.rows["t_us"]) - 2, 0))
        body = int(np.argmax(gain))
        raise SimulationStopped("energy", t_us=m.integrator.t_us, sphere=body if body < m.problem.spheres else None,
                                detail=f"the energy account has moved by {100.0 * (now - first) / first:+.3g} % of its "
                                       f"initial {first:.4g} J (more than {100.0 * ENERGY_STOP:g} %)")


def run_problem(problem: FemProblem, *, comm, progress=None, probe: bool = False) -> FemResult:
    """Run ``problem`` on ``comm`` (collective); ``progress(t_us, duration_us)`` is called between chunks.
    ``probe``: estimate a finite-strain run by a probe first (fem/cost.py; ``taperchain run`` does, so that
    its estimate is honest; a caller of this function gets the first-step estimate unless it asks).

    Ctrl-C returns what was done (``interrupted=True``). A run that goes wrong
    (penetration beyond the limit, inverted element, NaN) raises
    :class:`fem.integrator.SimulationStopped` with ``.partial`` holding the
    FemResult up to then.
    """
    from .output import FieldWriter

    start = time.perf_counter()
    model = FemModel(problem, comm, probe=probe)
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
        writer = FieldWriter(comm, problem.field_dir, [model.u_fn, model.v_fn] + model.plastic_fields())
    interrupted = False
    check_every = max(1, int(round(PEAK_CHECK_US / (every * model.dt))))
    try:
        recorder.sample()
        _write_fields(model, writer, 0.0)
        if model.follows_deformation:
            _run_following_the_deformation(model, recorder, writer, progress, start)
        while not model.follows_deformation and it.steps < total_steps:
            n = min(every - it.steps % every, total_steps - it.steps)
            if field_every is not None:
                n = min(n, field_every - it.steps % field_every)
            it.advance(n)
            if it.steps % every == 0 or it.steps == total_steps:
                recorder.sample()
                if (problem.stop_after_peaks and len(recorder.rows["t_us"]) % check_every == 0
                        and comm.bcast(peaks_known(model, recorder.rows) if comm.rank == 0 else None, root=0)):
                    _write_fields(model, writer, it.t_us)
                    break
            if field_every is not None and it.steps % field_every == 0:
                _write_fields(model, writer, it.t_us)
            if progress is not None:
                progress(it.t_us, problem.duration_us)
    except KeyboardInterrupt:
        interrupted = True
    except SimulationStopped as stop:
        stop.partial = assemble_result(model, recorder.rows, time.perf_counter() - start, True)
        stop.partial.warnings.append(str(stop))
        raise
    except NUMERICAL_FAILURES as exc:  # the last resort: a state no guard caught broke a kernel (never a traceback)
        if isinstance(exc, ProblemError):
            raise
        stop = numerical_failure(model, exc)
        try:
            stop.partial = assemble_result(model, recorder.rows, time.perf_counter() - start, True)
            stop.partial.warnings.append(str(stop))
        except NUMERICAL_FAILURES:
            pass  # nothing that can be kept
        raise stop from None
    finally:
        if writer is not None:
            writer.close()
    return assemble_result(model, recorder.rows, time.perf_counter() - start, interrupted)


#: What a kernel or numpy raises when the state has gone bad somewhere no guard looked (``run_problem``
#: turns it into a SimulationStopped "numerical failure" with the time and the body; ProblemError excepted).
NUMERICAL_FAILURES = (ArithmeticError, ValueError, IndexError, np.linalg.LinAlgError)


def numerical_failure(model, exc: BaseException) -> SimulationStopped:
    """The stop for an unexpected exception ``exc`` during the step loop: at the integrator's time, in the
    first sphere with a non-finite displacement or velocity, else the one with the most distorted cell
    (this rank's view: no collective call, the other ranks may not have failed)."""
    it, layout = model.integrator, model.layout
    bs, owned = layout.bs, layout.n_owned
    u = np.reshape(it.u[: owned * bs], (-1, bs))
    v = np.reshape(it.v, (-1, bs))
    bad = np.flatnonzero(~(np.isfinite(u).all(axis=1) & np.isfinite(v).all(axis=1)))
    if len(bad):
        body, state = int(layout.body[bad[0]]), f"{len(bad)} node(s) with a non-finite displacement or velocity"
    else:
        ratio, cell = worst_jacobian_ratio(layout.coords, it.u, layout.cell_nodes, model.n_cells_owned)
        body = int(layout.body[layout.cell_nodes[cell, 0]]) if cell >= 0 else -1
        state = f"the most distorted cell's volume ratio {ratio:.3g}"
    message = " ".join(str(exc).split()) or "no message"
    return SimulationStopped("numerical failure", t_us=it.t_us, sphere=body if 0 <= body < model.problem.spheres else None,
                             detail=f"{type(exc).__name__} ({message}); {state}")


#: The projected wall time uses the cheapest of the last this many intervals (a falling step raises every
#: interval's cost; one interval slowed by the machine's load then does not stop a run).
PROJECTION_INTERVALS = 3


def projected_wall_s(elapsed_s: float, interval_s: float, interval_us: float, remaining_us: float) -> float:
    """The wall time a run will have taken at its end if the rest costs what an interval of ``interval_us``
    simulated µs took (``interval_s``), s: elapsed + remaining × interval_s / interval_us. A lower bound while
    the step is still falling."""
    return elapsed_s + remaining_us * interval_s / interval_us


def _run_following_the_deformation(model, recorder, writer, progress, start: float) -> None:
    """The step loop of a finite-strain run: sample interval by sample interval, each run with the step
    :func:`fem.timestep.deformed_step` sets from the cells as deformed at its start (the samples stay on
    their grid: each interval is a whole number of equal steps). Fields are written at the first sample
    at or after each field time.

    The wall-time estimate made before the first step uses the first step (:mod:`fem.cost`) and is a
    lower bound here, so ``max_wall_s`` is checked again after every interval: once the run's
    :func:`projected_wall_s` (rank 0's clock, the cheapest of the last :data:`PROJECTION_INTERVALS`
    intervals' cost) is beyond it, the run stops (SimulationStopped "wall time",
    with what it has done)."""
    from .timestep import deformed_step

    problem, it, comm = model.problem, model.integrator, model.comm
    interval = problem.sample_interval_us
    intervals = int(math.ceil(problem.duration_us / interval - 1e-9))
    check_every = max(1, int(round(PEAK_CHECK_US / interval)))
    next_field = problem.field_interval_us
    before = None
    costs = []  # wall time per simulated µs of each interval
    for k in range(intervals):
        t0, t1 = k * interval, min((k + 1) * interval, problem.duration_us)
        now = recorder.rows["follow"][-1][1]  # fem.follow: the stable step of the deformed cells
        dt = deformed_step(problem, now, before, t1 - t0, model.step)
        before = now
        model.set_step(dt, t0)
        first_dt = dt if k == 0 else first_dt
        tick = time.perf_counter()
        it.advance(int(round((t1 - t0) / dt)))
        it.t_us = t1
        recorder.sample()
        clock = time.perf_counter()
        costs.append((clock - tick) / (t1 - t0))
        projected = comm.bcast(projected_wall_s(clock - start, min(costs[-PROJECTION_INTERVALS:]), 1.0,
                                                problem.duration_us - t1) if comm.rank == 0 else None, root=0)
        if k > 0 and projected > problem.max_wall_s:  # (the first interval may still hold compilation)
            raise SimulationStopped("wall time", t_us=t1, sphere=None,
                                    detail=f"the run would take about {projected:.3g} s > run.max_wall_s "
                                           f"{problem.max_wall_s:g} s (the step has fallen from {first_dt:.3g} to "
                                           f"{dt:.3g} µs as the cells thin)")
        if (problem.stop_after_peaks and len(recorder.rows["t_us"]) % check_every == 0
                and comm.bcast(peaks_known(model, recorder.rows) if comm.rank == 0 else None, root=0)):
            _write_fields(model, writer, it.t_us)
            return
        if next_field is not None and it.t_us >= next_field - 1e-9 * interval:
            _write_fields(model, writer, it.t_us)
            while next_field <= it.t_us + 1e-9 * interval:
                next_field += problem.field_interval_us
        if progress is not None:
            progress(it.t_us, problem.duration_us)


def _write_fields(model, writer, t_us):
    if writer is None:
        return
    bs = model.layout.bs
    n = model.layout.n_owned * bs
    model.v_fn.x.array[:n] = model.integrator.v
    model.v_fn.x.scatter_forward()
    model.update_plastic_fields()
    writer.write(t_us)
