"""Run one scene with the discrete Hertz-chain solver.

    >>> from taperchain.scene import load_scene
    >>> result = solve(load_scene(overrides=["chain.grains=20", "chain.taper=0"]))
    >>> round(result.E_K, 4)
    0.3554

The orchestration is plain Python: build the chain, pick the time step,
compile the kernel the scene needs (kernel.py), run it in chunks (progress,
Ctrl-C safe) and refine the first-peak observables (observables.py).

Units inside: mm, µs, mg, kN, J; outputs say theirs in their names.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from taperchain.errors import SceneError
from taperchain.scene import Scene, chain_of

from . import kernel as K
from .chain import Chain
from .observables import PEAK_THRESHOLD, refine_peaks
from .restitution import new_history
from .timestep import auto_timestep_us, contact_times_us, stability_limit_us

log = logging.getLogger(__name__)

#: Steps per kernel call: long runs report progress between chunks.
CHUNK_STEPS = 2_000_000
#: With ``run.duration_us = "auto"`` a run gives up on the first peaks after
#: this many (largest) contact times per grain.
AUTO_DURATION_CONTACTS_PER_GRAIN = 40.0


@dataclass
class Result:
    """What one run produced. Times in µs, energies in J, forces in kN."""

    scene: Scene
    chain: Chain
    dt_us: float
    steps: int
    kernel_s: float
    KE_in_J: float
    E_K: float | None
    t_peak_us: float | None
    F_out_kN: float | None
    t_F_out_us: float | None
    energy_error: float | None
    energy_final_J: float
    series: dict = field(default_factory=dict)
    interrupted: bool = False
    warnings: list = field(default_factory=list)

    @property
    def grain_steps(self) -> int:
        return self.steps * self.chain.grains

    def summary(self) -> dict:
        """The JSON summary of ``taperchain run --json``."""
        return {
            "solver": "discrete",
            "E_K": self.E_K,
            "F_out_kN": self.F_out_kN,
            "KE_in_J": self.KE_in_J,
            "t_peak_us": self.t_peak_us,
            "t_F_out_us": self.t_F_out_us,
            "energy_error": self.energy_error,
            "energy_final_J": self.energy_final_J,
            "steps": self.steps,
            "grain_steps": self.grain_steps,
            "kernel_s": self.kernel_s,
            "ns_per_grain_step": 1e9 * self.kernel_s / max(self.grain_steps, 1),
            "dt_us": self.dt_us,
            "t_end_us": self.steps * self.dt_us,
            "grains": self.chain.grains,
            "integrator": self.scene.run.integrator,
            "interrupted": self.interrupted,
            "warnings": list(self.warnings),
        }


def potential_energy_J(chain: Chain, u: np.ndarray, exponent: float) -> float:
    """Σ a·δⁿ over the closed contacts of displacement ``u`` (seed eq. 1.3)."""
    d = np.concatenate((u[:-1] - u[1:], [-u[0], u[-1]]))
    a = np.concatenate((chain.pair_strengths, [chain.wall_strength("head"), chain.wall_strength("tail")]))
    closed = d > 0
    return float(np.sum(a[closed] * d[closed] ** exponent))


def kernel_spec(scene: Scene, *, recording: bool) -> K.KernelSpec:
    """The compile-time content of the kernel for a scene (only what it calls for)."""
    series = set(scene.outputs.series) if recording else set()
    wants_grains = bool(series & {"positions", "velocities", "kinetic_energy", "energy"})
    return K.KernelSpec(
        exponent=scene.contact.exponent,
        lossy=scene.contact.restitution > 0.0,
        switch=scene.contact.unloading_switch,
        head_wall=scene.walls.head != "none",
        tail_wall=scene.walls.tail != "none",
        record=(2 if wants_grains else 1) if recording else 0,
        record_forces="contact_forces" in series,
        record_energy="energy" in series,
        stop_at_peaks=(not recording) or scene.run.duration_us == "auto",
        integrator=scene.run.integrator,
    )


def choose_timestep(scene: Scene, chain: Chain) -> float:
    """The scene's time step, or the automatic one; refuses unstable steps."""
    v0 = scene.impact.velocity_m_s / 1000.0
    n = scene.contact.exponent
    limit = stability_limit_us(chain, v0, n)
    if scene.run.timestep_us == "auto":
        return auto_timestep_us(chain, v0, n, scene.run.contact_time_fraction)
    dt = float(scene.run.timestep_us)
    if dt > limit:
        raise SceneError("run.timestep_us", f"{dt:g} µs is too large to be stable: must be ≤ {limit:.4g} µs "
                                            "(a tenth of the shortest contact time)")
    return dt


def check_supported(scene: Scene) -> None:
    """Refuse scenes the discrete kernels cannot run (one-line SceneErrors)."""
    if scene.solver.kind != "discrete":
        raise SceneError("solver.kind", f"the discrete solver runs only solver.kind = \"discrete\" (got {scene.solver.kind!r})")
    if scene.run.integrator == "yoshida4" and scene.contact.restitution > 0:
        raise SceneError("run.integrator", "yoshida4 takes only contact.restitution = 0 (its backward sub-step "
                                           "would flip the loading/unloading test); use verlet")


def step_count(scene: Scene, chain: Chain, dt: float) -> int:
    """Steps of ``run.duration_us`` (or of the cap on an ``"auto"`` run) at step dt."""
    if scene.run.duration_us == "auto":
        times = contact_times_us(chain, scene.impact.velocity_m_s / 1000.0, scene.contact.exponent)
        t_c = float(times.max()) if times.size else 1.0
        duration = AUTO_DURATION_CONTACTS_PER_GRAIN * max(chain.grains, 1) * t_c
    else:
        duration = float(scene.run.duration_us)
    return max(1, int(math.ceil(duration / dt - 1e-9)))


@dataclass
class KernelState:
    """The arrays a kernel integrates (kernel.py's arguments), at rest but for the head grain.

    u, v, acc (N,) displacement, velocity, acceleration; k (N−1,) and
    k_head, k_tail the force prefactors n·a; inv_mass (N,); previous (3, N+1)
    the restitution history (restitution.py); keep = 1 − ω; forces (N+1,);
    events the first-peak brackets; ke_in the input kinetic energy (J).
    """

    u: np.ndarray
    v: np.ndarray
    acc: np.ndarray
    k: np.ndarray
    k_head: float
    k_tail: float
    inv_mass: np.ndarray
    previous: np.ndarray
    keep: float
    forces: np.ndarray
    events: np.ndarray
    ke_in: float

    def contacts(self) -> tuple:
        """(k, k_head, k_tail, inv_mass, previous, keep), in the kernels' argument order."""
        return self.k, self.k_head, self.k_tail, self.inv_mass, self.previous, self.keep


def initial_state(scene: Scene, chain: Chain) -> KernelState:
    """All grains at rest and just touching; the head grain moves at the impact speed (seed §1.3.4)."""
    grains, n_exp = chain.grains, scene.contact.exponent
    v0 = scene.impact.velocity_m_s / 1000.0
    v = np.zeros(grains)
    v[0] = v0
    ke_in = 0.5 * chain.masses_mg[0] * v0**2
    events = np.zeros(K.EV_SIZE)
    events[K.EV_THRESHOLD] = PEAK_THRESHOLD * ke_in
    if grains == 1:  # the head is the tail: its kinetic energy peaks at t = 0
        events[K.EV_KE_FOUND] = 1.0
    return KernelState(
        u=np.zeros(grains), v=v, acc=np.zeros(grains),
        k=n_exp * chain.pair_strengths, k_head=n_exp * chain.wall_strength("head"),
        k_tail=n_exp * chain.wall_strength("tail"), inv_mass=1.0 / chain.masses_mg,
        previous=new_history(grains + 1), keep=1.0 - scene.contact.restitution,
        forces=np.zeros(grains + 1), events=events, ke_in=ke_in)


def solve(scene: Scene, *, recording: bool = False, progress=None) -> Result:
    """Integrate the scene's chain; ``recording`` keeps the scene's output series."""
    check_supported(scene)
    chain = chain_of(scene)
    n_exp = scene.contact.exponent
    v0 = scene.impact.velocity_m_s / 1000.0
    dt = choose_timestep(scene, chain)
    spec = kernel_spec(scene, recording=recording)

    masses = chain.masses_mg
    grains = chain.grains
    times = contact_times_us(chain, v0, n_exp)
    nsteps = step_count(scene, chain, dt)

    if recording:
        if scene.outputs.interval_us == "auto":
            interval = 0.05 * float(times.min()) if times.size else nsteps * dt / 2000.0
        else:
            interval = float(scene.outputs.interval_us)
        rec_every = max(1, int(round(interval / dt)))
    else:
        rec_every = nsteps + 1
    rows = nsteps // rec_every + 1
    rec_u, rec_v, rec_f, rec_pe = K.empty_records(spec, grains, rows)

    st = initial_state(scene, chain)
    u, v, acc, forces, events, ke_in = st.u, st.v, st.acc, st.forces, st.events, st.ke_in
    k, k_head, k_tail, inv_mass, previous, keep = st.contacts()

    integrate, accelerations = K.build_kernel(spec)
    accelerations(u, acc, k, k_head, k_tail, inv_mass, previous, keep, forces)
    if spec.record:
        if spec.record == 1:
            rec_v[0, 0] = v[0]
        else:
            rec_u[0], rec_v[0] = u, v

    # compile (or fetch) before timing: zero steps
    integrate(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, dt, 0,
              rec_every, rec_u, rec_v, rec_f, rec_pe, forces, events, 0)
    done = 0
    kernel_s = 0.0
    interrupted = False
    try:
        while done < nsteps:
            chunk = min(CHUNK_STEPS, nsteps - done)
            start = time.perf_counter()
            last = integrate(u, v, acc, k, k_head, k_tail, inv_mass, previous, keep, dt, chunk,
                             rec_every, rec_u, rec_v, rec_f, rec_pe, forces, events, done)
            kernel_s += time.perf_counter() - start
            stopped = last < done + chunk
            done = last
            if progress is not None:
                progress(done, nsteps)
            if stopped:
                break
    except KeyboardInterrupt:  # keep the finished steps: the caller writes them
        interrupted = True
        log.warning("interrupted at t = %.6g µs; keeping the %d steps done", done * dt, done)

    e_k, t_peak, f_out, t_f = refine_peaks(events, grains=grains, tail_mass_mg=masses[-1], ke_in_J=ke_in,
                                           k_tail=k_tail, exponent=n_exp, dt_us=dt)
    energy = 0.5 * float(np.sum(masses * v * v)) + potential_energy_J(chain, u, n_exp)
    lossless = scene.contact.restitution == 0.0
    energy_error = (energy - ke_in) / ke_in if lossless else None

    warnings = first_peak_warnings(e_k, grains)
    series = {}
    if recording:
        used = done // rec_every + 1
        series = _series(spec, chain, dt * rec_every, used, rec_u, rec_v, rec_f, rec_pe)
    return Result(scene, chain, dt, done, kernel_s, ke_in, e_k, t_peak, f_out, t_f,
                  energy_error, energy, series, interrupted, warnings)


#: A first peak this close to the detection threshold is not a clear pulse.
CLEAR_PEAK_FACTOR = 10.0


def first_peak_warnings(e_k, grains: int) -> list[str]:
    """Why E_K may not mean what the seed means by it (empty when it does)."""
    if grains == 1:
        return []
    if e_k is None:
        return ["the tail grain's kinetic energy had no first peak above "
                f"{PEAK_THRESHOLD:g}·KE_in in the simulated time (raise run.duration_us)"]
    if e_k < CLEAR_PEAK_FACTOR * PEAK_THRESHOLD:
        return [f"E_K = {e_k:.3g} is within {CLEAR_PEAK_FACTOR:g}× of the peak-detection threshold "
                f"{PEAK_THRESHOLD:g}: the pulse reaches the tail as noise, with no clear first peak"]
    return []


def _series(spec, chain, interval, rows, rec_u, rec_v, rec_f, rec_pe) -> dict:
    """Recorded arrays in output units: t_us, v_m_s, z_mm, ... (rows × columns)."""
    out = {"t_us": interval * np.arange(rows)}
    v = rec_v[:rows]
    out["head_v_m_s"] = 1000.0 * v[:, 0]
    if spec.record == 2:
        out["z_mm"] = chain.centres_mm[None, :] + rec_u[:rows]
        out["v_m_s"] = 1000.0 * v
        out["ke_J"] = 0.5 * chain.masses_mg[None, :] * v * v
    if spec.record_forces:
        out["force_kN"] = rec_f[:rows]
    if spec.record_energy:
        ke = 0.5 * np.sum(chain.masses_mg[None, :] * v * v, axis=1)
        out["system_ke_J"] = ke
        out["system_pe_J"] = rec_pe[:rows]
    return out
