"""The discrete solver's translation of a scene: everything its kernels need, typed.

This is the only place in ``discrete/`` that reads a :class:`Scene`; below it
the kernels and their orchestration see a :class:`ChainProblem` and plain
arrays. The translation resolves every ``auto``:

- the time step: ``run.timestep_us``, or ``run.contact_time_fraction`` of the
  shortest Hertz contact time (timestep.py); a step above a tenth of it is
  refused;
- the duration: ``run.duration_us``, or ``auto`` = until the first-peak
  observables are known, capped at AUTO_DURATION_CONTACTS_PER_GRAIN longest
  contact times per grain;
- the sampling interval of recorded series: ``outputs.interval_us``, or 1/20
  of the shortest contact time (every contact sampled at least 20 times);
- the features a scene may ask for (docs/discrete_features.md): the static
  state under ``walls.preload_kN`` (preload.py), the dashpot of
  ``contact.damping`` per contact (contact_law.py), and whether a contact
  beyond the nearest neighbour could close (gaps.py: only then is it watched).

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taperchain.errors import SceneError
from taperchain.model.chain import Chain
from taperchain.model.scene import DAMPING_COEFFICIENT, SERIES_DISCRETE, Scene, chain_of
from taperchain.model.units import mm_us

from . import gaps
from .preload import contact_strengths, preloaded, static_overlap_mm
from .timestep import auto_timestep_us, cascade_speeds, contact_times_us, stability_limit_us

#: With ``run.duration_us = "auto"`` a run gives up on the first peaks after
#: this many (largest) contact times per grain.
AUTO_DURATION_CONTACTS_PER_GRAIN = 40.0
#: The ``auto`` sampling interval: this fraction of the shortest contact time.
AUTO_INTERVAL_CONTACT_FRACTION = 0.05
#: A dashpot must relax no faster than over this many time steps (else it is refused).
DASHPOT_STEPS = 10.0


@dataclass(frozen=True)
class ChainProblem:
    """A discrete run, ready for the kernels.

    chain : geometry, material and walls.
    exponent : n of V = a·δⁿ.
    restitution : Walton–Braun ω (0 = elastic).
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

    @property
    def lossy(self) -> bool:
        return self.restitution > 0.0

    @property
    def dissipative(self) -> bool:
        """Energy leaves the chain (Walton–Braun ω or a dashpot): no energy error is kept."""
        return self.lossy or self.damping != "none"

    @property
    def ke_in_J(self) -> float:
        return 0.5 * self.chain.masses_mg[0] * self.v0_mm_us**2


def check(scene: Scene) -> None:
    """Refuse scenes the discrete kernels cannot run (one-line SceneErrors)."""
    if scene.run.integrator == "yoshida4" and scene.contact.restitution > 0:
        raise SceneError("run.integrator", "yoshida4 takes only contact.restitution = 0 (its backward sub-step "
                                           "would flip the loading/unloading test); use verlet")
    bad = [s for s in scene.outputs.series if s not in SERIES_DISCRETE]
    if bad:
        raise SceneError("outputs.series", f"{bad[0]!r} is not a series of the discrete solver; allowed: "
                                           f"{', '.join(SERIES_DISCRETE)}")
    c, w = scene.contact, scene.walls
    if c.damping != "none":
        if c.restitution > 0:
            raise SceneError("contact.damping", f'"{c.damping}" replaces Walton–Braun: set contact.restitution = 0 '
                                                "(one loss model per contact)")
        if scene.run.integrator == "yoshida4":
            raise SceneError("run.integrator", "yoshida4 takes no contact.damping (its backward sub-step runs a "
                                               "dashpot in reverse); use verlet")
        if c.damping == "kuwabara-kono" and c.exponent < 2.0:
            raise SceneError("contact.damping", f'"kuwabara-kono" needs contact.exponent ≥ 2 (its δ^(n−2) diverges '
                                                f"at first touch; got {c.exponent:g})")
    if w.preload_kN > 0 and c.restitution > 0:
        raise SceneError("walls.preload_kN", "cannot be combined with contact.restitution > 0: Walton–Braun's "
                                             "(1 − ω)·F jumps by ω·F0 at every turn of a preloaded contact, however "
                                             "small the pulse; use contact.damping")


def problem_of(scene: Scene) -> ChainProblem:
    """The scene as a :class:`ChainProblem` (checked; every auto resolved)."""
    check(scene)
    chain = chain_of(scene)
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
    if scene.contact.damping != "none":
        features |= {"damping": scene.contact.damping,
                     "dashpots": _dashpots(scene, chain, float(n), v0, dt, f0)}
    ke_in = 0.5 * chain.masses_mg[0] * v0**2
    watch = gaps.may_close(chain, float(n), ke_in + features.get("static_energy_J", 0.0))
    return ChainProblem(chain=chain, exponent=float(n), restitution=scene.contact.restitution,
                        switch=scene.contact.unloading_switch, integrator=scene.run.integrator, v0_mm_us=v0,
                        dt_us=dt, duration_us=duration, steps=steps, stop_at_peaks=scene.run.duration_us is None,
                        interval_us=interval, watch_gaps=watch, **features)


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
