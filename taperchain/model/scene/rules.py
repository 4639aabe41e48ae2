"""Cross-key rules: what one key needs of the others (decorated needs odd N, custom needs radii, ...).

Each rule is checked once, here, when a scene is built (:func:`.loading.build_scene`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from taperchain.errors import SceneError

from ..options import Effects

from .describe import material_of

if TYPE_CHECKING:
    from .loading import Scene


def not_applicable(scene: Scene) -> set[str]:
    """Keys that mean nothing for this scene's chain or restitution law (and may not be set)."""
    kind = scene.chain.kind
    skip = set()
    if kind != "decorated":
        skip.add("chain.interstitial")
    if kind in ("custom", "rod"):
        skip |= {"chain.taper", "chain.head_radius_mm", "impact.end"}
    else:
        skip.add("chain.radii_mm")
    if kind == "rod":  # one uniform mesh size (mesh.h_contact_mm), no graded poles
        skip |= {"mesh.h_bulk_mm", "mesh.grading", "mesh.patch_factor", "mesh.patch_max_fraction",
                 "mesh.wall_size_mm", "chain.striker_radius_mm"}
    else:
        skip.add("chain.rod_length_mm")
    if scene.contact.restitution != "table":
        skip.add("contact.restitution_table")
    if scene.contact.restitution != "fem-calibrated":
        skip.add("contact.calibration_hardening")
    return skip


def _check_rod(scene: Scene) -> None:
    """chain.kind = "rod": a Taylor cylinder (FEM, axisymmetric, no head wall, a rigid tail wall)."""
    c = scene.chain
    if scene.solver.kind != "fem":
        raise SceneError("chain.kind", f'= "rod" is a continuum body: it needs solver.kind = "fem" (is {scene.solver.kind!r})')
    if c.radii_mm is None or len(c.radii_mm) != 1:
        raise SceneError("chain.radii_mm", 'a rod has one radius: chain.radii_mm = [R]')
    if c.rod_length_mm is None:
        raise SceneError("chain.rod_length_mm", 'required for chain.kind = "rod": the cylinder\'s length, mm')
    if scene.walls.head != "none" or scene.walls.tail != "rigid":
        raise SceneError("walls.tail", 'a rod hits a rigid tail wall with no head wall (walls.head = "none", '
                                       f'walls.tail = "rigid"; got {scene.walls.head!r}, {scene.walls.tail!r})')
    if scene.mesh.dim != 2:
        raise SceneError("mesh.dim", f"a rod is axisymmetric: 2 (got {scene.mesh.dim})")
    if scene.run.duration_us is None:
        raise SceneError("run.duration_us", 'a rod needs a duration (auto stops at the first peaks of a chain\'s '
                                            "contacts; a Taylor cylinder at 190 m/s deforms for ≈ 70 µs)")
    for path in ("mesh.h_bulk_mm", "mesh.grading", "mesh.patch_factor", "mesh.patch_max_fraction", "mesh.wall_size_mm"):
        if path in scene.explicit:
            raise SceneError(path, 'not used with chain.kind = "rod" (its mesh is uniform: mesh.h_contact_mm, '
                                   "meshes/rod.py)")


def _check_consistency(scene: Scene) -> None:
    """Cross-key rules (decorated needs odd N, custom needs radii, effects need plasticity, ...)."""
    c = scene.chain
    if c.kind == "decorated" and c.grains % 2 == 0:
        raise SceneError("chain.grains", f"must be odd for a decorated chain (got {c.grains})")
    if c.kind != "decorated" and "chain.interstitial" in scene.explicit:
        raise SceneError("chain.interstitial", f'only for chain.kind = "decorated" (kind is {c.kind!r})')
    if c.kind == "rod":
        _check_rod(scene)
    elif c.rod_length_mm is not None:
        raise SceneError("chain.rod_length_mm", f'only for chain.kind = "rod" (kind is {c.kind!r})')
    if c.kind in ("custom", "rod"):
        if c.radii_mm is None:
            raise SceneError("chain.radii_mm", f'required for chain.kind = "{c.kind}": a list of radii, head first')
        if "chain.grains" in scene.explicit and c.grains != len(c.radii_mm):
            raise SceneError("chain.grains", f"is {c.grains} but chain.radii_mm has {len(c.radii_mm)} radii")
        for path in ("chain.taper", "chain.head_radius_mm", "impact.end"):
            if path in scene.explicit:
                raise SceneError(path, f'not used with chain.kind = "{c.kind}" (chain.radii_mm gives the radii, '
                                       "head first)")
    elif c.radii_mm is not None:
        raise SceneError("chain.radii_mm", f'only for chain.kind = "custom" (kind is {c.kind!r})')
    if scene.mesh.geometry == "plane-strain":
        if scene.mesh.dim != 2:
            raise SceneError("mesh.geometry", f'"plane-strain" is a 2-D model: needs mesh.dim = 2 (got {scene.mesh.dim})')
        if c.kind == "rod":
            raise SceneError("mesh.geometry", 'a rod is axisymmetric: "axisymmetric" (got "plane-strain")')
    if scene.mesh.dim == 2 and "mesh.symmetry" in scene.explicit and scene.mesh.symmetry != "full":
        raise SceneError("mesh.symmetry", f"only for mesh.dim = 3 (the 2-D model is axisymmetric); "
                                          f"got {scene.mesh.symmetry!r}")
    _check_walls_and_contact(scene)
    _check_hybrid(scene)
    _check_contact_law(scene)
    e = scene.effects  # the effects' cross rules and what they need of the material: Effects', once
    effects = Effects(plasticity=e.plasticity, rate=e.rate, heating=e.heating, eos=e.eos,
                      finite_strain=bool(e.finite_strain), volumetric=scene.fem.volumetric,
                      wall_friction=scene.fem.wall_friction)
    effects.check_material(material_of(scene))  # the material's constants, overrides applied, must be physical


def _check_hybrid(scene: Scene) -> None:
    """solver.kind = "hybrid": 0 ≤ hybrid.fem_spheres ≤ chain.grains; hybrid.finite_grain only with the Hertz law
    (a calibrated law carries the grain's finite-sphere term itself: docs/hybrid.md)."""
    if scene.solver.kind != "hybrid" or scene.chain.kind == "rod":
        return
    if "hybrid.finite_grain" in scene.explicit and scene.contact.law != "hertz":
        raise SceneError("hybrid.finite_grain", f'applies to contact.law = "hertz" only; contact.law = '
                                                f'"{scene.contact.law}" carries the grain\'s finite-sphere term itself')
    grains = len(scene.chain.radii_mm) if scene.chain.kind == "custom" and scene.chain.radii_mm else scene.chain.grains
    k = scene.hybrid.fem_spheres
    if k > grains:
        raise SceneError("hybrid.fem_spheres", f"must be in [0, {grains}] (chain.grains; 0 = all discrete, "
                                               f"{grains} = all FEM), got {k}")


#: contact.damping → the coefficient key it needs.
DAMPING_COEFFICIENT = {"kuwabara-kono": "contact.damping_time_us", "linear": "contact.dashpot_kg_s"}


def _check_walls_and_contact(scene: Scene) -> None:
    """A preload needs both walls; each damping model takes exactly its own coefficient."""
    w = scene.walls
    if w.preload_kN > 0.0:
        for path, kind in (("walls.head", w.head), ("walls.tail", w.tail)):
            if kind == "none":
                raise SceneError("walls.preload_kN", f'needs both walls to press the chain between ({path} is "none")')
    c = scene.contact
    if c.restitution == "table" and c.restitution_table is None:
        raise SceneError("contact.restitution_table", 'required with contact.restitution = "table": '
                                                      "[[v_m_s, e], ...]")
    if c.restitution != "table" and c.restitution_table is not None:
        raise SceneError("contact.restitution_table", f'only for contact.restitution = "table" '
                                                      f"(it is {c.restitution!r})")
    if c.restitution != "fem-calibrated" and "contact.calibration_hardening" in scene.explicit:
        raise SceneError("contact.calibration_hardening", f'only for contact.restitution = "fem-calibrated" '
                                                          f"(it is {c.restitution!r})")
    damping = scene.contact.damping
    for kind, path in DAMPING_COEFFICIENT.items():
        given = scene.get(path) is not None
        if damping == kind and not given:
            raise SceneError(path, f'required with contact.damping = "{kind}"')
        if damping != kind and given:
            raise SceneError(path, f'only for contact.damping = "{kind}" (it is "{damping}")')


def _check_contact_law(scene: Scene) -> None:
    """contact.law other than "hertz": Hertz's exponent, no other loss model, no preload, and a valid table
    of chain.material holding the law's sections (taperchain/model/contact_tables.py: one line, never a
    silent Hertz fallback)."""
    c = scene.contact
    if c.law == "hertz":
        return
    for path, ok, need in (("contact.exponent", c.exponent == 2.5, "2.5 (the laws are Hertz-based)"),
                           ("contact.restitution", not c.lossy, "0 (the law carries its own losses)"),
                           ("contact.damping", c.damping == "none", '"none"'),
                           ("walls.preload_kN", scene.walls.preload_kN == 0.0, "0 (not with these laws yet)")):
        if not ok:
            raise SceneError(path, f'must be {need} with contact.law = "{c.law}"')
    overrides = sorted(p for p in scene.explicit if p.startswith("material."))
    if overrides:
        raise SceneError(overrides[0], f'contact.law = "{c.law}" reads the tables of chain.material = '
                                       f"{scene.chain.material}, fitted for its own constants; remove the override")
    from taperchain.model.contact_tables import table_for

    table_for(c.law, material_of(scene))
    # the discrete solver's fixed-step kernel (discrete/kernel.py; discrete/problem.py refuses its adaptive step)
    # and the hybrid's grains (hybrid/tail.py) integrate the compiled laws; nothing else may run them as Hertz
    if scene.solver.kind not in ("discrete", "hybrid"):
        raise SceneError("contact.law", f'"{c.law}" is a law of the discrete and hybrid solvers\' grains (solver.kind '
                                        f'= "{scene.solver.kind}"); use "hertz"')
