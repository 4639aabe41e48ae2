"""The one contact law of the discrete solver, as small compiled scalar functions.

Both the single-chain kernel (kernel.py) and the batched one (batch.py) call
:func:`contact_of`'s function for every pair and wall contact; they differ
only in where they keep the state. The law (seed eq. 1.3–1.6, §1.3.3)::

    F(δ) = k·δ^(n−1)·φ   for δ > δ_open, else 0,       k = n·a,

with φ = 1 when lossless and the Walton–Braun unloading factor of
restitution.py otherwise. :func:`power_law_of` evaluates δ^(n−1) in the cheapest
exact form for the scene's n: δ·√δ for Hertz (n = 5/2, no ``pow``), δ for
n = 2, δ² for n = 3, ``δ**(n−1)`` otherwise.

Viscous damping (``contact.damping``, instead of ω; compiled in only when a
scene asks for it) adds a dashpot in the overlap rate δ̇ and never pulls::

    kuwabara-kono:  F = max(k·(δ^(n−1) + A·d(δ^(n−1))/dt), 0) = max(k·δ^(n−1) + c·δ^(n−2)·δ̇, 0),
                    c = (n − 1)·k·A                    (Kuwabara & Kono 1987; Brilliantov et al. 1996)
    linear:         F = max(k·δ^(n−1) + γ·δ̇, 0)       while closed

The first is LAMMPS's ``damping viscoelastic`` (η_n = η_n0·a_c·m_eff with
the contact radius a_c = √(R*δ): for Hertz c·√δ = 2·E*·A·a_c, so
η_n0 = 2·E*·A/m_eff); the second its ``damping velocity`` (η_n = η_n0 = γ).
Clipping at zero is LAMMPS's ``limit_damping``: a dashpot may not pull the
grains together as they separate. Kuwabara–Kono's A is a material time, the
same for every contact; c is stored per contact (``damping`` arrays).

Velocity-dependent restitution (``contact.restitution = "fem-calibrated" |
"table"``, compiled in only then: :func:`variable_contact_of`). The law is the
same Walton–Braun law with a per-contact ``keep = 1 − ω`` instead of one
constant, and two more history rows (restitution.py: H_KEEP, H_VMAX):

    v_c = max over the steps since the contact closed of (δ_m − δ_{m−1})/h · s_c   (approach speed, mm/µs)
    ω_c = ω(v_c)   fixed when the contact turns to unloading (its branch factor was 1, δ stops growing)

ω(v) is :func:`table_omega`, linear in ln v between the table's points and
held at the ends (taperchain/model/restitution.py, the same interpolation);
s_c is the contact's speed scale (1, or V_y,ref/V_y,c for calibrated tables).
Why the largest approach speed since closing: for two free bodies the approach
speed is largest at first touch, so v_c is the impact speed (to O(h^2.5) from
the first full step); in a chain started just touching a contact closes at a
vanishing speed (the precursor) and its approach speed peaks as the pulse
passes, which is the impact speed that contact sees. Why fixed at the turn:
ω then depends only on the history before the turn, so the jump at the turn
has a definite size and the located switch (restitution.py) places it to
O(h²) exactly as for a constant ω; an ω read from the current approach speed
would be ω(0) at every turn. A contact that reloads before opening keeps its
v_c (the largest so far) and takes ω(v_c) again at its next turn; an open
contact forgets it. The kernels call :func:`turns` for every contact before
their force loop and, only where one turns, set keep = 1 − :func:`table_omega`
and v_c → −v_c (the sign marks ω as read for this v_c); then
:func:`variable_contact_of`'s function in the force loop (docs/discrete_features.md).

Open below a floor: a contact counts as open while δ^(n−1) < FORCE_LAW_FLOOR =
1e-200 (δ < 1e-133 mm for Hertz), so that the super-exponentially small
precursor ahead of a pulse never forms subnormal numbers (kernel.py).

Units: δ in mm, δ̇ in mm/µs, k in kN/mm^(n−1), c in kN·µs/mm^(n−1), γ in kN·µs/mm = mg/µs = kg/s,
F in kN.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numba

from .restitution import located_factor, seed_factor

#: A contact is open while δ^(n−1) is below this (no subnormal numbers are formed).
FORCE_LAW_FLOOR = 1.0e-200


def open_below(exponent: float) -> float:
    """Overlap δ_open (mm) below which a contact counts as open: δ_open^(n−1) = FORCE_LAW_FLOOR."""
    return FORCE_LAW_FLOOR ** (1.0 / (exponent - 1.0))


#: Forms of δ^(n−1) (:func:`law_form`): ``pow`` in general, exact cheap forms for n = 5/2, 2, 3.
POW, HERTZ, LINEAR, QUADRATIC = 0, 1, 2, 3


def law_form(exponent: float) -> int:
    """The cheapest exact form of δ^(n−1) for this n (a compile-time constant of the kernels)."""
    return {2.5: HERTZ, 2.0: LINEAR, 3.0: QUADRATIC}.get(float(exponent), POW)


@lru_cache(maxsize=None)
def power_law_of(form: int):
    """``power(d, m)`` = δ^m = δ^(n−1) for δ ≥ 0 in the form ``form`` (δ·√δ for Hertz: no ``pow``).

    Like every ``*_of`` factory here, an inlined numba function whose compile-time constants (here the
    form) are the closure's: numba prunes the branches of the other forms before it inlines the function,
    whereas a constant passed as an argument leaves every branch compiled in at every call site (the
    batched kernel took twice as long to compile that way).
    """
    @numba.njit(inline="always")
    def power(d, m):
        if form == HERTZ:
            return d * math.sqrt(d)
        elif form == LINEAR:
            return d
        elif form == QUADRATIC:
            return d * d
        return d**m

    return power


@lru_cache(maxsize=None)
def rate_law_of(form: int):
    """``rate(d, m)`` = δ^(n−2) = d(δ^(n−1))/dδ / (n − 1) for δ ≥ 0 (0 for an open contact; n ≥ 2)."""
    @numba.njit(inline="always")
    def rate(d, m):
        if form == HERTZ:
            return math.sqrt(d)
        elif form == LINEAR:
            return 1.0 if d > 0.0 else 0.0
        elif form == QUADRATIC:
            return d
        return d ** (m - 1.0)

    return rate


#: The force laws of a contact's elastic (loading) branch, as the kernels' compile-time constant
#: (``KernelSpec.law``; ``ChainProblem.law``). POWER_LAW: F = k·δ^(n−1), the a·δⁿ potential (Hertz for
#: n = 5/2). A new law is one entry here and one branch in :func:`elastic_force_of` and
#: :func:`elastic_energy`: every kernel (kernel.py, batch.py, and adaptive.py through kernel.py) reaches
#: the law only through :func:`contact_of` and :func:`variable_contact_of`, which call those two.
POWER_LAW = 0
#: CONTINUUM_ELASTIC, CONTINUUM_PLASTIC: the continuum-calibrated laws (contact.law = "continuum-*", the section
#: below); the kernels call :func:`continuum_contact` for them instead of :func:`contact_of`'s, with the per-contact
#: history rows C_* (and ``continuum-plastic-rate`` is the plastic kernel with other yield-factor rows).
CONTINUUM_ELASTIC, CONTINUUM_PLASTIC = 1, 2
LAWS = {"power": POWER_LAW, "continuum-elastic": CONTINUUM_ELASTIC, "continuum-plastic": CONTINUUM_PLASTIC}


@lru_cache(maxsize=None)
def elastic_force_of(law: int, form: int):
    """``elastic(dd, k, m)`` = F_loading(δ), the elastic branch of the contact law ``law`` at clipped
    overlap δ = ``dd`` ≥ 0.

    POWER_LAW (the only law so far): k·δ^(n−1) in the form ``form`` of :func:`power_law_of`, k = n·a,
    m = n − 1.
    """
    power = power_law_of(form)

    @numba.njit(inline="always")
    def elastic(dd, k, m):
        return k * power(dd, m)

    return elastic


@numba.njit(inline="always")
def elastic_energy(loading, dd, law, n):
    """The elastic energy stored in a contact at δ = ``dd`` whose loading force is ``loading``.

    POWER_LAW: a·δⁿ = F_loading·δ/n (J = kN·mm).
    """
    return loading * dd / n


#: ``contact.damping`` as the kernels' compile-time constant.
NO_DAMPING, KUWABARA_KONO, LINEAR_DASHPOT = 0, 1, 2
DAMPING = {"none": NO_DAMPING, "kuwabara-kono": KUWABARA_KONO, "linear": LINEAR_DASHPOT}


@lru_cache(maxsize=None)
def contact_of(law: int, form: int, lossy: bool, correct: bool, damping: int):
    """``contact(d, k, p1, p2, phi, keep, m, floor, c, rate)`` → (F, δ, φ_new, F_loading) of one contact at
    overlap ``d`` (module docstring), for one combination of the kernels' compile-time constants.

    ``law`` (LAWS), ``form`` (:func:`law_form`), ``lossy`` (ω > 0), ``correct`` (the located switch's
    turn correction; False for the seed rule, or where the caller has checked that no contact turns) and
    ``damping`` (NO_DAMPING, KUWABARA_KONO, LINEAR_DASHPOT; never with lossy) are fixed here; the function
    takes ``k = n·a``, the contact's history (p1, p2, phi) (restitution.py; unused when lossless),
    ``keep = 1 − ω``, ``m = n − 1``, ``floor = open_below(n)``, the dashpot coefficient ``c`` and the rate
    ``rate`` = δ̇ (used only when damped). F_loading = k·δ^(n−1) is the elastic branch (potential
    F_loading·δ/n). The caller stores the new history (δ, p1, φ_new) when lossy.
    """
    elastic = elastic_force_of(law, form)
    rate_law = rate_law_of(form)

    @numba.njit(inline="always")
    def contact(d, k, p1, p2, phi, keep, m, floor, c, rate):
        dd = d if d > floor else 0.0
        loading = elastic(dd, k, m)
        f = loading
        new = phi
        if lossy:
            if correct:
                factor, new = located_factor(dd, p1, p2, phi, keep)
            else:
                factor = seed_factor(dd, p1, keep)
                new = factor
            f = loading * factor
        if damping == KUWABARA_KONO:
            f = max(loading + c * rate_law(dd, m) * rate, 0.0)
        elif damping == LINEAR_DASHPOT:
            f = max(loading + (c * rate if dd > 0.0 else 0.0), 0.0)
        return f, dd, new, loading

    return contact


@numba.njit(inline="always")
def table_omega(speed, tables, row):
    """ω(v) of a table: linear in ln v between the points, the end values beyond them (v ≤ 0: the first).

    ``tables[row]`` (K,) increasing ln v (v in mm/µs), ``tables[row + 1]`` (K,) ω; a table padded by
    repeating its last point reads the same. (The 2-D array and a row, not row views: a view read in
    the kernels' contact loop cost 70 ns per grain-step.)
    """
    last = tables.shape[1] - 1
    if speed <= 0.0:
        return tables[row + 1, 0]
    x = math.log(speed)
    if x <= tables[row, 0]:
        return tables[row + 1, 0]
    if x >= tables[row, last]:
        return tables[row + 1, last]
    j = 1
    while tables[row, j] < x:
        j += 1
    t = (x - tables[row, j - 1]) / (tables[row, j] - tables[row, j - 1])
    return tables[row + 1, j - 1] + t * (tables[row + 1, j] - tables[row + 1, j - 1])


@numba.njit(inline="always")
def turns(d, p1, phi, vmax, floor) -> bool:
    """True where a contact with ω(v) turns to unloading with a new v_c: its ω_c is to be read now.

    (δ clipped at the floor has not grown, it is closed, its branch factor was 1 (loading) and
    v_max > 0: not yet read; :func:`variable_contact_of`.) The caller then sets keep = 1 − ω(v_max)
    (:func:`table_omega`) and v_max = −v_max before calling :func:`variable_contact_of`'s function.
    """
    dd = d if d > floor else 0.0
    return (dd <= p1) & (dd > 0.0) & (phi == 1.0) & (vmax > 0.0)


@lru_cache(maxsize=None)
def variable_contact_of(law: int, form: int, correct: bool):
    """``variable_contact(d, k, p1, p2, phi, keep, vmax, inv_h, scale, m, floor)`` → (F, δ, φ_new,
    F_loading, keep, v_max) of one contact with ω(v) (module docstring).

    As :func:`contact_of`'s lossy, undamped contact, with this contact's own ``keep`` = 1 − ω_c (history
    H_KEEP) and ``vmax`` = ±v_c so far (H_VMAX, mm/µs); ``inv_h`` = 1/h of the current step (0 at the
    initial force evaluation: no speed is taken), ``scale`` = s_c. Where :func:`turns`, the caller
    has read keep = 1 − ω(v_max) from the contact's table and set v_max = −v_max first (the table
    is read by the caller, which holds the array: an array passed down into these inlined scalar
    functions cost ~70 ns per grain-step in reference counting). The caller stores the new
    history (δ, p1, φ_new, keep, v_max).

    The sign of ``vmax`` caches the table look-up: negative once ``keep`` has been read for |v_max|,
    positive when v_c has grown since. A closed contact that jitters about a constant overlap turns
    at almost every step; without the cache each turn would pay a logarithm (measured: 84 against
    3.6 ns per grain-step on N = 20). The numbers are the same: ω_c is a function of v_c alone.
    """
    contact = contact_of(law, form, True, correct, NO_DAMPING)

    @numba.njit(inline="always")
    def variable_contact(d, k, p1, p2, phi, keep, vmax, inv_h, scale, m, floor):
        dd = d if d > floor else 0.0
        if dd > p1:        # loading: the approach speed, its largest since closing
            speed = (dd - p1) * inv_h * scale
            if speed > abs(vmax):
                vmax = speed   # > 0: keep not yet read for it (< 0: keep is ω(|v_max|)'s, read at a turn)
        f, dd, new, loading = contact(dd, k, p1, p2, phi, keep, m, floor, 0.0, 0.0)
        if dd == 0.0:      # open: the next closing starts afresh
            vmax = 0.0
        return f, dd, new, loading, keep, vmax

    return variable_contact


# --------------------------------------------------------------------------
# Continuum-calibrated laws (contact.law = "continuum-elastic" | "continuum-plastic" | "continuum-plastic-rate")
#
# The compiled form of taperchain/model/contact_law.py (equations, units and sources there; the
# tables in taperchain/model/contact_tables.py). Per contact: K = (4/3)E*√R*, the finite-sphere
# coefficients c, c₂, the yield overlap δ_y, 1/V_y and the row of its master curve in ``curves``
# (three rows per curve: ln φ, ρ, μ at knots du apart in u = ln x) and of its yield factors in
# ``factors`` (r at knots ds apart in s = ln(v/V_y) from s0). Its history: δ_max, F_max, δ_p,
# 1/h(δ_max − δ_p), μ (and v_c, kept by the caller as for ω(v)). Nothing here is called by a kernel that
# does not ask for these laws.

#: Rows of a continuum-calibrated contact's history in the kernels (``previous``, (C_ROWS, N+1), history order):
#: δ at the previous force evaluation (mm), δ_max (mm), F_max (kN), δ_p (mm), 1/h(δ_max − δ_p), μ, v_c (mm/µs, the
#: largest (δ − δ_prev)/h since the contact closed, 0 while open), the work done on the contact so far
#: W = Σ ½(F + F_prev)·(δ − δ_prev) (J: stored and dissipated), F at the previous evaluation (kN), the yield
#: overlap δ_y·r(v_c)² at the current v_c (mm; 0: not yet read for it, :func:`dynamic_overlap` is read only on the
#: virgin curve), and v_c of the tail wall's contact when the first peak of its overlap is found (its column N
#: only: F_out, driver.py).
C_PREV, C_DMAX, C_FMAX, C_DP, C_IHMAX, C_MU, C_VC, C_WORK, C_FPREV, C_DY, C_PEAK_VC = range(11)
C_ROWS = 11


def continuum_history(contacts: int):
    """The history of ``contacts`` continuum contacts, all open and never loaded (μ = 1)."""
    import numpy as np

    history = np.zeros((C_ROWS, contacts))
    history[C_MU] = 1.0
    return history


@numba.njit(inline="always")
def corrected_hertz(d, k, c, c2):
    """K·h(δ) = K·(δ√δ·(1 + c₂δ) + c·δ²): Hertz with the finite-sphere correction (δ ≥ 0; c = c₂ = 0 is Hertz)."""
    s = math.sqrt(d)
    return k * (d * s * (1.0 + c2 * d) + c * d * d)


@numba.njit(inline="always")
def curve_at(x, curves, row, inv_du):
    """(ln φ, ρ, μ) of master curve ``row`` at x ≥ 1: linear in u = ln x between knots; ln φ extrapolated along
    its last segment beyond them, ρ and μ held (MasterCurve.phi, .residual_ratio, .exponent)."""
    last = curves.shape[1] - 1
    u = math.log(x) * inv_du
    j = int(u)
    if j > last - 1:
        j = last - 1
    t = u - j
    g = curves[row, j] + t * (curves[row, j + 1] - curves[row, j])
    if t > 1.0:
        t = 1.0
    rho = curves[row + 1, j] + t * (curves[row + 1, j + 1] - curves[row + 1, j])
    mu = curves[row + 2, j] + t * (curves[row + 2, j + 1] - curves[row + 2, j])
    return g, rho, mu


@numba.njit(inline="always")
def dynamic_overlap(dy, speed, inv_vy, factors, row, s0, inv_ds):
    """δ_y·r² with r = r(ln(v/V_y)) of ``factors[row]``: linear between the knots, the end values beyond them
    (MasterCurve.yield_factor); ``speed`` is the contact's v_c (mm/µs)."""
    if speed <= 0.0:
        r = factors[row, 0]
    else:
        k = (math.log(speed * inv_vy) - s0) * inv_ds
        last = factors.shape[1] - 1
        if k <= 0.0:
            r = factors[row, 0]
        elif k >= last:
            r = factors[row, last]
        else:
            j = int(k)
            r = factors[row, j] + (k - j) * (factors[row, j + 1] - factors[row, j])
    return dy * r * r


@numba.njit(inline="always")
def continuum_contact(d, k, c, c2, dy, dmax, fmax, dp, ihmax, mu, curves, row, inv_du, plastic):
    """(F, δ_max, F_max, δ_p, 1/h(δ_max − δ_p), μ) of one continuum-calibrated contact at overlap ``d`` (mm).

    ``plastic`` (a compile-time constant) False: the corrected Hertz law, no history used. True: virgin
    loading F = K·h(δ)·φ(δ/δ_y) at δ ≥ δ_max (φ = 1 at x ≤ 1), which sets δ_max, F_max, δ_p = max(ρ·δ_max, δ_p),
    μ; unloading and reloading F = F_max·(h(δ − δ_p)/h(δ_max − δ_p))^μ below δ_max (the elastic law while
    δ_p = 0); 0 at δ ≤ δ_p (open: the history is kept). ``dy`` is the contact's yield overlap at its v_c
    (:func:`dynamic_overlap`).
    """
    if not plastic:
        dd = d if d > 0.0 else 0.0
        return corrected_hertz(dd, k, c, c2), dmax, fmax, dp, ihmax, mu
    if d <= dp:
        return 0.0, dmax, fmax, dp, ihmax, mu
    if d >= dmax:
        f = corrected_hertz(d, k, c, c2)
        x = d / dy
        if x > 1.0:
            g, rho, mu = curve_at(x, curves, row, inv_du)
            f *= math.exp(g)
            p = rho * d
            if p > dp:
                dp = p
        if dp > 0.0:
            s = d - dp
            ihmax = 1.0 / (s * math.sqrt(s) * (1.0 + c2 * s) + c * s * s)
        return f, d, f, dp, ihmax, mu
    if dp == 0.0:
        return corrected_hertz(d, k, c, c2), dmax, fmax, dp, ihmax, mu
    s = d - dp
    ratio = (s * math.sqrt(s) * (1.0 + c2 * s) + c * s * s) * ihmax
    f = fmax * ratio if mu == 1.0 else fmax * ratio**mu   # (the plastic kernel: power.unit_power, within a few ulp)
    return f, dmax, fmax, dp, ihmax, mu


def continuum_arrays(curves: dict, width: int = 0):
    """The kernels' arrays of master curves {kind: MasterCurve} (taperchain/model/contact_tables.py):
    (curves (3·K, J): ln φ, ρ, μ of each kind; factors (K, L): r; {kind: (curve row, factor row)}; 1/du; 1/ds).

    Shorter curves are padded so that they read the same: ln φ along its last segment, ρ, μ and r held; every
    row is at least ``width`` knots long.
    Every curve must share du and ds (the fit's knot spacings).
    """
    import numpy as np

    kinds = list(curves)
    du = {curves[k].du for k in kinds}
    ds = {curves[k].ds for k in kinds}
    if len(du) != 1 or len(ds) != 1:
        raise ValueError("master curves with different knot spacings")
    J = max([curves[k].knots for k in kinds] + [width])
    L = max([len(curves[k].r) for k in kinds] + [width])
    out = np.zeros((3 * len(kinds), J))
    factors = np.zeros((len(kinds), L))
    rows = {}
    for i, k in enumerate(kinds):
        c = curves[k]
        n = c.knots
        g = np.asarray(c.ln_phi)
        out[3 * i, :n] = g
        out[3 * i, n:] = g[-1] + (g[-1] - g[-2]) * np.arange(1, J - n + 1)
        for row, values in ((3 * i + 1, c.rho), (3 * i + 2, c.mu)):
            out[row, :n] = values
            out[row, n:] = values[-1]
        factors[i, :len(c.r)] = c.r
        factors[i, len(c.r):] = c.r[-1]
        rows[k] = (3 * i, i)
    return out, factors, rows, 1.0 / du.pop(), 1.0 / ds.pop()
