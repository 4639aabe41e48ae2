"""The discrete grains of a hybrid chain: rigid spheres on the z axis, velocity Verlet on the FEM's step,
their contacts by the discrete solver's compiled law (discrete/contact_law.py).

Grains j = 0 … M−1 are the chain's grains k … N−1 (0-based; k FEM spheres before them). Their state is
the displacement u_j of each centre from its start (all start just touching, as in discrete/kernel.py)
and the velocity v_j (+z towards the tail). Contacts, in chain order (the columns of
:func:`taperchain.model.run.force_columns` from the first grain on):

* c = 0: the grain's head side. In a hybrid chain the FEM interface (hybrid/interface.py), whose force
  the coupling gives; with no FEM sphere (k = 0) the head wall, δ = −u₀;
* c = 1 … M−1: the pair (j − 1, j), δ = u_{j−1} − u_j;
* c = M: the tail wall, δ = u_{M−1} (its strength 0 where there is none).

Each law is the discrete solver's (``contact_law.contact_of``: F = k·δ^{3/2}, k = n·a, Hertz, lossless;
potential F·δ/n), with the strengths of :class:`taperchain.model.chain.Chain` (a pair's R*, a rigid
wall's half compliance). One step (:func:`kick_drift`, then the forces at the new positions and
:func:`forces_kick`) is velocity Verlet exactly as the discrete kernel's (discrete/kernel.py):

    v ← v + ½Δt·a,   u ← u + Δt·v,   a = F(u)/m,   v ← v + ½Δt·a

so the tail is second order and symplectic on the FEM's central-difference step, and a tail alone
(k = 0) on the discrete solver's step is the discrete run.

Units: mm, µs, mg, kN, J.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from discrete import contact_law as law

#: Hertz: n = 5/2, F = k·δ^{3/2} (the discrete law's cheap exact form, its open-contact floor).
EXPONENT = 2.5
FORM = law.law_form(EXPONENT)
FLOOR = law.open_below(EXPONENT)
_LOSSLESS = law.contact_of(law.POWER_LAW, FORM, False, False, law.NO_DAMPING)


@numba.njit(cache=True, inline="always")
def _hertz(d, k):
    """(F, potential) of a lossless Hertz contact of strength k = n·a at overlap d (contact_law.contact_of)."""
    f, dd, _, loading = _LOSSLESS(d, k, 0.0, 0.0, 1.0, 1.0, EXPONENT - 1.0, FLOOR, 0.0, 0.0)
    return f, loading * dd / EXPONENT


@numba.njit(cache=True)
def kick_drift(u, v, a, dt):
    """v += ½Δt·a; u += Δt·v (the first half of a Verlet step)."""
    for j in range(len(u)):
        v[j] += 0.5 * dt * a[j]
        u[j] += dt * v[j]


@numba.njit(cache=True)
def forces_kick(u, v, a, inv_m, k, head_force, force, dt):
    """Contact forces at u into ``force`` (M + 1, module docstring; contact 0 is ``head_force`` when k[0] = 0,
    the head wall otherwise), a = F/m, v += ½Δt·a. Returns the contacts' potential energy (J), the
    interface's excluded (the coupling keeps it)."""
    n = len(u)
    potential = 0.0
    if k[0] > 0.0:
        f0, w = _hertz(-u[0], k[0])
        force[0] = f0
        potential += w
    else:
        force[0] = head_force
    for c in range(1, n):
        f, w = _hertz(u[c - 1] - u[c], k[c])
        force[c] = f
        potential += w
    force[n] = 0.0
    if k[n] > 0.0:
        f, w = _hertz(u[n - 1], k[n])
        force[n] = f
        potential += w
    for j in range(n):
        a[j] = (force[j] - force[j + 1]) * inv_m[j]
        v[j] += 0.5 * dt * a[j]
    return potential


@numba.njit(cache=True)
def accumulate_impulse(impulse, before, force, dt):
    """impulse += ½Δt·(before + force) per contact (trapezoid, as the FEM's); before ← force."""
    for c in range(len(force)):
        impulse[c] += 0.5 * dt * (before[c] + force[c])
        before[c] = force[c]


@dataclass
class Tail:
    """The state of M discrete grains (module docstring): masses, strengths of the M + 1 contacts (k = n·a,
    kN/mm^{3/2}; k[0] = 0 behind an FEM sphere, k[M] = 0 at a free tail), u, v, a, forces and impulses."""

    radii_mm: np.ndarray
    masses_mg: np.ndarray
    strength: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    impulse: np.ndarray
    before: np.ndarray
    potential_J: float = 0.0
    #: The calibrated law's state (:class:`LawState`), None for Hertz.
    laws: object = None

    @classmethod
    def of(cls, chain, first: int, *, head_wall: bool, law: str = "hertz") -> "Tail":
        """Grains ``first`` … N−1 of ``chain`` (:class:`taperchain.model.chain.Chain`); the head wall's contact
        only with ``head_wall`` (a chain with no FEM sphere); ``law`` the scene's contact.law (hybrid/laws.py)."""
        from .laws import law_arrays

        tail = cls._of(chain, first, head_wall=head_wall)
        arrays = law_arrays(chain, law)
        if arrays is not None:
            tail.laws = LawState(arrays, first, tail.grains)
            if not head_wall:
                tail.laws.exists[0] = False  # the interface: the coupling's
        return tail

    @classmethod
    def _of(cls, chain, first: int, *, head_wall: bool) -> "Tail":
        radii = np.array(chain.radii_mm[first:], dtype=float)
        m = len(radii)
        strength = np.zeros(m + 1)
        strength[1:m] = EXPONENT * chain.pair_strengths[first:]
        if head_wall:
            strength[0] = EXPONENT * chain.wall_strength("head")
        strength[m] = EXPONENT * chain.wall_strength("tail")
        zeros = lambda n: np.zeros(n)  # noqa: E731
        return cls(radii, np.array(chain.masses_mg[first:], dtype=float), strength, zeros(m), zeros(m), zeros(m),
                   zeros(m + 1), zeros(m + 1), zeros(m + 1))

    @property
    def grains(self) -> int:
        return len(self.u)

    @property
    def inv_m(self) -> np.ndarray:
        return 1.0 / self.masses_mg

    @property
    def kinetic_J(self) -> float:
        return float(0.5 * np.sum(self.masses_mg * self.v**2))

    def step_start(self, dt: float) -> None:
        kick_drift(self.u, self.v, self.a, dt)

    def step_finish(self, head_force: float, dt: float) -> None:
        """Forces at the drifted positions (contact 0 = ``head_force`` behind an FEM sphere), the second kick,
        the impulses (none at the first evaluation, Δt = 0)."""
        if self.laws is None:
            self.potential_J = forces_kick(self.u, self.v, self.a, self._inv_m, self.strength, head_force, self.force,
                                           dt)
        else:
            s = self.laws
            first = 0 if s.exists[0] else 1
            self.potential_J = law_forces_kick(self.u, self.v, self.a, self._inv_m, s.exists, head_force, self.force,
                                               dt, first, *s.params, *s.tables, *s.history)
        accumulate_impulse(self.impulse, self.before, self.force, dt)

    def __post_init__(self):
        self._inv_m = 1.0 / self.masses_mg


@numba.njit(cache=True)
def run_steps(u, v, a, inv_m, k, force, impulse, before, dt, steps):
    """``steps`` Verlet steps of a tail with its own head wall (k = 0: no FEM); returns the last potential, J."""
    potential = 0.0
    for _ in range(steps):
        kick_drift(u, v, a, dt)
        potential = forces_kick(u, v, a, inv_m, k, 0.0, force, dt)
        accumulate_impulse(impulse, before, force, dt)
    return potential


# ---- the continuum-calibrated laws (contact.law = "continuum-*": hybrid/laws.py) ----

@numba.njit(cache=True, inline="always")
def law_step(c, d, dt, K, cc, c2, dy0, inv_vy, crow, frow, s0, plastic, curves, factors, inv_du, inv_ds, dprev, dmax,
             fmax, dp, ihmax, mu, vc, work, fprev, commit):
    """Contact c of the calibrated law at overlap d: its force; with ``commit`` its state (δ_max, F_max, δ_p, μ, the
    approach speed v_c since it closed, the trapezoid work ∫F dδ) moves on to d."""
    speed = vc[c]
    if dt > 0.0:
        rate = (d - dprev[c]) / dt
        if d <= dp[c] or d <= 0.0:
            speed = 0.0
        elif rate > speed:
            speed = rate
    dy = dy0[c]
    if plastic:
        dy = law.dynamic_overlap(dy0[c], speed, inv_vy[c], factors, frow[c], s0[c], inv_ds)
    f, a1, a2, a3, a4, a5 = law.continuum_contact(d, K[c], cc[c], c2[c], dy, dmax[c], fmax[c], dp[c], ihmax[c], mu[c],
                                                  curves, crow[c], inv_du, plastic)
    if commit:
        if dt > 0.0:
            work[c] += 0.5 * (f + fprev[c]) * (d - dprev[c])
        vc[c] = speed
        dmax[c], fmax[c], dp[c], ihmax[c], mu[c] = a1, a2, a3, a4, a5
        dprev[c] = d
        fprev[c] = f
    return f


@numba.njit(cache=True)
def law_forces_kick(u, v, a, inv_m, exists, head_force, force, dt, first, K, cc, c2, dy0, inv_vy, crow, frow, s0,
                    plastic, curves, factors, inv_du, inv_ds, dprev, dmax, fmax, dp, ihmax, mu, vc, work, fprev):
    """As :func:`forces_kick` with the calibrated law of hybrid/laws.py, contacts ``first`` … M (first = 1 behind an
    FEM sphere: contact 0 is the interface, ``head_force``, its state kept by the coupling). Returns the work done
    on those contacts so far, Σ∫F dδ (J: stored and dissipated)."""
    n = len(u)
    if first == 1:
        force[0] = head_force
    total = 0.0
    for c in range(first, n + 1):
        if not exists[c]:
            force[c] = 0.0
            continue
        if c == 0:
            d = -u[0]
        elif c == n:
            d = u[n - 1]
        else:
            d = u[c - 1] - u[c]
        force[c] = law_step(c, d, dt, K, cc, c2, dy0, inv_vy, crow, frow, s0, plastic, curves, factors, inv_du,
                            inv_ds, dprev, dmax, fmax, dp, ihmax, mu, vc, work, fprev, True)
        total += work[c]
    for j in range(n):
        a[j] = (force[j] - force[j + 1]) * inv_m[j]
        v[j] += 0.5 * dt * a[j]
    return total


class LawState:
    """The per-contact state of the calibrated laws (M + 1 contacts, the tail's order) and their arrays."""

    def __init__(self, arrays, first: int, m: int):
        sl = slice(first, first + m + 1)
        self.arrays = arrays
        self.exists = np.ascontiguousarray(arrays.exists[sl])
        self.params = tuple(np.ascontiguousarray(getattr(arrays, name)[sl]) for name in
                            ("K", "c", "c2", "dy0", "inv_vy", "crow", "frow", "s0"))
        self.tables = (arrays.plastic, arrays.curves, arrays.factors, arrays.inv_du, arrays.inv_ds)
        zeros = lambda: np.zeros(m + 1)  # noqa: E731
        self.dprev, self.dmax, self.fmax, self.dp, self.ihmax = zeros(), zeros(), zeros(), zeros(), zeros()
        self.mu, self.vc, self.work, self.fprev = np.ones(m + 1), zeros(), zeros(), zeros()

    @property
    def history(self) -> tuple:
        return (self.dprev, self.dmax, self.fmax, self.dp, self.ihmax, self.mu, self.vc, self.work, self.fprev)
