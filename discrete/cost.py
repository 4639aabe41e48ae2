"""What a discrete run will cost, estimated before it starts.

Steps = simulated time / time step. The simulated time of an ``auto``
duration run is the time to the tail grain's first peaks, estimated as

    T ≈ C_T · Σ_stages t_c(m*_s, a_s, v₀),                                  C_T = 0.5,

the sum of the contact times (hertz.contact_time_us at the impact speed) of
the collisions that pass the pulse on from grain to grain. A grain much
lighter than both neighbours (mass < LIGHT × theirs: the interstitials of a
decorated chain) passes it on quasi-statically: its two contacts act as one
spring in series between the heavy neighbours,
a_eq = (Σ a_c^(−1/(n−1)))^(−(n−1)), with the heavy pair's reduced mass.
Measured against the real first-peak times (``taperchain bench --hard-cases``,
docs/hard_cases.md; tests/discrete/test_stepping_and_stability.py) the real
time is 0.74–1.17 of the estimate on lossless and lossy, simple, reversed and
decorated chains, q = 0 … 0.3, n = 2.5 … 10, N = 8 … 500. (Chains crushed
before their first peak, survey.py, take longer: there the estimate is short
by 2–2.5×, and the run stops at the crush anyway.)

A one- or two-body scene (a single impact, model/impact.py) runs its whole duration instead, an auto one
AUTO_DURATION_CONTACTS_PER_GRAIN contact times per body (problem.py), so that its contact opens and its
bodies part: its T is that duration.

The fixed step runs T/dt steps. The adaptive one (adaptive.py) runs about
C_A/fraction steps per stage of the pulse (each stage at its own contact
time), C_A = 2.5 (measured: 0.34–1.5 of it). Wall time = steps × grains × the
kernel's ns per grain-step on this project's 2-core test machine
(NS_PER_GRAIN_STEP, measured 1.2–3 ns for Hertz: an order of magnitude, not a
promise).

Units: µs, mg, kN, s, bytes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taperchain.model.chain import Chain
from taperchain.model.hertz import contact_time_us, peak_force_kN

from .timestep import contact_times_us

#: T ≈ C_T × Σ stage contact times (measured 0.37–0.61 on ordinary chains; module docstring).
TIME_FACTOR = 0.5
#: A grain lighter than this fraction of both neighbours passes the pulse on quasi-statically.
LIGHT = 0.1
#: Adaptive steps per stage ≈ ADAPTIVE_STEPS_PER_STAGE / fraction (measured on q = 0.2 … 0.3 chains).
ADAPTIVE_STEPS_PER_STAGE = 2.5
#: Kernel time per grain-step (ns): Hertz / other closed forms, general pow; ×LOSSY_FACTOR with ω > 0,
#: ×3 for yoshida4 (three force evaluations a step).
NS_PER_GRAIN_STEP = {"closed": 3.0, "pow": 12.0}
LOSSY_FACTOR = 2.0
#: × this for the kernel's contact law (contact_law.LAWS): the continuum-calibrated laws against Hertz on the
#: N = 20 bench chain (taperchain bench --part discrete: 0.96× and 6.23×, docs/contact_laws.md).
LAW_FACTOR = {"power": 1.0, "continuum-elastic": 1.0, "continuum-plastic": 6.2}
#: Recorded series above this many bytes are refused (outputs.interval_us).
MAX_RECORD_BYTES = 2 * 1024**3


@dataclass(frozen=True)
class Estimate:
    """A run's expected cost.

    t_us the simulated time, steps and grain_steps, wall_s the kernel time, record_bytes the
    recorded series (:func:`shortest_contact` says what sets the step).
    """

    t_us: float
    steps: float
    grain_steps: float
    wall_s: float
    record_bytes: float

    def describe(self) -> str:
        return f"about {self.steps:.2g} steps (≈ {_duration(self.wall_s)})"


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.2g} s"
    if seconds < 3600:
        return f"{seconds / 60:.2g} min"
    if seconds < 86400 * 2:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.2g} days"


def stage_times_us(chain: Chain, speed_mm_us: float, exponent: float) -> np.ndarray:
    """Contact time of each collision that passes the pulse on (light grains lumped; module docstring)."""
    m = chain.masses_mg
    a = chain.pair_strengths
    n = len(m)
    if n < 2:
        return np.zeros(0)
    light = np.zeros(n, dtype=bool)
    light[1:-1] = (m[1:-1] < LIGHT * m[:-2]) & (m[1:-1] < LIGHT * m[2:])
    heavy = np.flatnonzero(~light)
    left, right = heavy[:-1], heavy[1:]
    if light.any():   # springs in series between heavy neighbours
        compliance = np.concatenate(([0.0], np.cumsum(a ** (-1.0 / (exponent - 1.0)))))
        a_eq = (compliance[right] - compliance[left]) ** (-(exponent - 1.0))
    else:
        a_eq = a
    reduced = m[left] * m[right] / (m[left] + m[right])
    return np.asarray(contact_time_us(reduced, a_eq, speed_mm_us, exponent))


def first_peak_time_us(chain: Chain, speed_mm_us: float, exponent: float) -> float:
    """The estimated time to the tail grain's first peaks (module docstring)."""
    stages = stage_times_us(chain, speed_mm_us, exponent)
    if stages.size == 0:
        return 0.0
    return TIME_FACTOR * float(stages.sum())


def shortest_contact(chain: Chain, speed_mm_us: float, exponent: float) -> str:
    """Which contact sets the fixed step: its grains, radii and contact time."""
    times = contact_times_us(chain, speed_mm_us, exponent)
    if times.size == 0:
        return "no contact"
    i = int(np.argmin(times))
    n, r = chain.grains, chain.radii_mm
    pairs = n - 1
    if i < pairs:
        what = f"the contact of grains {i + 1}–{i + 2} (radii {r[i]:.3g} and {r[i + 1]:.3g} mm)"
    else:
        walls = [end for end in ("head", "tail") if chain.wall_strength(end) > 0.0]
        end = walls[i - pairs]
        grain = 1 if end == "head" else n
        what = f"the {end}-wall contact of grain {grain} (radius {r[grain - 1]:.3g} mm)"
    return f"{what}, contact time {times[i]:.3g} µs"


def ns_per_grain_step(exponent: float, *, lossy: bool, integrator: str, law: str = "power") -> float:
    closed = float(exponent) in (2.5, 2.0, 3.0)
    ns = NS_PER_GRAIN_STEP["closed" if closed else "pow"] * LAW_FACTOR[law]
    return ns * (LOSSY_FACTOR if lossy else 1.0) * (3.0 if integrator == "yoshida4" else 1.0)


def estimate(problem, *, recording: bool = False, record_columns: int = 0) -> Estimate:
    """The cost of a :class:`~discrete.problem.ChainProblem` (fixed or adaptive)."""
    chain, dt = problem.chain, problem.dt_us
    # the kernel stops at the first peaks when the run does, or when it records nothing (driver.kernel_spec); a
    # single impact always records its bodies' velocities and force (solver.FixedRecords) and runs its duration
    if problem.stop_at_peaks or not (recording or problem.single_impact):
        t_peak = first_peak_time_us(chain, problem.v0_mm_us, problem.exponent)
        t = min(problem.duration_us, t_peak) if t_peak > 0 else problem.duration_us
    else:
        t = problem.duration_us
    if problem.stepping == "adaptive":
        stages = max(chain.grains - 1, 1)
        steps = min(ADAPTIVE_STEPS_PER_STAGE / problem.fraction * stages, t / dt)
        rows = steps * problem.fraction * 20.0
    else:
        steps = t / dt
        rows = (problem.steps // max(1, int(round(problem.interval_us / dt))) + 1) if recording else 0
    grain_steps = steps * chain.grains
    wall = grain_steps * 1e-9 * ns_per_grain_step(problem.exponent, lossy=problem.lossy,
                                                  integrator=problem.integrator, law=getattr(problem, "law", "power"))
    return Estimate(t_us=t, steps=float(math.ceil(steps)), grain_steps=grain_steps, wall_s=wall,
                    record_bytes=8.0 * rows * max(record_columns, 1) if recording else 0.0)


#: Sweeps send chains whose crush ratio exceeds this through the single-chain solver, which watches for
#: grains passing through each other (survey.py). Measured (docs/hard_cases.md): the smallest ratio at which
#: grains did pass through each other is 1.85 (q = 0.3, N = 14); chains up to 19.7 did not.
CRUSH_SCREEN = 0.5


def crush_ratio(chain: Chain, speed_mm_us: float, exponent: float) -> float:
    """Largest quasi-static overlap / (R_i + R_i+1) if every contact carried the head pair's peak force.

    F = n·a₀·δ₀^(n−1) of the first collision at the impact speed; each contact c would then overlap
    δ_c = (F/(n·a_c))^(1/(n−1)). A screen, not a verdict (the run itself says whether grains pass
    through each other): the real overlaps are 0.1–0.5 of it where measured.
    """
    if chain.grains < 2:
        return 0.0
    m = chain.masses_mg
    a = chain.pair_strengths
    force = peak_force_kN(m[0] * m[1] / (m[0] + m[1]), float(a[0]), speed_mm_us, exponent)
    overlap = (force / (exponent * a)) ** (1.0 / (exponent - 1.0))
    r = chain.radii_mm
    return float(np.max(overlap / (r[:-1] + r[1:])))
