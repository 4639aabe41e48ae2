"""Explicit central differences with the lumped mass (velocity-Verlet form), in chunks of steps.

    v_{n+½} = v_n + ½Δt a_n,        u_{n+1} = u_n + Δt v_{n+½}
    a_{n+1} = M⁻¹ (f_c(u_{n+1}) − f_int(u_{n+1}) − C v_{n+½})
    v_{n+1} = v_{n+½} + ½Δt a_{n+1}

(the leapfrog / central-difference scheme with velocities also at whole
steps, so that kinetic and potential energy are sampled at the same time).
f_int is an :class:`fem.internal_force.InternalForce`, f_c the contact
(:class:`fem.contact.PenaltyContact`), C the boundary dashpots
(:class:`fem.constraints.Dashpots`, evaluated with the latest velocity
v_{n+½}). Constrained dofs have zero inverse mass.

Exactly as velocity Verlet, the momentum change of a body over a step is
½Δt (F_n + F_{n+1}) of the forces on it, so the contact impulses are
accumulated with the trapezoid rule (:attr:`CentralDifference.impulse`).

Each step: kick + drift (owned dofs) → ``scatter_forward`` of u (ghosts) →
contact (allgather of the patch nodes) → f_int → acceleration and kick. The
caller runs :meth:`CentralDifference.advance` for a chunk of steps and gets
control back to sample, write and report progress; a contact that penetrates
beyond its limit stops the run with :class:`SimulationStopped`.

Arrays: u (n_local·bs,) with ghosts; v, a, f (n_owned·bs,). Units mm, µs, mg, kN, J.
"""
from __future__ import annotations

import time

import numba
import numpy as np

from .contact_kernels import STAT_FORCE, STAT_PENETRATION


class SimulationStopped(RuntimeError):
    """A run stopped early: at t_us, in sphere ``sphere`` (None if not one sphere), because ``reason``.

    ``partial`` holds the :class:`fem.run.FemResult` of what was done until then (set by the runner).
    """

    def __init__(self, reason: str, *, t_us: float, sphere: int | None, detail: str = ""):
        self.reason, self.t_us, self.sphere, self.detail = reason, t_us, sphere, detail
        self.partial = None
        where = "" if sphere is None else f" in sphere {sphere}"
        super().__init__(f"stopped at t = {t_us:.6g} µs{where}: {reason}{': ' + detail if detail else ''}")


@numba.njit(cache=True)
def kick_drift(u, v, a, dt):
    """v += ½Δt a; u[:n_owned·bs] += Δt v."""
    for k in range(len(v)):
        v[k] += 0.5 * dt * a[k]
        u[k] += dt * v[k]


@numba.njit(cache=True)
def accelerate_kick(f, patch_force, own_local, own_canonical, dash_nodes, dash_c, inv_m, v, a, dt, bs):
    """f ← −f_int + f_c − C v (f holds f_int on entry); a = M⁻¹ f; v += ½Δt a. Returns the dashpot power v·Cv."""
    for k in range(len(f)):
        f[k] = -f[k]
    for k in range(len(own_local)):
        for c in range(bs):
            f[bs * own_local[k] + c] += patch_force[own_canonical[k], c]
    power = 0.0
    for k in range(len(dash_nodes)):
        i = dash_nodes[k]
        for r in range(bs):
            s = 0.0
            for c in range(bs):
                s += dash_c[k, r, c] * v[bs * i + c]
            f[bs * i + r] -= s
            power += v[bs * i + r] * s
    for k in range(len(f)):
        a[k] = inv_m[k] * f[k]
        v[k] += 0.5 * dt * a[k]
    return power


class CentralDifference:
    """The explicit integrator. State: ``u_vector`` (a dolfinx la.Vector, ghosts), v, a; time ``t_us``.

    mass_inv : (n_owned·bs,) inverse lumped masses, 0 on constrained dofs.
    internal : InternalForce; contact : PenaltyContact or None; dashpots : Dashpots or None.
    penetration_limit_mm : (n_contacts,) stop when a contact's penetration exceeds it.
    """

    def __init__(self, *, u_vector, v0, mass_inv, internal, contact, dashpots, dt_us: float, bs: int,
                 penetration_limit_mm=None, contact_bodies=()):
        self.u_vector = u_vector
        self.u = u_vector.array
        self.v = np.array(v0, dtype=float)
        self.mass_inv = mass_inv
        self.internal = internal
        self.contact = contact
        self.bs = bs
        self.dt = float(dt_us)
        self.t_us = 0.0
        self.steps = 0
        n = len(self.v)
        self.a = np.zeros(n)
        self.f = np.zeros(n)
        if dashpots is None:
            self.dash_nodes, self.dash_c = np.zeros(0, np.int32), np.zeros((0, bs, bs))
        else:
            self.dash_nodes, self.dash_c = dashpots.nodes, dashpots.matrices
        n_contacts = 0 if contact is None else len(contact.contacts)
        self.limit = np.full(n_contacts, np.inf) if penetration_limit_mm is None else np.asarray(penetration_limit_mm)
        self.contact_bodies = contact_bodies
        self.impulse = np.zeros(n_contacts)  # ∫ F dt per contact, kN·µs (model units)
        self.absorbed_J = 0.0
        self.kernel_s = 0.0
        self._empty_patch = np.zeros((0, bs))
        self._empty_index = np.zeros(0, np.int32)
        self._force_now = np.zeros(n_contacts)
        self._acceleration(0.0)

    def _acceleration(self, dt_half: float) -> float:
        """Forces at the current u → a; then v += dt_half·a (dt_half = ½Δt, or 0 at the start)."""
        self.u_vector.scatter_forward()
        c = self.contact
        if c is not None:
            c.compute(self.u)
            patch, own_local, own_canonical = c.force, c.exchange.own_local, c.exchange.own_canonical
        else:
            patch, own_local, own_canonical = self._empty_patch, self._empty_index, self._empty_index
        self.internal.force(self.u, self.f)
        return accelerate_kick(self.f, patch, own_local, own_canonical, self.dash_nodes, self.dash_c, self.mass_inv,
                               self.v, self.a, 2.0 * dt_half, self.bs)

    @property
    def contact_force(self) -> np.ndarray:
        """(n_contacts,) force transmitted in +z across each contact at the current step (kN, model units)."""
        return self.contact.stats[:, STAT_FORCE] if self.contact is not None else np.zeros(0)

    def advance(self, n_steps: int) -> None:
        """Run ``n_steps`` steps (collective). Raises SimulationStopped on excessive penetration."""
        start = time.perf_counter()
        dt = self.dt
        has_contact = self.contact is not None and len(self.impulse) > 0
        try:
            for _ in range(n_steps):
                if has_contact:
                    before = self.contact.stats[:, STAT_FORCE].copy()
                kick_drift(self.u, self.v, self.a, dt)
                power = self._acceleration(0.5 * dt)
                self.absorbed_J += power * dt
                self.steps += 1
                self.t_us = self.steps * dt
                if has_contact:
                    stats = self.contact.stats
                    self.impulse += 0.5 * dt * (before + stats[:, STAT_FORCE])
                    if np.any(stats[:, STAT_PENETRATION] > self.limit):
                        self._stop_penetration()
        finally:
            self.kernel_s += time.perf_counter() - start

    def _stop_penetration(self):
        stats = self.contact.stats
        k = int(np.argmax(stats[:, STAT_PENETRATION] / self.limit))
        c = self.contact.contacts[k]
        sphere = c.right if c.left < 0 else c.left
        raise SimulationStopped("penetration", t_us=self.t_us, sphere=sphere,
                                detail=f"contact {c.left}–{c.right} penetrates {stats[k, STAT_PENETRATION]:.3g} mm "
                                       f"> limit {self.limit[k]:.3g} mm (raise penalty_factor or refine)")
