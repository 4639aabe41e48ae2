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
  of the shortest contact time (every contact sampled at least 20 times).

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from taperchain.errors import SceneError
from taperchain.model.chain import Chain
from taperchain.model.scene import SERIES_DISCRETE, Scene, chain_of
from taperchain.model.units import mm_us

from .timestep import auto_timestep_us, contact_times_us, stability_limit_us

#: With ``run.duration_us = "auto"`` a run gives up on the first peaks after
#: this many (largest) contact times per grain.
AUTO_DURATION_CONTACTS_PER_GRAIN = 40.0
#: The ``auto`` sampling interval: this fraction of the shortest contact time.
AUTO_INTERVAL_CONTACT_FRACTION = 0.05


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

    @property
    def lossy(self) -> bool:
        return self.restitution > 0.0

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


def problem_of(scene: Scene) -> ChainProblem:
    """The scene as a :class:`ChainProblem` (checked; every auto resolved)."""
    check(scene)
    chain = chain_of(scene)
    n = scene.contact.exponent
    v0 = mm_us(scene.impact.velocity_m_s)
    limit = stability_limit_us(chain, v0, n)
    if scene.run.timestep_us is None:
        dt = auto_timestep_us(chain, v0, n, scene.run.contact_time_fraction)
    else:
        dt = float(scene.run.timestep_us)
        if dt > limit:
            raise SceneError("run.timestep_us", f"{dt:g} µs is too large to be stable: must be ≤ {limit:.4g} µs "
                                                "(a tenth of the shortest contact time)")
    times = contact_times_us(chain, v0, n)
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
    return ChainProblem(chain=chain, exponent=float(n), restitution=scene.contact.restitution,
                        switch=scene.contact.unloading_switch, integrator=scene.run.integrator, v0_mm_us=v0,
                        dt_us=dt, duration_us=duration, steps=steps, stop_at_peaks=scene.run.duration_us is None, interval_us=interval)
