"""The discrete solver's translation of a scene: everything its kernels need, typed.

This is the only place in ``discrete/`` that reads a :class:`Scene`; below it
the kernels and their orchestration see a :class:`ChainProblem` and plain
arrays. The translation resolves every ``auto``:

- the time step: ``run.timestep_us``, or ``run.contact_time_fraction`` of the
  shortest Hertz contact time (timestep.py); a step above a tenth of it is
  refused;
- the duration: ``run.duration_us``, or ``auto`` = until the first-peak
  observables are known, capped at AUTO_DURATION_CONTACTS_PER_GRAIN longest
  contact times per grain (a one- or two-body scene runs to that cap: its
  impact observables, model/impact.py, need the contact open and the bodies
  apart);
- the sampling interval of recorded series: ``outputs.interval_us``, or 1/20
  of the shortest contact time (every contact sampled at least 20 times);
- the features a scene may ask for (docs/discrete_features.md): the static
  state under ``walls.preload_kN`` (preload.py), the dashpot of
  ``contact.damping`` per contact (contact_law.py), and whether a contact
  beyond the nearest neighbour could close (gaps.py: only then is it watched).

It also refuses, up front and with the reason, what cannot run well: radii
spanning more than MIN_RADIUS_RATIO (the masses, ∝ r³, leave the range where
double precision holds a chain), and any run whose estimated step count
(cost.py) exceeds ``run.max_steps``: the message says which contact sets the
step, its size and contact time, the estimated steps and time, and what
would be cheap (``run.stepping = "adaptive"``, fewer grains, a smaller taper).

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from taperchain.errors import SceneError
from taperchain.model.chain import Chain
from taperchain.model.impact import is_impact
from taperchain.model.restitution import RestitutionTable, calibrated, speed_scales
from taperchain.model.scene import DAMPING_COEFFICIENT, SERIES_DISCRETE, Scene, chain_of
from taperchain.model.units import mm_us

from . import gaps
from .continuum import KERNEL_LAW, ContinuumLaw, continuum_law
from .cost import crush_ratio, estimate, shortest_contact
from .preload import contact_strengths, preloaded, static_overlap_mm
from .timestep import auto_timestep_us, cascade_speeds, contact_times_us, stability_limit_us

#: With ``run.duration_us = "auto"`` a run gives up on the first peaks after
#: this many (largest) contact times per grain.
AUTO_DURATION_CONTACTS_PER_GRAIN = 40.0
#: The ``auto`` sampling interval: this fraction of the shortest contact time.
AUTO_INTERVAL_CONTACT_FRACTION = 0.05
#: A dashpot must relax no faster than over this many time steps (else it is refused).
DASHPOT_STEPS = 10.0
#: Radii may span at most this ratio (smallest / largest): below it masses ∝ r³ fall under 1e-90 of
#: the head's and accelerations, steps and energies leave the range double precision keeps meaningful.
MIN_RADIUS_RATIO = 1.0e-30


@dataclass(frozen=True)
class ChainProblem:
    """A discrete run, ready for the kernels.

    chain : geometry, material and walls.
    exponent : n of V = a·δⁿ.
    restitution : Walton–Braun ω (0 = elastic; 0 also with an ω(v) law, which ``omega_tables`` holds).
    switch : "located" or "seed" (restitution.py).
    integrator : "verlet" or "yoshida4".
    v0_mm_us : the head grain's initial speed.
    dt_us : time step.
    duration_us : the run's duration (of an auto run: its cap).
    steps : steps of dt_us covering the duration.
    stop_at_peaks : stop once the first-peak observables are known (auto duration).
    interval_us : sampling interval of recorded series.
    preload_kN : the static force F0 every contact carries at t = 0 (0: none).
    u0_mm : (N,) initial displacements (the static state under F0; zeros without).
    tail_offset_mm : Δ, how far the tail wall has moved in under F0.
    static_energy_J : the elastic energy stored at t = 0.
    damping : contact.damping ("none", "kuwabara-kono", "linear").
    dashpots : (N+1,) each contact's dashpot coefficient in the kernels' history order (pairs, head
        wall, tail wall): (n − 1)·k·A for Kuwabara–Kono, γ for linear; None undamped.
    watch_gaps : whether a contact beyond the nearest neighbour could close (gaps.may_close).
    stepping : "fixed" (dt_us throughout) or "adaptive" (powers of two of dt_us, adaptive.py).
    fraction : run.contact_time_fraction (the adaptive step's fraction of the active contact time).
    max_steps : the run's step budget (run.max_steps).
    stop_crossing : stop when grains pass through each other (run.pass_through = "stop", survey.py).
    restitution_law : "constant", or contact.restitution's "fem-calibrated" | "table" (ω(v)).
    omega_tables : (4, K) ln v (v in mm/µs) and ω of the grain–grain table, then of the grain–wall
        table (:func:`omega_tables`); None for a constant ω.
    speed_scales : (N+1,) each contact's speed scale s_c in history order (model/restitution.py).
    restitution_sources : where the two tables came from (files, or "scene").
    law : the kernel's contact law (contact_law.LAWS): "power" (F = n·a·δ^(n−1), contact.law = "hertz"),
        "continuum-elastic" or "continuum-plastic" (continuum.KERNEL_LAW of contact.law).
    continuum : the continuum-calibrated law's per-contact arrays (continuum.py); None for "power".
    """

    chain: Chain
    exponent: float
    restitution: float
    switch: str
    integrator: str
    v0_mm_us: float
    dt_us: float
    duration_us: float
    steps: int
    stop_at_peaks: bool
    interval_us: float
    preload_kN: float = 0.0
    u0_mm: np.ndarray | None = None
    tail_offset_mm: float = 0.0
    static_energy_J: float = 0.0
    damping: str = "none"
    dashpots: np.ndarray | None = None
    watch_gaps: bool = False
    stepping: str = "fixed"
    fraction: float = 1.0 / 1500.0
    max_steps: int = 1_000_000_000
    stop_crossing: bool = True
    restitution_law: str = "constant"
    omega_tables: np.ndarray | None = None
    speed_scales: np.ndarray | None = None
    restitution_sources: tuple = ()
    law: str = "power"
    continuum: ContinuumLaw | None = None

    @property
    def single_impact(self) -> bool:
        """Whether the run has impact observables (:func:`single_impact`)."""
        return single_impact(self.chain.grains, self.preload_kN)

    @property
    def contact_law(self) -> str:
        """contact.law of the scene ("hertz" or a continuum-* law)."""
        return "hertz" if self.continuum is None else self.continuum.name

    @property
    def power_law(self) -> bool:
        """Every contact follows a·δⁿ (the potential the stability survey and the energy of a state use)."""
        return self.continuum is None

    @property
    def lossy(self) -> bool:
        return self.restitution > 0.0 or self.variable

    @property
    def variable(self) -> bool:
        """ω(v) per contact (contact.restitution = "fem-calibrated" | "table")."""
        return self.omega_tables is not None

    @property
    def dissipative(self) -> bool:
        """Energy leaves the chain (Walton–Braun ω, a dashpot, a plastic contact law). Kept for Walton–Braun and the
        dashpots: no energy error; a continuum-plastic chain's account counts the work done on its contacts
        (driver.final_energy)."""
        return self.lossy or self.damping != "none" or (self.continuum is not None and self.continuum.plastic)

    @property
    def ke_in_J(self) -> float:
        return 0.5 * self.chain.masses_mg[0] * self.v0_mm_us**2


def check(scene: Scene) -> None:
    """Refuse scenes the discrete kernels cannot run (one-line SceneErrors)."""
    if scene.run.integrator == "yoshida4" and scene.contact.lossy:
        raise SceneError("run.integrator", "yoshida4 takes only contact.restitution = 0 (its backward sub-step "
                                           "would flip the loading/unloading test); use verlet")
    bad = [s for s in scene.outputs.series if s not in SERIES_DISCRETE]
    if bad:
        raise SceneError("outputs.series", f"{bad[0]!r} is not a series of the discrete solver; allowed: "
                                           f"{', '.join(SERIES_DISCRETE)}")
    c, w = scene.contact, scene.walls
    if c.law != "hertz":
        if scene.run.stepping == "adaptive":
            raise SceneError("contact.law", f'"{c.law}" is not in the adaptive stepper yet (issue 22): use '
                                            'run.stepping = "fixed"')
        if scene.run.integrator == "yoshida4" and KERNEL_LAW[c.law] == "continuum-plastic":
            raise SceneError("run.integrator", f'yoshida4 takes no plastic contact.law (its backward sub-step would '
                                               f'unload "{c.law}"\'s contacts); use verlet')
    if c.damping != "none":
        if c.lossy:
            raise SceneError("contact.damping", f'"{c.damping}" replaces Walton–Braun: set contact.restitution = 0 '
                                                "(one loss model per contact)")
        if scene.run.integrator == "yoshida4":
            raise SceneError("run.integrator", "yoshida4 takes no contact.damping (its backward sub-step runs a "
                                               "dashpot in reverse); use verlet")
        if c.damping == "kuwabara-kono" and c.exponent < 2.0:
            raise SceneError("contact.damping", f'"kuwabara-kono" needs contact.exponent ≥ 2 (its δ^(n−2) diverges '
                                                f"at first touch; got {c.exponent:g})")
    if w.preload_kN > 0 and c.lossy:
        raise SceneError("walls.preload_kN", "cannot be combined with contact.restitution > 0: Walton–Braun's "
                                             "(1 − ω)·F jumps by ω·F0 at every turn of a preloaded contact, however "
                                             "small the pulse; use contact.damping")
    if scene.run.stepping == "adaptive":
        for path, on in (("walls.preload_kN", scene.walls.preload_kN > 0), ("contact.damping", c.damping != "none")):
            if on:
                raise SceneError(path, 'is not available with run.stepping = "adaptive" yet; use the fixed step')
    if scene.run.stepping == "adaptive" and "outputs.interval_us" in scene.explicit:
        raise SceneError("outputs.interval_us", 'not used with run.stepping = "adaptive": its series are sampled '
                                                "every 1/20 of the shortest active contact time (t_us gives each "
                                                "row's time); remove the key")


def single_impact(grains: int, preload_kN: float) -> bool:
    """One or two grains (model/impact.py) not under a preload (every contact is closed at rest then: no
    single impact to time): the run records and reports its impact observables."""
    return is_impact(grains) and preload_kN == 0.0


@lru_cache(maxsize=4096)
def problem_of(scene: Scene) -> ChainProblem:
    """The scene as a :class:`ChainProblem` (checked; every auto resolved; refused when too costly).

    Cached per scene (scenes and problems are frozen): a sweep asks for each point's several times.
    """
    problem = translate(scene)
    refuse_if_costly(scene, problem)
    return problem


def translate(scene: Scene) -> ChainProblem:
    """The scene as a :class:`ChainProblem`, without the cost check."""
    check(scene)
    chain = chain_of(scene)
    _check_radii(scene, chain)
    n = scene.contact.exponent
    v0 = mm_us(scene.impact.velocity_m_s)
    f0 = scene.walls.preload_kN
    limit = stability_limit_us(chain, v0, n, f0)
    if scene.run.timestep_us is None:
        dt = auto_timestep_us(chain, v0, n, scene.run.contact_time_fraction, f0)
    else:
        dt = float(scene.run.timestep_us)
        if dt > limit:
            raise SceneError("run.timestep_us", f"{dt:g} µs is too large to be stable: must be ≤ {limit:.4g} µs "
                                                "(a tenth of the shortest contact time)")
    times = contact_times_us(chain, v0, n, f0)
    if scene.run.duration_us is None:
        t_c = float(times.max()) if times.size else 1.0
        duration = AUTO_DURATION_CONTACTS_PER_GRAIN * max(chain.grains, 1) * t_c
    else:
        duration = float(scene.run.duration_us)
    _check_scales(scene, dt, duration)
    steps = max(1, int(math.ceil(duration / dt - 1e-9)))
    if scene.outputs.interval_us is None:
        interval = AUTO_INTERVAL_CONTACT_FRACTION * float(times.min()) if times.size else steps * dt / 2000.0
    else:
        interval = float(scene.outputs.interval_us)
    features = {}
    if f0 > 0.0:
        state = _static_state(chain, float(n), f0)
        features |= {"preload_kN": f0, "u0_mm": state.u_mm, "tail_offset_mm": state.tail_offset_mm,
                     "static_energy_J": state.energy_J}
    if isinstance(scene.contact.restitution, str):
        features |= _restitution_law(scene, chain, float(n))
    if scene.contact.damping != "none":
        features |= {"damping": scene.contact.damping,
                     "dashpots": _dashpots(scene, chain, float(n), v0, dt, f0)}
    ke_in = 0.5 * chain.masses_mg[0] * v0**2
    # watched only where a gap could close, and only when a breakdown stops the run (run.pass_through)
    watch = scene.run.pass_through == "stop" and gaps.may_close(chain, float(n), ke_in + features.get("static_energy_J", 0.0))
    if scene.contact.law != "hertz":
        law = continuum_law(chain, scene.contact.law)
        features |= {"law": law.kernel_law, "continuum": law}
    omega = scene.contact.restitution if not isinstance(scene.contact.restitution, str) else 0.0
    # an auto run stops at the first peaks, but a single impact (model/impact.py) runs its cap of
    # AUTO_DURATION_CONTACTS_PER_GRAIN contact times per grain: its contact must open and its bodies part
    auto_stop = scene.run.duration_us is None and not single_impact(chain.grains, f0)
    return ChainProblem(chain=chain, exponent=float(n), restitution=omega,
                        switch=scene.contact.unloading_switch, integrator=scene.run.integrator, v0_mm_us=v0,
                        dt_us=dt, duration_us=duration, steps=steps, stop_at_peaks=auto_stop,
                        interval_us=interval, watch_gaps=watch, stepping=scene.run.stepping,
                        fraction=scene.run.contact_time_fraction, max_steps=scene.run.max_steps,
                        stop_crossing=scene.run.pass_through == "stop", **features)


def omega_tables(pair: RestitutionTable, wall: RestitutionTable) -> np.ndarray:
    """(4, K) the kernels' tables: ln v (v in mm/µs) and ω = 1 − e² of ``pair``, then of ``wall``; the shorter
    padded by repeating its last point (contact_law.table_omega reads it the same)."""
    size = max(len(pair.speeds_m_s), len(wall.speeds_m_s))
    rows = []
    for table in (pair, wall):
        log_v = np.log(mm_us(np.asarray(table.speeds_m_s)))
        omega = table.omega
        pad = size - len(log_v)
        rows += [np.concatenate((log_v, np.repeat(log_v[-1:], pad))), np.concatenate((omega, np.repeat(omega[-1:], pad)))]
    return np.array(rows)


def _restitution_law(scene: Scene, chain: Chain, exponent: float) -> dict:
    """The ω(v) law of contact.restitution = "fem-calibrated" | "table" (model/restitution.py)."""
    c = scene.contact
    if c.restitution == "fem-calibrated":
        if exponent != 2.5:
            raise SceneError("contact.restitution", f'"fem-calibrated" tables are measured on Hertz contacts: needs '
                                                    f"contact.exponent = 2.5 (got {exponent:g})")
        changed = sorted(p for p in scene.explicit if p.startswith("material."))
        if changed:
            raise SceneError("contact.restitution", f'"fem-calibrated" tables are for {scene.chain.material}\'s own '
                                                    f"constants: remove {changed[0]} or give a contact.restitution_table")
        tables = calibrated(scene.chain.material, c.calibration_hardening)
        pair, wall = tables["sphere_sphere"], tables["sphere_wall"]
        scales = speed_scales(chain, "calibrated")
    else:
        pair = wall = RestitutionTable.of(c.restitution_table)
        scales = speed_scales(chain, "scene")
    return {"restitution_law": c.restitution, "omega_tables": omega_tables(pair, wall), "speed_scales": scales,
            "restitution_sources": (pair.source, wall.source)}


def _static_state(chain: Chain, exponent: float, force_kN: float):
    """The static state under F0 (preload.py), refused where it already squeezes a grain to nothing."""
    state = preloaded(chain, exponent, force_kN)
    squeeze = state.overlaps_mm[:-1] + state.overlaps_mm[1:]
    worst = int(np.argmax(squeeze / (2.0 * chain.radii_mm)))
    if squeeze[worst] >= 2.0 * chain.radii_mm[worst]:
        raise SceneError("walls.preload_kN", f"{force_kN:g} kN squeezes grain {worst + 1} to nothing at rest "
                                             f"(its two static overlaps sum to {squeeze[worst]:.4g} mm, its "
                                             f"diameter is {2 * chain.radii_mm[worst]:.4g} mm)")
    return state


def _dashpots(scene: Scene, chain: Chain, exponent: float, v0: float, dt: float, f0: float) -> np.ndarray:
    """(N+1,) dashpot coefficients (history order: pairs, head wall, tail wall); refused if too stiff for dt.

    The dashpot of a contact of reduced mass m* relaxes in τ = m*/c_eff, c_eff
    its coefficient at the contact's largest overlap (the isolated collision
    at the chain's top speed, or the static overlap under F0 if larger);
    τ must span DASHPOT_STEPS steps of dt, or the explicit step is unstable.
    """
    kind = scene.contact.damping
    path = DAMPING_COEFFICIENT[kind]
    value = scene.get(path)
    a = contact_strengths(chain)            # head wall, pairs, tail wall
    m = chain.masses_mg
    mass = np.concatenate(([m[0]], m[:-1] * m[1:] / (m[:-1] + m[1:]), [m[-1]]))
    if kind == "kuwabara-kono":
        c = (exponent - 1.0) * exponent * a * value
        top = max(v0, float(np.max(cascade_speeds(m, v0))))
        reach = (mass * top**2 / (2.0 * np.where(a > 0, a, 1.0))) ** (1.0 / exponent)
        if f0 > 0.0:
            reach = np.maximum(reach, static_overlap_mm(f0, np.where(a > 0, a, 1.0), exponent))
        effective = c * reach ** (exponent - 2.0)
        unit = "µs"
    else:
        c = np.where(a > 0.0, value, 0.0)
        effective = c
        unit = "kg/s"
    tau = np.where(effective > 0.0, mass / np.where(effective > 0.0, effective, 1.0), np.inf)
    worst = int(np.argmin(tau))
    if tau[worst] < DASHPOT_STEPS * dt:
        factor = tau[worst] / (DASHPOT_STEPS * dt)
        raise SceneError(path, f"{value:g} {unit} is too stiff a dashpot for the time step {dt:.4g} µs (it relaxes "
                               f"contact motion in {tau[worst]:.3g} µs, under {DASHPOT_STEPS:g} steps): must be ≤ "
                               f"{value * factor:.4g} {unit}, or set a smaller run.timestep_us")
    return np.concatenate((c[1:-1], c[:1], c[-1:]))   # history order: pairs, head wall, tail wall


#: The keys that set a run's time scales, named when they leave double precision (_check_scales).
SCALE_KEYS = ("chain.head_radius_mm", "chain.radii_mm", "material.E_GPa", "material.density_kg_m3",
              "impact.velocity_m_s", "run.contact_time_fraction", "run.timestep_us", "run.duration_us")


def _check_scales(scene: Scene, dt_us: float, duration_us: float) -> None:
    """SceneError unless the step and the step count are finite, positive numbers: radii, moduli, densities or
    speeds near the ends of double precision (each in its range) can make the contact time 0, inf or NaN. It
    names the key the user set that is furthest, in decades, from its default."""
    if dt_us > 0.0 and math.isfinite(dt_us) and math.isfinite(duration_us / dt_us):
        return
    from taperchain.model.scene import SECTIONS

    def decades(path: str) -> float:
        section, name = path.split(".")
        value, default = scene.get(path), SECTIONS[section].__dataclass_fields__[name].default
        value = min(value) if isinstance(value, tuple) else value
        default = 1.0 if not isinstance(default, (int, float)) or not default else default
        return abs(math.log10(value) - math.log10(default)) if 0.0 < value < math.inf else math.inf

    given = [p for p in SCALE_KEYS if p in scene.explicit] or ["chain.head_radius_mm"]
    key = max(given, key=decades)
    raise SceneError(key, f"= {scene.get(key)!r} puts the time step at {dt_us:.3g} µs for {duration_us:.3g} µs: "
                          "beyond what double precision resolves (radii, moduli, densities, speeds and steps near "
                          "its ends, even within their ranges)")


def _check_radii(scene: Scene, chain: Chain) -> None:
    r = chain.radii_mm
    ratio = float(r.min() / r.max())
    if not ratio >= MIN_RADIUS_RATIO:
        key = "chain.radii_mm" if scene.chain.kind == "custom" else "chain.taper"
        fits = ""
        if scene.chain.kind == "simple" and scene.chain.taper > 0:
            grains = 1 + int(math.log(MIN_RADIUS_RATIO) / math.log(1.0 - scene.chain.taper))
            fits = f"; at q = {scene.chain.taper:g} at most {grains} grains fit"
        raise SceneError(key, f"the radii span {r.max():.3g} mm to {r.min():.3g} mm (ratio {ratio:.2g}, below "
                              f"{MIN_RADIUS_RATIO:g}): the masses ∝ r³ leave the range double precision keeps "
                              f"meaningful{fits}")


def refuse_if_costly(scene: Scene, problem: ChainProblem) -> None:
    """SceneError naming run.max_steps when the estimated steps exceed it (cost.py; module docstring)."""
    cost = estimate(problem)
    if cost.steps <= problem.max_steps:
        return
    stepping = problem.stepping
    if stepping == "fixed":
        limit = shortest_contact(problem.chain, problem.v0_mm_us, problem.exponent)
        until = (f"the first tail peak is expected after ≈ {cost.t_us:.3g} µs" if cost.t_us < problem.duration_us
                 else f"it runs its whole duration, {cost.t_us:.3g} µs (run.duration_us"
                      + (", auto: a single impact's bodies must part)" if problem.single_impact else ")"))
        why = (f"the fixed step {problem.dt_us:.3g} µs is {problem.fraction:.3g} of the shortest contact time, "
               f"{limit}, and {until}")
    else:
        why = (f"the adaptive step is {problem.fraction:.3g} of each active contact time, for ≈ {cost.t_us:.3g} µs "
               f"over {problem.chain.grains} grains")
    crush = crush_ratio(problem.chain, problem.v0_mm_us, problem.exponent)
    warning = ""
    if crush > 1.0:
        warning = (f"; note: the head's peak force would overlap its smallest contacts by {crush:.2g}× their radii "
                   "(measured: tails were crushed from 1.85× on, none held above 20×; docs/hard_cases.md)")
    raise SceneError("run.max_steps", f"this run needs {cost.describe()}, more than run.max_steps = "
                                      f"{problem.max_steps:.3g}: {why}; cheaper: {_cheaper(scene, problem)}{warning}")


def _fits(scene: Scene, **changes) -> bool:
    try:
        trial = translate(scene.replace(**changes))
    except SceneError:
        return False
    return estimate(trial).steps <= trial.max_steps


def _cheaper(scene: Scene, problem: ChainProblem) -> str:
    """What would bring the run within run.max_steps (the refusal's suggestion)."""
    options = []
    if problem.stepping == "fixed":
        adaptive = translate(scene.replace(**{"run.stepping": "adaptive"}))
        cost = estimate(adaptive)
        if cost.steps <= problem.max_steps:
            options.append(f'run.stepping = "adaptive" ({cost.describe()}, unless the tail is crushed first: '
                           "it stops and says so)")
    c = scene.chain
    if c.kind in ("simple", "decorated") and c.grains > 3:
        sizes = list(range(3 if c.kind == "decorated" else 2, c.grains, 2 if c.kind == "decorated" else 1))
        low, high = -1, len(sizes)  # bisection for the largest N that fits
        while high - low > 1:
            mid = (low + high) // 2
            if _fits(scene, **{"chain.grains": sizes[mid]}):
                low = mid
            else:
                high = mid
        if low >= 0:
            options.append(f"chain.grains ≤ {sizes[low]}")
    if c.kind == "simple" and c.taper > 0:
        low, high = 0.0, c.taper
        if _fits(scene, **{"chain.taper": 0.0}):
            for _ in range(30):
                mid = 0.5 * (low + high)
                if _fits(scene, **{"chain.taper": mid}):
                    low = mid
                else:
                    high = mid
            options.append(f"chain.taper ≤ {math.floor(low * 1000) / 1000:g}")
    options.append("a larger run.contact_time_fraction or run.max_steps")
    return ", or ".join(options)
