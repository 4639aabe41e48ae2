"""What a FEM run returns: :class:`FemResult`, built from the recorded samples.

Plain arrays and numbers, full-sphere values (3-D half/quarter models are
divided by their model fraction), units in the names. The first-peak and
energy definitions are those of :mod:`fem.observables`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from taperchain.model import impact
from taperchain.model.run import Cost, Observables

from .observables import PEAK_THRESHOLD, energy_error, first_peak, smoothed_rate
from .problem import FemProblem


@dataclass
class FemResult:
    """What one FEM run produced (plain arrays and numbers; full-sphere values).

    Series (n_samples rows): t_us; head_v_m_s; sphere_v_m_s, sphere_ke_J (total),
    sphere_ke_trans_J, sphere_strain_J, sphere_vibration_J (n, N); contact_force_kN
    (penalty sum at the sample step), contact_force_smooth_kN (impulse rate over
    force_window_us), contact_impulse_kN_us, penetration_mm (n, n_contacts);
    kinetic_J, strain_J, contact_J, absorbed_J, total_J, momentum_mg_mm_us (n,); and each effect's
    (:mod:`fem.effect`): with plasticity plastic_work_J, max_plastic_strain (n,), sphere_plastic_work_J
    (n, N), wall_plastic_work_J (n, 2) (strain_J is then the stored elastic energy; total_J includes the
    plastic work); with heating heat_J, max_temperature_K (β of the plastic work, inside it: not added);
    with the EOS viscous_work_J (inside strain_J), max_pressure_GPa; a rod rod_length_mm, rod_diameter_mm;
    with wall friction friction_J (in total_J); a step that follows the deformation dt_us and
    stable_step_deformed_us (its parts _elements_us, _contact_us).
    contacts : (n_contacts,) (left, right, kind) of the resolved contacts.
    observables : the model layer's :class:`taperchain.model.run.Observables` (E_K, t_peak_us, F_out_kN,
        t_F_out_us, F_tail_net_kN — the seed's F_out, the first peak of the tail sphere's momentum rate
        towards the tail before its KE peak —, KE_in_J with the mesh's masses, energy_error, energy_final_J).
    cost : :class:`taperchain.model.run.Cost` (steps, dt_us — the smallest when the step follows the
        deformed cells —, kernel_s the step loop, wall_s the whole run, elements, dofs).
    details : the effects' result fields (plastic_work_J, max_plastic_strain, heat_J, …; :mod:`fem.effect`).
    energy_terms : the effects' series of the ``energy`` output, in order (plastic_work_J, heat_J, …).
    first_contact_us ((closed, opened) per contact), momentum_error (free ends only), stable_dt_us (the
    undeformed estimate), nodes, estimated_wall_s (:mod:`fem.cost`), max_penetration_fraction,
    interrupted, warnings.

    Attribute access reads through to ``observables``, ``cost`` and ``details`` (``result.E_K``,
    ``result.steps``, ``result.plastic_work_J``); an effect field of an effect that is off is None.
    """

    problem: FemProblem
    series: dict
    contacts: tuple
    first_contact_us: tuple
    observables: Observables
    cost: Cost
    details: dict = field(default_factory=dict)
    energy_terms: tuple = ()
    momentum_error: float | None = None
    stable_dt_us: float = 0.0
    nodes: int = 0
    estimated_wall_s: float = 0.0
    estimated_steps: int = 0
    estimate_method: str = "first step"
    first_step_estimated_wall_s: float = 0.0
    max_penetration_fraction: float | None = None
    interrupted: bool = False
    warnings: list = field(default_factory=list)

    def __getattr__(self, name: str):
        if name.startswith("__") or name in ("observables", "cost", "details"):
            raise AttributeError(name)
        for part in (self.observables, self.cost):
            if hasattr(part, name):
                return getattr(part, name)
        if name in self.details:
            return self.details[name]
        if name in effect_fields():
            return None
        raise AttributeError(f"FemResult has no {name!r}")

    @property
    def t_us(self) -> np.ndarray:
        return self.series.get("t_us", np.zeros(0))

    @property
    def head_v_m_s(self) -> np.ndarray:
        return self.series.get("head_v_m_s", np.zeros(0))

    def contact_index(self, left: int, right: int) -> int:
        return [c[:2] for c in self.contacts].index((left, right))

    def contact_time_us(self, k: int) -> float | None:
        """Duration of contact k's first closure: from the step it closed to the step it opened (±Δt);
        an opening counts once it has lasted force_window_us (single nodes flickering do not end it)."""
        on, off = self.first_contact_us[k]
        return None if math.isnan(off) else float(off - on)

    def peak_force_kN(self, k: int) -> float:
        """Largest smoothed force of contact k."""
        return float(np.max(self.series["contact_force_smooth_kN"][:, k]))

    def summary(self) -> dict:
        o, c = self.observables, self.cost
        out = {"E_K": o.E_K, "t_peak_us": o.t_peak_us, "F_out_kN": o.F_out_kN, "t_F_out_us": o.t_F_out_us,
               "KE_in_J": o.KE_in_J, "energy_error": o.energy_error, "momentum_error": self.momentum_error,
               "steps": c.steps, "dt_us": c.dt_us, "stable_dt_us": self.stable_dt_us, "elements": c.elements,
               "dofs": c.dofs, "nodes": self.nodes, "kernel_s": c.kernel_s, "wall_s": c.wall_s,
               "max_penetration_fraction": self.max_penetration_fraction, "interrupted": self.interrupted}
        effects = {k: v for k, v in self.details.items() if v is not None and isinstance(v, (int, float))}
        return out | effects | {"warnings": list(self.warnings)}


def effect_fields() -> set:
    """The result field names every registered effect can give (None when it is off)."""
    from .effect import registered

    return {name for effect in registered() for name in effect.fields}


def contact_duration(t_us: np.ndarray, force: np.ndarray, *, fraction: float = 1e-3) -> float | None:
    """Time the first pulse of ``force`` spends above ``fraction`` of its peak (linear at the crossings)."""
    force = np.asarray(force)
    if len(force) < 3 or force.max() <= 0:
        return None
    level = fraction * force.max()
    on = np.flatnonzero(force > level)
    start = on[0]
    after = np.flatnonzero(force[start:] <= level)
    if len(after) == 0:
        return None
    end = start + after[0]

    def cross(i0, i1):
        f0, f1 = force[i0] - level, force[i1] - level
        return t_us[i0] + (t_us[i1] - t_us[i0]) * f0 / (f0 - f1)

    t0 = cross(start - 1, start) if start > 0 else t_us[0]
    return float(cross(end - 1, end) - t0)


def chain_extension(model):
    """The effect through which the chain continues beyond the mesh (``Effect.extends_chain``), or None."""
    return next((e for e in model.effects if e.extends_chain), None)


def peaks_known(model, rows: dict) -> bool:
    """Whether the recorded ``rows`` already fix the first-peak observables :func:`assemble_result`
    finds: the tail sphere's translational-KE peak and, with a tail wall, the smoothed tail-wall
    force's peak, each followed by its fall (:func:`fem.observables.first_peak`), using only samples
    at least one force window before the last one (their smoothed force no longer changes). A chain
    that continues beyond the mesh (:func:`chain_extension`): its extension's ``peaks_known``."""
    extension = chain_extension(model)
    if extension is not None:
        return extension.peaks_known(rows)
    p = model.problem
    t = np.array(rows["t_us"])
    if p.spheres == 1 or len(t) < 3:
        return p.spheres == 1 and p.tail_wall == "none"
    settled = t <= t[-1] - p.force_window_us
    bodies = np.array(rows["bodies"]).reshape(len(t), model.n_bodies, 4)[settled]
    tail = p.spheres - 1
    with np.errstate(invalid="ignore", divide="ignore"):
        ke = np.where(bodies[:, tail, 0] > 0, 0.5 * bodies[:, tail, 1] ** 2 / bodies[:, tail, 0], 0.0)
    ke_in = float(np.array(rows["bodies"][0]).reshape(model.n_bodies, 4)[0, 2])
    _, value, plateau = first_peak(t[settled], ke, threshold=PEAK_THRESHOLD * ke_in)
    if value is None:
        return False
    if plateau:  # a free tail sphere that has left its neighbour keeps its kinetic energy: that is E_K
        return p.tail_wall == "none" and _tail_has_left(model, t[-1])
    if p.tail_wall == "none" or model.contact is None:
        return True
    k = [(c.left, c.right) for c in model.contact.contacts].index((tail, p.spheres))
    impulse = np.array([row[k] for row in rows["impulse"]])
    force = smoothed_rate(t, impulse[:, None], p.force_window_us)[settled, 0]
    _, f_peak, plateau = first_peak(t[settled], force, threshold=PEAK_THRESHOLD * max(force.max(), 1e-300))
    return f_peak is not None and not plateau


def _tail_has_left(model, t_us: float) -> bool:
    """Whether the contact before a free tail sphere has opened, one force window before ``t_us``."""
    n = model.problem.spheres
    contacts = [(c.left, c.right) for c in model.contact.contacts] if model.contact is not None else []
    if (n - 2, n - 1) not in contacts:
        return False
    off = model.integrator.first_off_us[contacts.index((n - 2, n - 1))]
    return bool(np.isfinite(off) and t_us - off > model.problem.force_window_us)


def body_energy_J(rows: dict, k: int) -> np.ndarray:
    """(bodies,) kinetic + strain energy of each body at sample ``k`` of ``rows`` (model units: not divided by
    the model fraction)."""
    bodies = np.asarray(rows["bodies"][k])
    return bodies[:, 2] + bodies[:, 3]


def account_J(model, rows: dict, k: int) -> float:
    """The energy account at sample ``k`` of ``rows``, the terms of :func:`assemble_result`'s total_J (model
    units): kinetic + strain + contact + absorbed, plus what each effect adds to the account (fem/effect.py)."""
    total = float(body_energy_J(rows, k).sum()) + float(rows["energy"][k]) + float(rows["absorbed"][k])
    for effect in model.effects:
        if effect.account:
            series = effect.series([rows[effect.name][k]], 1.0)
            total += sum(float(series[name][0]) for name in effect.account)
    return total


def impact_observables(model, t_us: np.ndarray, velocity_mm_us: np.ndarray, impulse_kN_us: np.ndarray) -> dict:
    """The impact observables of a one- or two-sphere run (:mod:`taperchain.model.impact`) from the spheres'
    centre-of-mass velocities (n, N) and each contact's impulse J (n, contacts): the force is the impulse rate
    dJ/dt at the samples (central differences, no moving window: fem.force_window_us would widen the contact
    by about its width), the walls at rest; a residual indentation only with plasticity."""
    force = smoothed_rate(t_us, impulse_kN_us, 0.0)
    contacts = tuple((c.left, c.right) for c in model.contact.contacts)
    record = impact.ImpactRecord(t_us=t_us, velocity_mm_us=velocity_mm_us, contacts=contacts, force_kN=force)
    return impact.impact_observables(record, plastic=model.problem.effects.plastic)


def _patch_end_warning(result: FemResult, t_us: np.ndarray, beyond: np.ndarray, spheres: int) -> None:
    """details["patch_end_reached_us"]: the first sample at which a contact had reached the free end of a tagged
    patch (a node in contact beyond it, fem/contact_kernels.py's STAT_BEYOND), µs; and a warning naming that contact,
    since the surfaces beyond a patch are not searched (a larger mesh.patch_factor, up to the mesher's cap, covers
    more)."""
    from .integrator import _name

    reached = {}
    for k, (left, right, _) in enumerate(result.contacts):
        hit = np.flatnonzero(beyond[:, k] > 0)
        if len(hit):
            reached[_name(left, right, spheres)] = float(t_us[hit[0]])
    if reached:
        first = min(reached, key=reached.get)
        result.details["patch_end_reached_us"] = reached[first]
        result.warnings.append(f"contact {first} reached the end of its tagged patch at t = {reached[first]:.4g} µs "
                               f"(beyond it the surfaces are not searched; {len(reached)} contact(s) in all)")


def assemble_result(model, rows: dict, wall_s: float, interrupted: bool) -> FemResult:
    """The FemResult of a :class:`fem.run.FemModel` run from its recorded ``rows`` (lists per quantity;
    each effect's under its name)."""
    p = model.problem
    frac = p.model_fraction
    n = p.spheres
    t = np.array(rows["t_us"])
    bodies = np.array(rows["bodies"]).reshape(len(t), model.n_bodies, 4) / frac
    n_contacts = 0 if model.contact is None else len(model.contact.contacts)
    force = np.array(rows["force"]).reshape(len(t), n_contacts) / frac
    impulse = np.array(rows["impulse"]).reshape(len(t), n_contacts) / frac
    mass, momentum, ke, strain = (bodies[:, :, k] for k in range(4))
    with np.errstate(invalid="ignore", divide="ignore"):
        velocity = np.where(mass > 0, momentum / mass, 0.0)
        ke_trans = np.where(mass > 0, 0.5 * momentum**2 / mass, 0.0)
    contact_J = np.array(rows["energy"]) / frac
    absorbed = np.array(rows["absorbed"]) / frac
    total = ke.sum(axis=1) + strain.sum(axis=1) + contact_J + absorbed
    extra = {}
    for effect in model.effects:  # each effect's series; the account adds what it names
        extra |= effect.series(rows[effect.name], frac)
        for name in effect.account:
            total = total + extra[name]
    series = {
        "t_us": t,
        "head_v_m_s": 1000.0 * velocity[:, 0],
        "sphere_v_m_s": 1000.0 * velocity[:, :n],
        "sphere_ke_J": ke[:, :n],
        "sphere_ke_trans_J": ke_trans[:, :n],
        "sphere_strain_J": strain[:, :n],
        "sphere_vibration_J": ke[:, :n] - ke_trans[:, :n] + strain[:, :n],
        "sphere_momentum_mg_mm_us": momentum[:, :n],
        "wall_ke_J": ke[:, n:],
        "wall_strain_J": strain[:, n:],
        "contact_force_kN": force,
        "contact_impulse_kN_us": impulse,
        "contact_force_smooth_kN": smoothed_rate(t, impulse, p.force_window_us),
        "penetration_mm": np.array(rows["penetration"]).reshape(len(t), n_contacts),
        "kinetic_J": ke.sum(axis=1),
        "strain_J": strain.sum(axis=1),
        "contact_J": contact_J,
        "absorbed_J": absorbed,
        "total_J": total,
        "momentum_mg_mm_us": momentum.sum(axis=1),
    } | extra
    details = {}
    for effect in model.effects:
        details |= effect.details(series)
    dt_us = model.dt
    following = "dt_us" in series  # a step that follows the deformed cells (fem.follow)
    if following and len(t):
        dt_us = float(np.min(series["dt_us"]))
    contacts = tuple((c.left, c.right, c.kind) for c in model.contact.contacts) if model.contact is not None else ()
    it = model.integrator
    first = tuple(zip(it.first_on_us.tolist(), it.first_off_us.tolist()))
    ke_in = float(ke[0, 0]) if len(t) else p.ke_in_J
    cost = Cost(steps=it.steps, dt_us=dt_us, kernel_s=it.kernel_s, wall_s=wall_s, elements=model.elements,
                dofs=model.dofs, t_end_us=float(t[-1]) if following and len(t) else None)
    terms = tuple(name for effect in model.effects for name in effect.energy)
    result = FemResult(p, series, contacts, first, Observables(KE_in_J=ke_in), cost, details, terms,
                       stable_dt_us=model.step.stable_us, nodes=model.nodes, estimated_wall_s=model.estimated_wall_s,
                       estimated_steps=model.estimate.steps, estimate_method=model.estimate.method,
                       first_step_estimated_wall_s=model.estimate.first_step_s, interrupted=interrupted)
    if len(t) == 0:
        return result
    found = {"energy_error": energy_error(total, total[0]), "energy_final_J": float(total[-1])}
    if p.head_wall == "none" and p.tail_wall == "none":
        p0 = momentum[0, 0]
        result.momentum_error = float(np.max(np.abs(series["momentum_mg_mm_us"] - p0)) / p0)
    if n_contacts:
        result.max_penetration_fraction = float(np.max(series["penetration_mm"] / model.hertz_overlap_mm[None, :]))
        _patch_end_warning(result, t, np.array(rows["beyond"]).reshape(len(t), n_contacts), p.spheres)
    if chain_extension(model) is not None:  # the chain's tail is beyond the mesh: its observables are the owner's
        result.observables = replace(result.observables, **found)
        return result
    tail_ke = ke_trans[:, n - 1]
    if impact.is_impact(n) and n_contacts:
        found |= impact_observables(model, t, velocity[:, :n], impulse)
    if n == 1:
        found |= {"E_K": 1.0, "t_peak_us": 0.0}
        result.warnings.extend(impact.warnings(n))
    else:
        t_peak, value, plateau = first_peak(t, tail_ke, threshold=PEAK_THRESHOLD * ke_in)
        if value is not None:
            found |= {"E_K": value / ke_in, "t_peak_us": t_peak}
            if plateau:
                result.warnings.append("the tail sphere's kinetic energy had not fallen after its peak by the end of the "
                                       "run (a free tail sphere flying off: E_K is its plateau)")
        else:
            result.warnings.append("no first peak of the tail sphere's kinetic energy in the simulated time")
    if n > 1 and found.get("t_peak_us") is not None:
        before = t <= found["t_peak_us"]
        net = smoothed_rate(t, momentum[:, n - 1:n], p.force_window_us)[before, 0]
        scale = max(float(np.max(np.abs(net))) if net.size else 0.0, 1e-300)
        t_net, f_net, plateau = first_peak(t[before], net, threshold=PEAK_THRESHOLD * scale)
        if f_net is not None and not plateau:
            found |= {"F_tail_net_kN": f_net, "t_F_tail_net_us": t_net}
    if p.tail_wall != "none" and n_contacts:
        k = result.contact_index(n - 1, n)
        f_s = series["contact_force_smooth_kN"][:, k]
        t_f, f_peak, plateau = first_peak(t, f_s, threshold=PEAK_THRESHOLD * max(f_s.max(), 1e-300))
        if f_peak is not None and not plateau:
            found |= {"F_out_kN": f_peak, "t_F_out_us": t_f}
        else:
            result.warnings.append("no first peak of the tail-wall force in the simulated time")
    result.observables = replace(result.observables, **found)
    return result
