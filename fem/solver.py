"""The FEM solver's entry in the solver registry (taperchain/solvers.py): a scene in, a :class:`Run` out.

    $ taperchain run scenes/fig4_4_fem.toml --json
    $ .venv/bin/mpiexec -n 2 .venv/bin/taperchain run scenes/fig4_4_fem.toml --out out/fig44_fem

``check(scene)`` refuses, before any mesh is built, what this solver cannot
run: effects it does not have, series it does not record, a mesh that the
planner refuses or that is too coarse to resolve the expected Hertz contact
(:data:`MIN_ELEMENTS_ACROSS_CONTACT`). ``solve`` translates the scene into a
:class:`fem.problem.FemProblem` (:func:`problem_of`, the only place that reads
the scene), runs it on ``MPI.COMM_WORLD`` (serial, or every rank of an
``mpiexec``) and turns the :class:`fem.result.FemResult` into the shared
:class:`taperchain.model.run.Run`:

- observables with the discrete solver's definitions (E_K, F_out, the seed's
  F_out as F_tail_net, KE_in);
- series ``head_velocity`` (always), ``velocities``, ``kinetic_energy``
  (translational ½MV² as in the discrete model, and the total),
  ``contact_forces`` (impulse rate over ``fem.force_window_us``, the
  discrete column names), ``energy`` (the account and each sphere's
  internal-vibration energy), ``fields`` (VTX + XDMF of displacement and
  velocity every ``outputs.field_interval_us``, written by all ranks into a
  folder that ``Run.write`` moves into ``--out/fields``);
- cost: steps, dt, kernel and wall time, elements, dofs.

``run.duration_us = "auto"`` runs until the first-peak observables are known
(checked every :data:`fem.run.PEAK_CHECK_US` µs of samples), capped at
:data:`AUTO_DURATION_CONTACTS` × the sum of the chain's Hertz contact times.
A run that goes wrong (penetration, an inverted element, NaN) raises
:class:`~taperchain.errors.InstabilityError` with the partial Run, which
``taperchain run --out`` still writes.

Units: mm, µs, mg, kN, J inside; the outputs say theirs in their names.
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import replace

import numpy as np

from taperchain.errors import InstabilityError, SceneError, shown_down
from taperchain.model import hertz
from taperchain.model.events import first_contact
from taperchain.model.run import Run, Series, force_column
from taperchain.model.scene import SERIES_OF, Scene, chain_of, material_of

from taperchain.model.body import Rod, SphereChain
from taperchain.model.options import Effects, Volumetric

from .behaviour import BehaviourSpec
from .mesh import mesh_request
from .problem import FemProblem, ProblemError

NAME = "fem"
#: A contact needs at least this many elements across the expected Hertz contact *diameter* 2a
#: (h ≤ 2a/5). The Fig. 4.4 CI mesh has 2a/h ≈ 8 at its first pair and is within 0.04 % RMS of the
#: converged head velocity (docs/fem.md); at 2a/h < 5 the contact is a node or two and its force
#: steps node by node.
MIN_ELEMENTS_ACROSS_CONTACT = 5.0
#: An auto duration gives up on the first peaks after this × the sum of the Hertz contact times at v0.
AUTO_DURATION_CONTACTS = 4.0
#: Auto sampling interval: the shortest Hertz contact time (a rod: its bar time 2L/c₀) / this.
AUTO_SAMPLES_PER_CONTACT = 200.0
#: Auto field interval: the shortest Hertz contact time / this (≥ 10 frames within the first contact, whose
#: closed interval by taperchain.model.events is shorter than t_c by about 0.7 %).
AUTO_FIELDS_PER_CONTACT = 12.0
#: Effects this build's FEM has: effect key → the values it accepts.
IMPLEMENTED_EFFECTS = {"plasticity": ("none", "linear", "johnson-cook"), "rate": (False, True), "heating": (False, True),
                       "eos": ("linear", "mie-gruneisen"), "finite_strain": (False, True, None)}
#: FemProblem field → the scene key that sets it (for errors the FEM core raises).
SCENE_KEY = {"timestep_us": "run.timestep_us", "dt_safety": "fem.dt_safety", "degree": "fem.degree",
             "penalty_factor": "fem.penalty_factor", "max_penetration_fraction": "fem.max_penetration",
             "force_window_us": "fem.force_window_us", "wall_far": "fem.wall_far", "volumetric": "fem.volumetric",
             "wall_friction": "fem.wall_friction",
             "duration_us": "run.duration_us",
             "max_wall_s": "run.max_wall_s",
             "sample_interval_us": "outputs.interval_us", "field_interval_us": "outputs.field_interval_us",
             "h_contact_mm": "mesh.h_contact_mm", "h_bulk_mm": "mesh.h_bulk_mm", "symmetry": "mesh.symmetry",
             "wall_size_mm": "mesh.wall_size_mm", "velocity_m_s": "impact.velocity_m_s",
             "plasticity": "effects.plasticity", "rate": "effects.rate", "heating": "effects.heating",
             "eos": "effects.eos", "finite_strain": "effects.finite_strain", "material": "chain.material"}


def check(scene: Scene) -> None:
    """Raise a SceneError if the FEM cannot run ``scene`` (no mesh is built, no DOLFINx is loaded)."""
    for name, allowed in IMPLEMENTED_EFFECTS.items():
        value = getattr(scene.effects, name)
        if value not in allowed:
            shown = ", ".join("auto" if a is None else str(a).lower() for a in allowed)
            raise SceneError(f"effects.{name}", f"= {_toml(value)} is not in this build's FEM yet (allowed: {shown}); "
                                                "(J2 plasticity: effects.plasticity, effects.rate, effects.heating; "
                                                "effects.eos; effects.finite_strain)")
    unknown = [s for s in scene.outputs.series if s not in SERIES_OF[NAME]]
    if unknown:
        raise SceneError("outputs.series", f'"{unknown[0]}" is not recorded by the fem solver; allowed: '
                                           + ", ".join(SERIES_OF[NAME]))
    if "rod_shape" in scene.outputs.series and scene.chain.kind != "rod":
        raise SceneError("outputs.series", '"rod_shape" is recorded for chain.kind = "rod" only')
    problem = problem_of(scene)
    global _CHECKED
    _CHECKED = (scene, problem)
    if isinstance(problem.body, Rod):
        return  # a flat face on a plane: no Hertz contact to resolve, the whole face is the patch
    check_contact_resolution(problem)
    e = problem.effects
    if e.volumetric != Volumetric.NODAL and not e.finite_strain:
        raise SceneError("fem.volumetric", f'= "{e.volumetric}" is read by finite-strain runs only '
                         "(effects.finite_strain = true); small strain keeps each cell's own volumetric stress")
    if e.finite_strain:
        check_patches(problem)


def resolved_keys(scene: Scene) -> dict:
    """The auto keys this solver resolves, as used: mesh sizes (per contact / per grain where they differ),
    the wall blocks, the penalty factor, the field interval and finite strain (for scene_resolved.toml)."""
    from meshes.sizing import plan_mesh

    problem = problem_of(scene)
    out = {"fem.penalty_factor": problem.penalty_factor, "effects.finite_strain": problem.effects.finite_strain}
    if problem.field_interval_us is not None:
        out["outputs.field_interval_us"] = problem.field_interval_us
    if isinstance(problem.body, Rod):
        return out
    plan = plan_mesh(mesh_request(problem))
    sizes = [c.h_mm for c in plan.contacts if c.refined]
    out["mesh.h_contact_mm"] = sizes[0] if len(set(sizes)) == 1 else sizes
    bulk = [float(h) for h in plan.h_bulk_mm]
    out["mesh.h_bulk_mm"] = bulk[0] if len(set(bulk)) == 1 else bulk
    walls = [float(w) for w in plan.wall_size_mm if w > 0]
    if walls:
        out["mesh.wall_size_mm"] = walls[0] if len(set(walls)) == 1 else walls
    return out


#: The last scene :func:`check` passed and its problem: :func:`solve` of the same scene does not check again.
_CHECKED = (None, None)


def _checked_problem(scene: Scene) -> FemProblem:
    if _CHECKED[0] is not scene:
        check(scene)
    return _CHECKED[1]


def check_contact_resolution(problem: FemProblem) -> None:
    """Refuse a mesh with fewer than MIN_ELEMENTS_ACROSS_CONTACT elements across a contact's diameter 2a
    (a: the expected Hertz contact radius, :mod:`meshes.sizing`); plans the mesh, builds nothing."""
    from meshes.sizing import plan_mesh

    plan = plan_mesh(mesh_request(problem))
    for c in plan.contacts:
        if c.kind == "none" or not c.refined:
            continue
        across = 2.0 * c.radius_mm / c.h_mm
        if across < MIN_ELEMENTS_ACROSS_CONTACT:
            name = _contact_name(c.left, c.right, problem.body)
            need = 2.0 * c.radius_mm / MIN_ELEMENTS_ACROSS_CONTACT
            given = problem.mesh.h_contact_mm
            capped = "" if given is None or c.h_mm >= given else \
                (f"= {given:g} mm is capped at the bulk size of the grain{'s' if c.left >= 0 and c.right < problem.spheres else ''} "
                 f"it meshes (mesh.h_bulk_mm, auto R/16 in 2-D, R/6 in 3-D): ")
            raise SceneError("mesh.h_contact_mm", f"{capped}{c.h_mm:.4g} mm puts {shown_down(across)} elements across "
                             f"the {2.0 * c.radius_mm:.3g} mm Hertz contact of {name} at "
                             f"{problem.velocity_m_s:g} m/s; needs ≥ {MIN_ELEMENTS_ACROSS_CONTACT:g} "
                             f"(h ≤ {shown_down(need)} mm; auto gives a/10)")


def check_patches(problem: FemProblem) -> None:
    """With finite strain, refuse contact patches short of what the contact needs
    (:func:`fem.finite_strain.patch_need_mm`: the predicted plastic contact radius, capped at the largest
    patch the mesher makes)."""
    from meshes.sizing import plan_mesh

    from .finite_strain import patch_need_mm, patch_too_small

    if not problem.effects.plastic:
        return
    short = []  # (the patch factor a contact needs, the contact, its plastic radius): all, so one line says enough
    for c in plan_mesh(mesh_request(problem)).contacts:
        if c.kind == "none":
            continue
        need, plastic_mm = patch_need_mm(problem, min(problem.radii_mm[g] for g in (c.left, c.right)
                                                      if 0 <= g < problem.spheres))
        if patch_too_small(c.patch_mm, need):
            short.append((need / c.radius_mm, c, plastic_mm))
    if short:
        factor, c, plastic_mm = max(short, key=lambda item: item[0])
        more = f" (the most of {len(short)} contacts)" if len(short) > 1 else ""
        raise SceneError("mesh.patch_factor", f"= {problem.mesh.patch_factor:g} tags {c.patch_mm:.3g} mm patches at "
                         f"{_contact_name(c.left, c.right, problem.body)}, but finite strain at "
                         f"{problem.velocity_m_s:g} m/s predicts a {plastic_mm:.3g} mm plastic contact "
                         f"radius; needs ≥ {math.ceil(factor * 10) / 10:g}{more}")


def resolve_finite_strain(scene: Scene, material) -> bool:
    """effects.finite_strain: true/false as given; "auto" (None) by :func:`fem.finite_strain.auto_finite_strain`
    (on when the predicted plastic strain of the impact is ≥ 5 %)."""
    value = scene.effects.finite_strain
    if value is not None:
        return bool(value)
    from .finite_strain import auto_finite_strain

    try:
        on = auto_finite_strain(material, scene.effects.plasticity, scene.impact.velocity_m_s)
    except ValueError:  # the material lacks the flow law's data: FemProblem names it
        return False
    return on


def problem_of(scene: Scene, *, field_dir: str | None = None) -> FemProblem:
    """The :class:`FemProblem` of a scene (auto values resolved; FEM-core range errors as SceneErrors)."""
    chain = chain_of(scene)
    material = material_of(scene)
    v = scene.impact.velocity_m_s
    rod = scene.chain.kind == "rod"
    if rod:  # a rod's time scale is its bar time 2L/c₀ (an elastic ν = 0 rod's contact time, docs/taylor.md)
        t_c = np.array([2.0 * scene.chain.rod_length_mm / material.bar_speed_mm_us])
    else:
        t_c = contact_times_us(chain.radii_mm, material, v, scene.walls.head, scene.walls.tail,
                               plane_strain=scene.mesh.geometry == "plane-strain", wall_size_mm=scene.mesh.wall_size_mm)
    auto_duration = scene.run.duration_us is None
    duration = AUTO_DURATION_CONTACTS * float(np.sum(t_c)) if auto_duration else float(scene.run.duration_us)
    interval = scene.outputs.interval_us or float(np.min(t_c)) / AUTO_SAMPLES_PER_CONTACT
    field_interval = None
    if "fields" in scene.outputs.series:
        field_interval = scene.outputs.field_interval_us or float(np.min(t_c)) / AUTO_FIELDS_PER_CONTACT
    m, f = scene.mesh, scene.fem
    radii_key = {"custom": "chain.radii_mm", "rod": "chain.radii_mm",
                 "decorated": "chain.interstitial"}.get(scene.chain.kind, "chain.taper")
    radii = tuple(float(r) for r in chain.radii_mm)
    body = Rod(radii[0], scene.chain.rod_length_mm) if rod else SphereChain(radii, scene.walls.head, scene.walls.tail)
    effects = Effects(plasticity=scene.effects.plasticity, rate=scene.effects.rate, heating=scene.effects.heating,
                      eos=scene.effects.eos, finite_strain=resolve_finite_strain(scene, material),
                      volumetric=f.volumetric, wall_friction=f.wall_friction)
    try:
        return FemProblem(
            body=body, material=material, velocity_m_s=v, mesh=m if m.dim == 3 else replace(m, symmetry="full"),
            effects=effects, degree=f.degree, wall_far=f.wall_far, dt_safety=f.dt_safety,
            timestep_us=scene.run.timestep_us, penalty_factor=f.penalty_factor,
            max_penetration_fraction=f.max_penetration, max_wall_s=scene.run.max_wall_s, duration_us=duration,
            sample_interval_us=interval, force_window_us=f.force_window_us, stop_after_peaks=auto_duration,
            field_interval_us=field_interval, field_dir=field_dir or ("fields" if field_interval else None),
            radii_key=radii_key, source=scene.source)
    except ProblemError as exc:
        raise _scene_error(exc) from None


def contact_times_us(radii_mm, material, v_m_s: float, head_wall: str, tail_wall: str, *,
                     plane_strain: bool = False, wall_size_mm: float | None = None) -> np.ndarray:
    """Hertz contact times (µs) of the chain's contacts at the impact speed: pairs, then the walls there are
    (plane strain: the line contact's, :mod:`taperchain.model.line_contact`)."""
    v = v_m_s / 1000.0
    radii = [float(r) for r in radii_mm]
    if plane_strain:
        from taperchain.model import line_contact

        times = [line_contact.disk_pair(material, a, b, v).contact_time_us for a, b in zip(radii[:-1], radii[1:])]
        for wall, r in ((head_wall, radii[0]), (tail_wall, radii[-1])):
            if wall != "none":
                times.append(line_contact.disk_on_wall(material, r, v, wall=wall,
                                                       wall_size_mm=wall_size_mm or 2.0 * r).contact_time_us)
        return np.array(times or [line_contact.disk_on_wall(material, radii[0], v, wall="rigid",
                                                            wall_size_mm=2.0 * radii[0]).contact_time_us])
    times = [hertz.sphere_pair(material, a, b, v).t_c_us for a, b in zip(radii[:-1], radii[1:])]
    for wall, r in ((head_wall, radii[0]), (tail_wall, radii[-1])):
        if wall != "none":
            times.append(hertz.sphere_on_wall(material, r, v, wall=wall).t_c_us)
    return np.array(times or [hertz.sphere_on_wall(material, radii[0], v, wall="rigid").t_c_us])


def solve(scene: Scene, *, series=(), progress=None) -> Run:
    """Run the scene's FEM problem on every rank of MPI.COMM_WORLD (collective); rank 0's progress."""
    import fem  # noqa: F401  (dolfinx_solver before dolfinx)
    from mpi4py import MPI

    from .integrator import SimulationStopped
    from .run import run_problem

    comm = MPI.COMM_WORLD
    problem = _checked_problem(scene)  # (check(scene) once: solvers.check has already done it)
    series = tuple(series)
    field_dir = None
    if "fields" in series:  # a scratch folder named by this process, so that the next run removes it if we die
        field_dir = comm.bcast(_field_scratch() if comm.rank == 0 else None, root=0)
        problem = problem.replace(field_dir=field_dir)
    else:
        problem = problem.replace(field_interval_us=None, field_dir=None)
    try:
        result = run_problem(problem, comm=comm, progress=progress if comm.rank == 0 else None, probe=True)
    except ProblemError as exc:
        _remove(field_dir, comm)
        raise _scene_error(exc) from None
    except OSError as exc:  # the fields could not be written (a full disk, ulimit -f): none of them is kept
        _remove(field_dir, comm)
        raise SceneError("outputs.series", f'"fields": {exc.strerror or exc} in {exc.filename or field_dir}; '
                                           "nothing was written (free space, a larger outputs.field_interval_us, "
                                           'or no "fields")') from None
    except SimulationStopped as stop:
        where = "the mesh" if stop.sphere is None else f"sphere {stop.sphere + 1}"
        failure = InstabilityError(stop.reason + (f" ({stop.detail})" if stop.detail else ""), t_us=stop.t_us,
                                   where=where, hint=_stop_hint(stop.reason, problem.effects.finite_strain))
        if stop.partial is None:  # nothing could be kept (fem.run.numerical_failure)
            _remove(field_dir, comm)
            raise failure from None
        run = run_of(scene, stop.partial, series, field_dir, comm)
        run.details["stopped"] = {"t_us": stop.t_us, "where": where, "reason": stop.reason, "message": str(failure)}
        failure.run = run
        raise failure from None
    return run_of(scene, result, series, field_dir, comm)


def run_of(scene: Scene, result, series, field_dir, comm) -> Run:
    """The shared :class:`Run` of a :class:`fem.result.FemResult` (series as ``series`` asks)."""
    p = result.problem
    details = {"grains": p.spheres, "nodes": result.nodes, "stable_dt_us": result.stable_dt_us,
               "ranks": comm.size, "mesh_dim": p.dim, "symmetry": p.mesh.symmetry,
               "momentum_error": result.momentum_error, "max_penetration_fraction": result.max_penetration_fraction,
               **internal_energy_final(result),
               "first_contact_us": {_contact_name(left, right, p.body): [_finite(on), _finite(off)]
                                    for (left, right, _), (on, off) in zip(result.contacts, first_contacts(result))},
               "estimated_wall_s": result.estimated_wall_s,  # fem/cost.py, the step loop's (run.max_wall_s)
               "estimated_steps": result.estimated_steps, "estimate_method": result.estimate_method,
               "first_step_estimated_wall_s": result.first_step_estimated_wall_s,
               "ns_per_element_step": 1e9 * result.cost.kernel_s / max(result.cost.steps * max(result.cost.elements, 1), 1)
               * comm.size}
    details["behaviour"] = BehaviourSpec.of(p).name  # the material-point behaviour's parts (fem/behaviour.py)
    if p.effects.finite_strain:  # effects.finite_strain as resolved ("auto" included)
        details["finite_strain"] = True
    if p.plane_strain:  # every mass, force, energy and momentum per mm of the cylinders' length
        details["geometry"] = "plane-strain"
        details["per_length"] = "masses mg/mm, forces kN/mm (F_out_kN, contact forces), energies J/mm, per mm of length"
    details |= result.details  # the effects' fields (fem/effect.py)
    recorded = series_of(result, series) if series else {}
    attachments = (("fields", field_dir),) if field_dir is not None and comm.rank == 0 else ()
    return Run(NAME, scene, chain_of(scene), result.observables, result.cost, recorded, details, result.interrupted,
               tuple(result.warnings), attachments)


def first_contacts(result) -> list:
    """(t_on, t_off) of each contact's first contact (µs), by the one definition of every solver and report
    (:func:`taperchain.model.events.first_contact` on the force the contact_forces output holds): not the
    integrator's first non-zero force, which a continuum's precursors (1e-16 kN) set before any wave arrives."""
    forces = result.series.get("contact_force_smooth_kN")
    if forces is None or not len(result.t_us):
        return [(None, None)] * len(result.contacts)
    return [first_contact(result.t_us, forces[:, k]) for k in range(len(result.contacts))]


def internal_energy_final(result) -> dict:
    """At the last sample, summed over the spheres (J): the kinetic energy of their internal motion,
    K − ½MV² (vibration, which a rigid grain cannot have), and their strain energy (the Hertzian
    compression while in contact, vibration once out of contact)."""
    s = result.series
    if not len(result.t_us):
        return {"internal_kinetic_final_J": None, "sphere_strain_final_J": None}
    return {"internal_kinetic_final_J": float(np.sum(s["sphere_ke_J"][-1] - s["sphere_ke_trans_J"][-1])),
            "sphere_strain_final_J": float(np.sum(s["sphere_strain_J"][-1]))}


def series_of(result, wanted) -> dict:
    """The recorded FemResult arrays as named :class:`Series` (head_velocity first), output units."""
    s, t = result.series, result.t_us
    n = result.problem.spheres
    labels = [str(i + 1) for i in range(n)]
    out = {"head_velocity": Series("head_velocity", t, ("v_m_s",), s["head_v_m_s"])}
    if "velocities" in wanted:
        out["velocities"] = Series("velocities", t, tuple(f"v_{i}_m_s" for i in labels), s["sphere_v_m_s"])
    if "kinetic_energy" in wanted:
        out["kinetic_energy"] = Series("kinetic_energy", t, tuple(f"ke_{i}_J" for i in labels)
                                       + tuple(f"ke_total_{i}_J" for i in labels),
                                       np.column_stack((s["sphere_ke_trans_J"], s["sphere_ke_J"])))
    if "contact_forces" in wanted:
        columns = tuple(force_column(left, right, n) for left, right, _ in result.contacts)
        out["contact_forces"] = Series("contact_forces", t, columns, s["contact_force_smooth_kN"])
    if "rod_shape" in wanted and "rod_length_mm" in s:
        out["rod_shape"] = Series("rod_shape", t, ("length_mm", "diameter_mm"),
                                  np.column_stack((s["rod_length_mm"], s["rod_diameter_mm"])))
    if "energy" in wanted:  # the effects' energy terms (fem/effect.py: in E_J, or parts of others, reported)
        effects = result.energy_terms
        out["energy"] = Series("energy", t, ("KE_J", "strain_J", "contact_J", "absorbed_J") + effects + ("E_J",)
                               + tuple(f"vibration_{i}_J" for i in labels),
                               np.column_stack((s["kinetic_J"], s["strain_J"], s["contact_J"], s["absorbed_J"])
                                               + tuple(s[k] for k in effects) + (s["total_J"], s["sphere_vibration_J"])))
    return out


def _contact_name(left: int, right: int, body) -> str:
    """A contact's name: "head wall" (left −1), "tail wall" (right = the body count) or the body's own."""
    a = "head wall" if left < 0 else body.name(left)
    b = "tail wall" if right >= body.spheres else body.name(right)
    return f"{a}–{b}"


def _finite(x):
    return float(x) if x is not None and math.isfinite(x) else None


def _scene_error(exc: ProblemError) -> SceneError:
    key = SCENE_KEY.get(exc.field, f"FemProblem.{exc.field}")
    return SceneError(key, str(exc).split(": ", 1)[1])


def _stop_hint(reason: str, finite_strain: bool = False) -> str:
    if reason == "wall time":
        return "raise run.max_wall_s, coarsen the mesh or shorten run.duration_us (the output so far is kept)"
    if finite_strain and reason in ("penetration", "NaN"):
        return "lower fem.dt_safety, raise fem.penalty_factor or refine the mesh (the step follows the deformed cells: docs/finite_strain.md)"
    if reason == "penetration":
        return "raise fem.penalty_factor, refine mesh.h_contact_mm, or lower impact.velocity_m_s"
    if reason == "energy":
        return "lower fem.dt_safety or fem.penalty_factor, or refine the mesh; the output up to then is kept"
    if reason == "numerical failure":
        return "lower fem.dt_safety or refine the mesh (and please report the scene); the output up to then is kept"
    if reason == "inverted element":
        return "the deformation is beyond small strain: refine the mesh or lower impact.velocity_m_s"
    return "lower fem.dt_safety"


#: The FEM's field scratch folders, in the temporary directory: FIELD_SCRATCH + PID + "-…".
FIELD_SCRATCH = "taperchain-fields-"


def _field_scratch() -> str:
    """A new field scratch folder; those left by processes that died (killed mid-run) are removed first."""
    from taperchain.output import remove_dead_process_dirs

    remove_dead_process_dirs(tempfile.gettempdir(), FIELD_SCRATCH)
    return tempfile.mkdtemp(prefix=f"{FIELD_SCRATCH}{os.getpid()}-")


def _remove(path, comm) -> None:
    if path is not None and comm.rank == 0:
        shutil.rmtree(path, ignore_errors=True)


def _toml(value) -> str:
    return "auto" if value is None else (str(value).lower() if isinstance(value, bool) else repr(value))
