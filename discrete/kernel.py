"""The single-chain integrator, compiled for exactly the effects a scene uses.

Equations of motion (seed eq. 1.6, generalised to a·δⁿ and walls, §1.3.4):

    m_i z̈_i = F(δ_{i−1,i}) − F(δ_{i,i+1}),   δ_{i,i+1} = u_i − u_{i+1},
    δ_head = −u_0,   δ_tail = u_{N−1} (+ Δ under a preload),

with u the displacement from the just-touching start (the seed's relative
coordinates), positive towards the tail. Integrated by velocity Verlet
(seed §1.3.5) or its 4th-order symplectic (Yoshida/Forest–Ruth) composition.

:func:`build_kernel` returns a numba function specialised on a
:class:`KernelSpec`: the force law for n (no ``pow`` for n = 5/2), the
unloading branch only when ω > 0, a wall term only where a wall exists, and
the recording of only the series asked for. Everything else is dead code that
is never compiled. Three features are compiled in only for the scenes that
need them (docs/discrete_features.md):

- ``preload``: the tail wall has moved Δ towards the head (preload.py), its
  overlap is u_{N−1} + Δ;
- ``damping``: the dashpot of contact_law.py; the overlap rate of each
  contact is taken from the velocities predicted at the force evaluation,
  v + (s/2)·a_old, second order for a smooth force (LAMMPS takes the
  half-step velocity v: first order); the dashpots' own kinks at first touch
  set the measured orders (1.5 and 1, docs/discrete_features.md);
- ``watch_gaps``: after every step, whether a grain overlaps the grain (or
  wall) two places away — the one between squeezed to nothing — which the
  nearest-neighbour model cannot describe: the kernel stops there and says
  where (gaps.py). It is compiled in only when an energy bound does not rule
  it out.

While it runs, the kernel watches the tail grain for the first-peak
observables (seed §2.3.2): the first maximum of its kinetic energy (the power
m·v·a changes sign from + to −), the first maximum before it of the net
force m·a pushing it towards the tail (the seed's own F_out, "the first
minimum felt by the last grain" in the seed's sign convention, where a force
into the wall is negative) and then the first maximum of its overlap with the
tail wall (v changes sign), and the pulse's arrival before all of them. The
rule is events.tail_events, which the batched kernel shares; it stores the
bracketing states in ``events`` so the caller can refine them
(observables.py) and, when only those are wanted, the kernel stops as soon
as they are known. Each Verlet sub-step is verlet.drift and verlet.kick, each
contact contact_law.contact_of's function (the law selected by ``KernelSpec.law``), as in
batch.py.

Speed (measured by ``taperchain bench``, discrete/bench.py). The force pass
is branchless so that LLVM vectorises it (``vsqrtpd``): each contact's
overlap is clipped, ``δ ← δ if δ > δ_open else 0``, its force (0 when open)
written to ``forces``, and ``acc_i = (F_{i−1,i} − F_{i,i+1})/m_i`` formed in a
second vector loop. These are the same floating-point operations, in the
same order, as the branchy loop this replaced.

Open below a floor. A chain that starts just touching carries a precursor
ahead of the pulse whose overlaps fall super-exponentially from grain to
grain (δ_{i+1} ∝ δ_i^(n−1)·dt²) down through the subnormal range
(< 2.2e-308), where every arithmetic operation costs ~100× more. A contact
therefore counts as open while δ^(n−1) < ``contact_law.FORCE_LAW_FLOOR`` = 1e-200
(δ < 1e-133 mm for Hertz): its force would be ~1e-200 kN, some 190 orders of
magnitude below anything that reaches an observable, and no subnormal number
is formed (k·δ^(n−1)·dt²/m stays far above 1e-308). E_K, F_out and the
energies are unchanged bit for bit on the seed scenes
(tests/discrete/test_kernel_speedpaths.py); the N = 20 kernel is ~1.5×
faster for it.

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numba
import numpy as np

from .contact_law import (C_DMAX, C_DP, C_DY, C_FMAX, C_FPREV, C_IHMAX, C_MU, C_PEAK_VC, C_PREV, C_VC, C_WORK,
                          CONTINUUM_ELASTIC, CONTINUUM_PLASTIC, DAMPING, LAWS, NO_DAMPING, contact_of, continuum_contact,
                          corrected_hertz, dynamic_overlap, elastic_energy, law_form, open_below, table_omega, turns,
                          variable_contact_of)
from .events import (EV_A_PREV2, EV_F_BRACKET, EV_F_FOUND, EV_F_STEP, EV_GAP_FOUND, EV_GAP_STEP,  # noqa: F401
                     EV_GAP_WHICH, EV_KE_BRACKET, EV_KE_FOUND, EV_KE_STEP, EV_N_BRACKET, EV_N_FOUND, EV_N_STEP,
                     EV_SIZE, EV_THRESHOLD, found_flags, peaks_known, tail_events)
from .cache_key import cached, variant_key
from .power import unit_power
from .verlet import acceleration, drift, kick
from .restitution import H_FACTOR, H_KEEP, H_PREV, H_PREV2, H_VMAX

#: Rows of the ``features`` argument (:func:`feature_arrays`); the last five only with ω(v): each
#: contact's speed scale, then ln v (mm/µs) and ω of the pair table (F_TABLE, + 1) and of the wall
#: table (F_WALL_TABLE, + 1).
F_DAMPING, F_GAP, F_TAIL_OFFSET, F_SPEED_SCALE, F_TABLE = 0, 1, 2, 3, 4
F_WALL_TABLE = F_TABLE + 2
#: With a continuum-calibrated law (contact.law = "continuum-*", continuum.py) the rows after the first three:
#: each contact's c, c₂, δ_y, 1/V_y, s0 and (as floats) the rows of its master curve and yield factors in
#: ``features``; then 1/du and 1/ds (F_KNOTS[0], [1]); a lower bound of its yield overlap at any speed (F_DY_LOW:
#: δ_y·min r²·(1 − 1e-9), mm: x = δ/δ_y < 1 below it); then the curves' and the factors' rows (F_CURVES on).
F_C, F_C2, F_DY, F_INV_VY, F_S0, F_CROW, F_FROW, F_KNOTS, F_DY_LOW, F_CURVES = 3, 4, 5, 6, 7, 8, 9, 10, 11, 12
#: F_DY_LOW's margin below δ_y·min r²: more than the rounding of δ_y·r·r in contact_law.dynamic_overlap.
DY_LOW_MARGIN = 1.0 - 1.0e-9

YOSHIDA_W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
YOSHIDA_W0 = 1.0 - 2.0 * YOSHIDA_W1


@dataclass(frozen=True)
class KernelSpec:
    """What the compiled kernel contains (each field is a compile-time constant)."""

    exponent: float = 2.5
    lossy: bool = False          # ω > 0: unloading branch
    switch: str = "located"      # unloading switch: "located" (2nd order) or "seed" (App. A)
    head_wall: bool = True
    tail_wall: bool = True
    record: int = 0              # 0 nothing, 1 head velocity, 2 all grains (u, v)
    record_forces: bool = False  # contact forces (pairs, head wall, tail wall)
    record_energy: bool = False  # system potential energy
    stop_at_peaks: bool = True   # stop once E_K (and F_out) are known (F_tail_net comes before E_K)
    integrator: str = "verlet"
    preload: bool = False        # the tail wall moved by Δ (walls.preload_kN > 0)
    damping: str = "none"        # contact.damping: "none", "kuwabara-kono", "linear"
    watch_gaps: bool = False     # stop when a grain overlaps the grain or wall two places away
    variable: bool = False       # ω(v) per contact (contact.restitution = "fem-calibrated" | "table"; lossy too)
    law: str = "power"           # the elastic force law (contact_law.LAWS: where a new law goes)


@lru_cache(maxsize=64)
def build_kernel(spec: KernelSpec):
    """Compile the integrator for ``spec`` (cached per spec): ``(integrate, accelerations)``.

    The kernel is assembled from small numba functions, each made for ``spec`` by a factory below
    (its constants are compile-time constants of the closures), and inlined into ``integrate``.
    ``accelerations`` depends only on :func:`force_spec` of ``spec``: kernels that differ in what they
    record, their stepping or their stops share one (numba compiles each in seconds).
    """
    contact_forces = _forces_of(force_spec(spec))
    integrate = _integrator(spec, contact_forces, _gap_watch(spec), _recorder(spec))
    return integrate, _accelerations_of(force_spec(spec))


def force_spec(spec: KernelSpec) -> KernelSpec:
    """``spec`` with the fields the contact forces do not read (what is recorded besides the energy, the
    integrator, the stops) at their defaults: the key of the force evaluation."""
    return replace(spec, record=0, record_forces=False, stop_at_peaks=True, integrator="verlet", watch_gaps=False)


@lru_cache(maxsize=64)
def _forces_of(spec: KernelSpec):
    """The contact-force function of a :func:`force_spec` (one per force law, shared by its kernels)."""
    # the plastic law's contacts are all in _plastic_contacts: the generic loops' call sites get an empty law
    one_contact = _no_contact if LAWS[spec.law] == CONTINUUM_PLASTIC else _one_contact(spec)
    return _contact_forces(spec, one_contact, _read_turns(spec), _plastic_contacts(spec))


@lru_cache(maxsize=64)
def _accelerations_of(spec: KernelSpec):
    """The force evaluation at rest of a :func:`force_spec`."""
    return _accelerations(spec, _forces_of(spec))


def _law_constants(spec: KernelSpec) -> tuple:
    """(n, form of δ^(n−1), n − 1, δ_open, law) of the contact law (contact_law.py)."""
    n_exp = float(spec.exponent)
    return n_exp, law_form(spec.exponent), n_exp - 1.0, open_below(spec.exponent), LAWS[spec.law]


def _one_contact(spec: KernelSpec):
    """One contact's force and potential, and its history, as ``spec`` asks: the function of its law only.

    Each law is its own factory, chosen here in Python, so that a kernel compiles only the law it runs: numba
    inlines a callee's dead branches too before it prunes them, and the Hertz kernels compiled 2× slower when
    the continuum law's branch was in them (16.0 against 7.7 s of numba passes for the default kernel).
    The call is the same for every law::

        one_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, row) -> (force, potential)

    at overlap ``d`` (mm) of contact ``j``, rate δ̇ (mm/µs) and dashpot ``c``; ``inv_h`` 1/h of the step (0 at
    rest), ``scale`` the contact's speed scale and ``features[row]``, ``features[row + 1]`` its ω(v) table.
    """
    if LAWS[spec.law] in (CONTINUUM_ELASTIC, CONTINUUM_PLASTIC):
        return _continuum_one_contact(spec)
    return _law_one_contact(spec)


def _continuum_one_contact(spec: KernelSpec):
    """A continuum-calibrated law's contact (contact.law = "continuum-*")."""
    law_at = _continuum_law_at(spec)

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def one_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, row):
        """:func:`_continuum_law_at`'s contact j, the whole law."""
        return law_at(d, stiffness, previous, j, inv_h, features)

    return one_contact


@lru_cache(maxsize=64)
def _continuum_law_at(spec: KernelSpec):
    """A continuum-calibrated law's contact (one function per spec, for :func:`_continuum_one_contact` and
    :func:`_plastic_contacts`)."""
    _, _, _, floor, law = _law_constants(spec)
    want_energy = spec.record_energy
    plastic = law == CONTINUUM_PLASTIC

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def law_at(d, stiffness, previous, j, inv_h, features):
        """contact_law.continuum_contact with K = ``stiffness`` and the contact's constants in ``features``
        column j (F_C …), its history rows C_* (contact_law.py); v_c is its largest (δ − δ_prev)·inv_h since
        it closed (inv_h = 0 at the evaluation at rest: no speed), reset while δ ≤ δ_p. The second value is the
        contact's energy: K·H(δ) for the elastic law, the work done on it Σ ½(F + F_prev)·(δ − δ_prev) (stored
        and dissipated) for the plastic one.
        """
        dd = d if d > floor else 0.0   # no subnormal numbers in the precursor (module docstring)
        dp = previous[C_DP, j]
        d_prev = previous[C_PREV, j]
        vc = previous[C_VC, j]
        if plastic:
            vc = approach_speed(d, dd, dp, d_prev, vc, inv_h)
        dy = features[F_DY, j]
        dmax = previous[C_DMAX, j]
        if plastic:   # δ_y·r(v_c)², read only on the virgin curve and once per v_c (C_DY: 0 = not yet read)
            dy = previous[C_DY, j] if vc == previous[C_VC, j] else 0.0
            read = dy
            if dy == 0.0 and dd >= dmax:
                if dd < features[F_DY_LOW, j]:   # below yield at any v_c: the bound serves (x < 1), not read
                    dy = features[F_DY_LOW, j]
                else:
                    dy = dynamic_overlap(features[F_DY, j], vc, features[F_INV_VY, j], features,
                                         int(features[F_FROW, j]), features[F_S0, j], features[F_KNOTS, 1])
                    read = dy
            previous[C_DY, j] = read
        cc, c2 = features[F_C, j], features[F_C2, j]
        f, dmax, fmax, dp, ihmax, mu = continuum_contact(
            dd, stiffness, cc, c2, dy, dmax, previous[C_FMAX, j], dp, previous[C_IHMAX, j],
            previous[C_MU, j], features, int(features[F_CROW, j]), features[F_KNOTS, 0], plastic)
        pe = 0.0
        if plastic:
            work = work_done(previous[C_WORK, j], f, previous[C_FPREV, j], d, d_prev)
            previous[C_DMAX, j] = dmax
            previous[C_FMAX, j] = fmax
            previous[C_DP, j] = dp
            previous[C_IHMAX, j] = ihmax
            previous[C_MU, j] = mu
            previous[C_VC, j] = vc
            previous[C_WORK, j] = work
            previous[C_FPREV, j] = f
            pe = work
        elif want_energy:   # K·H(δ), H = (2/5)δ^{5/2} + (c/3)δ³ + (2c₂/7)δ^{7/2}
            r = math.sqrt(dd)
            pe = stiffness * dd * dd * (0.4 * r + cc / 3.0 * dd + 2.0 * c2 / 7.0 * dd * r)
        previous[C_PREV, j] = d
        return f, pe

    return law_at


@numba.njit(inline="always")
def approach_speed(d, dd, dp, d_prev, vc, inv_h):
    """A plastic contact's v_c (mm/µs): the largest (δ − δ_prev)·inv_h since it closed, 0 while δ ≤ δ_p (or open);
    kept at the evaluation at rest (inv_h = 0). ``dd`` is δ clipped at the floor."""
    if inv_h > 0.0:
        if dd <= dp or dd <= 0.0:
            vc = 0.0
        else:
            speed = (d - d_prev) * inv_h
            if speed > vc:
                vc = speed
    return vc


@numba.njit(inline="always")
def ratio_of(d, floor, dp, dmax, c, c2, ihmax):
    """h(δ − δ_p)/h(δ_max − δ_p) of a plastic contact at overlap ``d`` on its unloading curve (δ_p < δ < δ_max,
    δ_p > 0: the ratio of contact_law.continuum_contact's last branch, the same operations), else 0. On the curve it
    is a normal number in (0, 1] (δ − δ_p is at least an ulp of δ_p), as power.unit_power needs."""
    dd = d if d > floor else 0.0
    if (dd > dp) & (dd < dmax) & (dp != 0.0):
        s = dd - dp
        return (s * math.sqrt(s) * (1.0 + c2 * s) + c * s * s) * ihmax
    return 0.0


@numba.njit(inline="always")
def work_done(work, f, f_prev, d, d_prev):
    """The work done on a contact so far, W + ½(F + F_prev)·(δ − δ_prev) (J = kN·mm: stored and dissipated)."""
    return work + 0.5 * (f + f_prev) * (d - d_prev)


def _plastic_contacts(spec: KernelSpec):
    """Every contact's force of the continuum-plastic law (contact.law = "continuum-plastic*"), the unloading
    curves' powers in one vector loop.

    Most closed contacts of a chain are on their unloading curves at any step, and F_max·ratio^μ there was half
    of this kernel's time (glibc's ``pow``, contact by contact, in a loop that could not vectorise). So three
    passes over the contacts in history order (pairs, head wall, tail wall): the first puts each unloading
    contact's ratio h(δ − δ_p)/h(δ_max − δ_p) into g[j] (:func:`ratio_of`, 0 for the others); the second,
    branch-free and without a call, so that LLVM vectorises it, makes it F_max·ratio^μ (power.unit_power); the
    third moves the forces into chain order (g[j] is read before its slot is written) and gives an open or
    unloading contact its force and history here, a virgin one (δ ≥ δ_max) the whole law,
    :func:`_continuum_law_at`. The history rows are read and written in this loop, not in a function it calls:
    an array passed to an inlined function costs a reference count up and down per call (numba), which was a
    third of this kernel's time. The numbers are law_at's (contact_law.continuum_contact's), the same
    operations, but for the power: within a few ulp of ``**`` (power.py).
    """
    if LAWS[spec.law] != CONTINUUM_PLASTIC:
        return _nothing_8
    floor = open_below(spec.exponent)
    law_at = _continuum_law_at(spec)
    head_wall, tail_wall, preload = spec.head_wall, spec.tail_wall, spec.preload

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def plastic_contacts(u, k, k_head, k_tail, previous, inv_h, features, g):
        """Each contact's force into ``g`` (chain order, contact_forces) and its history (history order) from the
        displacements ``u``; 1/h = ``inv_h`` (0 at rest: v_c is kept). Returns the contacts' work Σ W (J)."""
        n = u.shape[0]
        d_tail = u[n - 1] + features[F_TAIL_OFFSET, 0] if preload else u[n - 1]
        for j in range(n + 1):   # the unloading contacts' ratios, in history order (pairs, head wall, tail wall)
            d = u[j] - u[j + 1] if j < n - 1 else (-u[0] if j == n - 1 else d_tail)
            g[j] = ratio_of(d, floor, previous[C_DP, j], previous[C_DMAX, j], features[F_C, j], features[F_C2, j],
                            previous[C_IHMAX, j])
        for j in range(n + 1):   # vectorised: F_max·ratio^μ
            g[j] = previous[C_FMAX, j] * unit_power(g[j], previous[C_MU, j])
        pe = 0.0
        carry = g[0]
        for j in range(n + 1):   # into chain order: pair j to slot j + 1, the head wall (n − 1) to 0, the tail (n) to n
            unloading = carry    # contact j's F_max·ratio^μ; the next one's is read before its slot is written
            carry = g[j + 1] if j < n else 0.0
            if j < n - 1:
                d, stiffness, slot = u[j] - u[j + 1], k[j], j + 1
            elif j == n - 1:
                d, stiffness, slot = -u[0], k_head, 0
            else:
                d, stiffness, slot = d_tail, k_tail, n
            if (j == n - 1 and not head_wall) or (j == n and not tail_wall):
                g[slot] = 0.0
                continue
            dd = d if d > floor else 0.0
            dp = previous[C_DP, j]
            dmax = previous[C_DMAX, j]
            if dd >= dmax and dd > dp:   # virgin loading: the whole law
                g[slot], e = law_at(d, stiffness, previous, j, inv_h, features)
                pe += e
                continue
            vc0 = previous[C_VC, j]
            d_prev = previous[C_PREV, j]
            vc = approach_speed(d, dd, dp, d_prev, vc0, inv_h)
            if dd <= dp:   # open (contact_law.continuum_contact's first branch)
                f = 0.0
            elif dp == 0.0:   # below δ_max, never yielded: the elastic law
                f = corrected_hertz(dd, stiffness, features[F_C, j], features[F_C2, j])
            else:   # on the unloading curve
                f = unloading
            if vc != vc0:   # the cached yield overlap was for the old v_c (law_at)
                previous[C_DY, j] = 0.0
            work = work_done(previous[C_WORK, j], f, previous[C_FPREV, j], d, d_prev)
            previous[C_VC, j] = vc
            previous[C_WORK, j] = work
            previous[C_FPREV, j] = f
            previous[C_PREV, j] = d
            g[slot] = f
            pe += work
        return pe

    return plastic_contacts


def _law_one_contact(spec: KernelSpec):
    """The power law a·δⁿ (Hertz: n = 5/2), lossless or with ω (Walton–Braun); ω(v): :func:`_variable_one_contact`."""
    if spec.variable:
        return _variable_one_contact(spec)
    n_exp, form, m_exp, floor, law = _law_constants(spec)
    lossy, want_energy = spec.lossy, spec.record_energy
    correct = lossy and spec.switch == "located"
    contact = contact_of(law, form, lossy, correct, DAMPING[spec.damping])

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def one_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, row):
        """(force, potential a·δⁿ) of contact ``j``; updates its restitution history."""
        if lossy:
            p1 = previous[H_PREV, j]
            f, d, new, loading = contact(d, stiffness, p1, previous[H_PREV2, j], previous[H_FACTOR, j], keep,
                                         m_exp, floor, c, rate)
            previous[H_PREV, j] = d
            if correct:  # the located switch also keeps δ_{m−2} and φ (the seed rule needs only δ_{m−1})
                previous[H_PREV2, j] = p1
                previous[H_FACTOR, j] = new
        else:
            f, d, new, loading = contact(d, stiffness, 0.0, 0.0, 1.0, keep, m_exp, floor, c, rate)
        pe = elastic_energy(loading, d, law, n_exp) if want_energy else 0.0
        return f, pe

    return one_contact


def _variable_one_contact(spec: KernelSpec):
    """The power law with ω(v) per contact (contact.restitution = "fem-calibrated" | "table"; lossy too)."""
    n_exp, form, m_exp, floor, law = _law_constants(spec)
    correct, want_energy = spec.lossy and spec.switch == "located", spec.record_energy
    variable_contact = variable_contact_of(law, form, correct)

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def one_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, row):
        """(force, potential a·δⁿ) of contact ``j`` with 1/h of the step and the contact's speed scale;
        updates its history (contact_law.variable_contact_of; its turn was read by read_turns)."""
        p1 = previous[H_PREV, j]
        f, d, new, loading, kept, vmax = variable_contact(
            d, stiffness, p1, previous[H_PREV2, j], previous[H_FACTOR, j], previous[H_KEEP, j],
            previous[H_VMAX, j], inv_h, scale, m_exp, floor)
        previous[H_PREV, j] = d
        previous[H_PREV2, j] = p1
        previous[H_FACTOR, j] = new
        previous[H_KEEP, j] = kept
        previous[H_VMAX, j] = vmax
        pe = elastic_energy(loading, d, law, n_exp) if want_energy else 0.0
        return f, pe

    return one_contact


# What a factory returns for a part the kernel does not compile in (its call site is a dead branch; numba inlines
# a callee before it prunes the branch, so a dead call still costs its callee's compile time).
@numba.njit(inline="always")
def _nothing_3(a, b, c):
    pass


@numba.njit(inline="always")
def _nothing_8(a, b, c, d, e, f, g, h):
    return 0.0


@numba.njit(inline="always")
def _no_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, row):
    return 0.0, 0.0


@numba.njit(inline="always")
def _nothing_10(a, b, c, d, e, f, g, h, i, j):
    pass


@numba.njit(inline="always")
def _never_closed(u, gaps, offset):
    return -1


def _read_turns(spec: KernelSpec):
    """ω(v): the turning contacts' 1 − ω(v_c), read from their tables (compiled in only with ``variable``)."""
    if not spec.variable:
        return _nothing_3
    floor = open_below(spec.exponent)
    head_wall, tail_wall = spec.head_wall, spec.tail_wall

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def read_turns(u, previous, features):
        """keep = 1 − ω(v_c) and v_c → −v_c (read) in the history of every contact that turns now (contact_law.turns).

        A branch-free count over the pairs first; the tables are read only in the rare step where one
        turns (a table read inside the force loop cost ~30–80 ns per grain-step: it is not vectorised).
        """
        n = u.shape[0]
        count = 0
        for i in range(n - 1):
            count += turns(u[i] - u[i + 1], previous[H_PREV, i], previous[H_FACTOR, i], previous[H_VMAX, i], floor)
        if count:
            for i in range(n - 1):
                if turns(u[i] - u[i + 1], previous[H_PREV, i], previous[H_FACTOR, i], previous[H_VMAX, i], floor):
                    previous[H_KEEP, i] = 1.0 - table_omega(previous[H_VMAX, i], features, F_TABLE)
                    previous[H_VMAX, i] = -previous[H_VMAX, i]
        for j, d, on in ((n - 1, -u[0], head_wall), (n, u[n - 1], tail_wall)):
            if on and turns(d, previous[H_PREV, j], previous[H_FACTOR, j], previous[H_VMAX, j], floor):
                previous[H_KEEP, j] = 1.0 - table_omega(previous[H_VMAX, j], features, F_WALL_TABLE)
                previous[H_VMAX, j] = -previous[H_VMAX, j]

    return read_turns


def _contact_forces(spec: KernelSpec, one_contact, read_turns, plastic_contacts):
    """Every contact's force (pairs, and the walls that exist) from the state, as ``spec`` asks."""
    head_wall, tail_wall, preload, variable = spec.head_wall, spec.tail_wall, spec.preload, spec.variable
    damped = DAMPING[spec.damping] != NO_DAMPING
    speeds = LAWS[spec.law] == CONTINUUM_PLASTIC   # the contacts' approach speeds are read (v_c)

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def contact_forces(u, v, acc, hk, k, k_head, k_tail, previous, keep, features, g):
        """Contact forces in chain order into ``g`` (N+1,); returns the potential energy.

        g[0] is the head wall, g[i+1] the pair (i, i+1), g[N] the tail wall;
        0 when open. No branch in the pair loop, so it is vectorised.
        Restitution history: pair i in column i, head wall N−1, tail wall N.
        Damped: the overlap rates from the predicted velocities v + hk·acc
        (``hk`` = half the sub-step; 0 at rest), the coefficients in
        ``features`` (:func:`feature_arrays`, the history's column order).
        """
        n = u.shape[0]
        pe = 0.0
        inv_h = 0.0
        if variable:   # ω(v): 1/h (no speed at the initial evaluation), and ω_c of the contacts that turn now
            inv_h = 0.5 / hk if hk > 0.0 else 0.0
            read_turns(u, previous, features)
        if speeds:
            inv_h = 0.5 / hk if hk > 0.0 else 0.0
            return plastic_contacts(u, k, k_head, k_tail, previous, inv_h, features, g)
        for i in range(n - 1):   # (dead for the plastic law)
            c, rate = 0.0, 0.0
            if damped:
                c, rate = features[F_DAMPING, i], (v[i] + hk * acc[i]) - (v[i + 1] + hk * acc[i + 1])
            scale = features[F_SPEED_SCALE, i] if variable else 1.0
            f, e = one_contact(u[i] - u[i + 1], k[i], previous, i, keep, c, rate, inv_h, scale, features, F_TABLE)
            pe += e
            g[i + 1] = f
        g[0] = 0.0
        g[n] = 0.0
        for w in range(2):   # both walls through one call site: numba inlines the law anew at every site
            if w == 0:
                on, j, slot, stiffness, d = head_wall, n - 1, 0, k_head, -u[0]
                rate = -(v[0] + hk * acc[0]) if damped else 0.0
            else:
                on, j, slot, stiffness, d = tail_wall, n, n, k_tail, u[n - 1]
                if preload:
                    d = u[n - 1] + features[F_TAIL_OFFSET, 0]
                rate = v[n - 1] + hk * acc[n - 1] if damped else 0.0
            if on:
                c = features[F_DAMPING, j] if damped else 0.0
                scale = features[F_SPEED_SCALE, j] if variable else 1.0
                f, e = one_contact(d, stiffness, previous, j, keep, c, rate, inv_h, scale, features, F_WALL_TABLE)
                pe += e
                g[slot] = f
        return pe

    return contact_forces


def _gap_watch(spec: KernelSpec):
    """The watch for a contact beyond the nearest neighbour (gaps.py; called only with ``watch_gaps``)."""
    if not spec.watch_gaps:
        return _never_closed
    head_wall, tail_wall = spec.head_wall, spec.tail_wall

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def gap_closed(u, gaps, offset):
        """Which contact beyond the nearest neighbour has closed (gaps.py layout), or −1.

        ``gaps`` (N,) the thresholds, ``offset`` the preload's Δ. j < N − 2:
        grains j and j + 2; N − 2: the head wall and grain 1; N − 1: grain
        N − 2 and the tail wall.
        """
        n = u.shape[0]
        closed = 0
        for j in range(n - 2):   # a branch-free count first (vectorised), the index only when one has closed
            closed += u[j] - u[j + 2] > gaps[j]
        if n >= 2:
            closed += head_wall and -u[1] > gaps[n - 2]
            closed += tail_wall and u[n - 2] + offset > gaps[n - 1]
        if closed == 0:
            return -1
        for j in range(n - 2):
            if u[j] - u[j + 2] > gaps[j]:
                return j
        if head_wall and -u[1] > gaps[n - 2]:
            return n - 2
        return n - 1

    return gap_closed


@numba.njit(inline="always")
def to_record_layout(g, forces):
    """Chain-order forces ``g`` into the recorded layout (pairs, head wall, tail wall)."""
    n = g.shape[0] - 1
    for i in range(n - 1):
        forces[i] = g[i + 1]
    forces[n - 1] = g[0]
    forces[n] = g[n]


def _recorder(spec: KernelSpec):
    """The recording of row ``r`` of the series ``spec`` asks for (head velocity, or every grain's u and v;
    contact forces; potential energy)."""
    if spec.record == 0:
        return _nothing_10
    record, want_forces, want_energy = spec.record, spec.record_forces, spec.record_energy

    @numba.njit(fastmath={"contract"}, error_model="numpy", inline="always")
    def record_row(r, u, v, g, pe, rec_u, rec_v, rec_f, rec_pe, forces):
        """Row ``r`` of the records from the state (forces ``g`` in chain order), if the records hold it."""
        if r < rec_v.shape[0]:
            if record == 1:
                rec_v[r, 0] = v[0]
            else:
                for j in range(u.shape[0]):
                    rec_u[r, j] = u[j]
                    rec_v[r, j] = v[j]
            if want_forces:
                to_record_layout(g, forces)
                for j in range(forces.shape[0]):
                    rec_f[r, j] = forces[j]
            if want_energy:
                rec_pe[r] = pe

    return record_row


def _accelerations(spec: KernelSpec, contact_forces):
    """The force evaluation of a state at rest (t = 0, nothing predicted), for the :func:`force_spec` ``spec``
    whose contact forces are ``contact_forces``; kept in numba's on-disk cache (cache_key.py)."""
    key = variant_key(spec)   # the cache key: what _FORCES is

    def accelerations(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features, forces):
        """acc = F/m from the overlaps of ``u`` (and, damped, the rates of ``v``), forces into ``forces``;
        returns Σ a·δⁿ."""
        if key < 0:   # never (a compile-time constant): it only makes the cache key
            return 0.0
        n = u.shape[0]
        g = np.empty(n + 1)
        pe = _FORCES(u, v, acc, 0.0, k, k_head, k_tail, previous, keep, features, g)
        for i in range(n):
            acc[i] = acceleration(g[i], g[i + 1], inv_mass[i])
        to_record_layout(g, forces)
        return pe

    return cached(accelerations, KERNEL_OPTIONS, _FORCES=contact_forces)


#: How numba compiles the kernels (here and batch.py).
KERNEL_OPTIONS = {"fastmath": {"contract"}, "error_model": "numpy"}


def _integrator(spec: KernelSpec, contact_forces, gap_closed, record_row):
    """The time-stepping loop (one numba function: the loop over steps is the hot path, every helper is
    inlined into it); kept in numba's on-disk cache (cache_key.py)."""
    key = variant_key(spec)   # the cache key: what _FORCES, _GAPS, _RECORD are
    tail_wall, preload, watch_gaps, stop = spec.tail_wall, spec.preload, spec.watch_gaps, spec.stop_at_peaks
    record = spec.record
    keep_peak_speed = tail_wall and LAWS[spec.law] == CONTINUUM_PLASTIC   # F_out's v_c (contact_law.C_PEAK_VC)
    # velocity Verlet (seed §1.3.5) is one sub-step of weight 1; Yoshida's
    # 4th-order composition three Verlet sub-steps of weights (w1, w0, w1)
    weights = (1.0,) if spec.integrator == "verlet" else (YOSHIDA_W1, YOSHIDA_W0, YOSHIDA_W1)

    def integrate(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, features, h, nsteps,
                  rec_every, rec_u, rec_v, rec_f, rec_pe, forces, events, step0):
        """Advance steps step0+1 … step0+nsteps; returns the last step taken.

        Row r of the records holds the state after step r·rec_every (row 0 the
        initial state, filled by the caller). ``features`` (:func:`feature_arrays`)
        holds the preload's tail offset, the dashpots and the gaps where compiled in.
        """
        if key < 0:   # never (a compile-time constant): it only makes the cache key
            return step0
        n = u.shape[0]
        g = np.empty(n + 1)  # contact forces in chain order (contact_forces)
        t = n - 1
        gaps = features[F_GAP, :n]
        offset = features[F_TAIL_OFFSET, 0] if preload else 0.0
        ev = events.reshape((EV_SIZE, 1))   # the events as one column (events.py)
        found = found_flags(ev, 0)
        v_prev = v[t]
        a_prev = acc[t]
        u_prev = u[t]
        a_prev2 = events[EV_A_PREV2]
        for step in range(step0 + 1, step0 + nsteps + 1):
            pe = 0.0
            for w in weights:
                s = w * h
                for j in range(n):  # drift and first half kick
                    u[j], v[j] = drift(u[j], v[j], acc[j], s, 0.5 * s * s, 0.5 * s)
                pe = _FORCES(u, v, acc, 0.5 * s, k, k_head, k_tail, previous, keep, features, g)
                for j in range(n):  # vectorised: acc_j = (F_{j−1,j} − F_{j,j+1})/m_j, second half kick
                    acc[j], v[j] = kick(v[j], g[j], g[j + 1], inv_mass[j], 0.5 * s)
            vt = v[t]
            at = acc[t]
            closed = u[t] + features[F_TAIL_OFFSET, 0] > 0.0 if preload else u[t] > 0.0
            wall_known = found[1]
            found = tail_events(ev, 0, step, found, tail_wall, closed, inv_mass[t], v_prev, a_prev, a_prev2, u_prev,
                                vt, at, u[t])
            if keep_peak_speed and found[1] and not wall_known:
                previous[C_PEAK_VC, n] = previous[C_VC, n]
            a_prev2 = a_prev
            v_prev = vt
            a_prev = at
            u_prev = u[t]
            if record > 0 and step % rec_every == 0:
                _RECORD(step // rec_every, u, v, g, pe, rec_u, rec_v, rec_f, rec_pe, forces)
            if watch_gaps:
                which = _GAPS(u, gaps, offset)
                if which >= 0:  # the model's assumption has failed: stop, and say where
                    events[EV_GAP_FOUND] = 1.0
                    events[EV_GAP_STEP] = step
                    events[EV_GAP_WHICH] = which
                    events[EV_A_PREV2] = a_prev2
                    return step
            if stop and peaks_known(found, tail_wall):
                events[EV_A_PREV2] = a_prev2
                return step
        events[EV_A_PREV2] = a_prev2
        return step0 + nsteps

    return cached(integrate, KERNEL_OPTIONS, _FORCES=contact_forces, _GAPS=gap_closed, _RECORD=record_row)


def feature_arrays(grains: int, *, tail_offset_mm: float = 0.0, damping=None, gaps_mm=None, speed_scales=None,
                   omega_tables=None, continuum=None) -> np.ndarray:
    """The kernels' ``features`` argument, (3, N+1): rows F_DAMPING, F_GAP, F_TAIL_OFFSET.

    With ω(v) (``omega_tables`` (4, K): ln v and ω of the pair table, then of the wall table,
    problem.py) it is (8, max(N+1, K)): rows F_SPEED_SCALE (each contact's speed scale, history
    order) and F_TABLE … F_TABLE + 3 the tables (padded by repeating their last point).

    F_DAMPING: each contact's dashpot coefficient (contact_law.py) in the
    restitution history's order (pair i in column i, head wall N−1, tail wall
    N); F_GAP: the closure thresholds of gaps.py (N used); F_TAIL_OFFSET[0]:
    Δ of the preload. Zeros where a feature is not compiled in (never read).
    """
    if continuum is not None:
        features = _continuum_features(grains, continuum)
    elif omega_tables is not None:
        tables = np.asarray(omega_tables, dtype=float)
        width = max(grains + 1, tables.shape[1])
        features = np.zeros((F_TABLE + 4, width))
        features[F_SPEED_SCALE, :grains + 1] = speed_scales
        features[F_TABLE:, :tables.shape[1]] = tables
        features[F_TABLE:, tables.shape[1]:] = tables[:, -1:]
    else:
        features = np.zeros((3, grains + 1))
    features[F_TAIL_OFFSET, 0] = tail_offset_mm
    if damping is not None:
        features[F_DAMPING, :grains + 1] = damping
    if gaps_mm is not None:
        features[F_GAP, :grains] = gaps_mm
    return features


def _continuum_features(grains: int, law) -> np.ndarray:
    """The rows F_C … of ``features`` for a continuum-calibrated law (continuum.ContinuumLaw, history order),
    the curves and factors padded to the array's width so that they read the same (contact_law.continuum_arrays:
    ln φ along its last segment, ρ, μ and r held)."""
    curves, factors = law.curves, law.factors
    width = max(grains + 1, curves.shape[1], factors.shape[1], 2)

    def padded(rows, linear):
        out = np.empty((rows.shape[0], width))
        n = rows.shape[1]
        out[:, :n] = rows
        steps = np.arange(1, width - n + 1)
        for i in range(rows.shape[0]):
            slope = rows[i, -1] - rows[i, -2] if linear[i] else 0.0
            out[i, n:] = rows[i, -1] + slope * steps
        return out

    first_factor = F_CURVES + curves.shape[0]
    features = np.zeros((first_factor + factors.shape[0], width))
    dy_low = law.dy0 * np.min(factors * factors, axis=1)[law.frow] * DY_LOW_MARGIN
    for row, values in ((F_C, law.c), (F_C2, law.c2), (F_DY, law.dy0), (F_INV_VY, law.inv_vy), (F_S0, law.s0),
                        (F_CROW, F_CURVES + law.crow), (F_FROW, first_factor + law.frow), (F_DY_LOW, dy_low)):
        features[row, :grains + 1] = values
    features[F_KNOTS, :2] = law.inv_du, law.inv_ds
    features[F_CURVES:first_factor] = padded(curves, [i % 3 == 0 for i in range(curves.shape[0])])
    features[first_factor:] = padded(factors, [False] * factors.shape[0])
    return features


def empty_records(spec: KernelSpec, grains: int, rows: int):
    """Record arrays of the right shapes for ``spec`` (zero-size when not asked)."""
    rows_or_0 = rows if spec.record else 0
    cols = 1 if spec.record == 1 else grains
    rec_u = np.zeros((rows_or_0 if spec.record == 2 else 0, grains))
    rec_v = np.zeros((rows_or_0, cols))
    rec_f = np.zeros((rows if spec.record_forces else 0, grains + 1))
    rec_pe = np.zeros(rows if spec.record_energy else 0)
    return rec_u, rec_v, rec_f, rec_pe
