"""The hybrid solver's translation of a scene: which spheres are FEM bodies, the FEM problem of those, the
discrete tail behind them. The only place in ``hybrid/`` that reads a :class:`Scene`.

``solver.kind = "hybrid"`` with ``hybrid.fem_spheres = k`` (0 ≤ k ≤ N, scene rule in
taperchain/model/scene/rules.py):

* 1 ≤ k < N: the FEM problem of the scene (fem/solver.py's own translation: mesh, effects, walls at the
  head, duration and sampling of the whole chain) with its body cut to spheres 1 … k, the last one's tail
  pole refined and patched for the contact with grain k + 1 (``SphereChain.tail_grain_mm``), and the
  discrete tail as its coupling (:class:`hybrid.coupling.TailCoupling`);
* k = N: the FEM run of the scene, exactly (no coupling, the FEM's own code path);
* k = 0: the discrete chain of the scene (the discrete solver's step, duration and sampling), run by
  the hybrid's own tail integrator (hybrid/tail.py) from the head wall on.

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

from dataclasses import dataclass

from taperchain.errors import SceneError, shown_down
from taperchain.model.body import SphereChain
from taperchain.model.options import Wall
from taperchain.model.scene import SERIES_OF, Scene, chain_of

from .coupling import TailCoupling

#: The interface needs at least this many elements across its expected Hertz contact diameter (fem/solver.py's rule).
MIN_ELEMENTS_ACROSS_CONTACT = 5.0


@dataclass(frozen=True)
class HybridProblem:
    """A hybrid run: ``fem_spheres`` = k, ``grains`` = N; ``fem`` the FEM problem (k ≥ 1, with its coupling when
    k < N), ``discrete`` the discrete problem (k = 0); ``fem_scene``/``discrete_scene`` the scene as that solver's."""

    scene: Scene
    fem_spheres: int
    grains: int
    fem: object = None
    discrete: object = None
    fem_scene: Scene | None = None
    discrete_scene: Scene | None = None

    @property
    def coupled(self) -> bool:
        return 0 < self.fem_spheres < self.grains


def _as(scene: Scene, kind: str) -> Scene:
    """The scene for solver ``kind``: solver.kind set, the hybrid's own keys (and, for the discrete solver, the
    FEM's) left out."""
    drop = {p: None for p in scene.explicit if p.startswith("hybrid.") or p == "contact.law"}
    if kind == "discrete":
        from taperchain.model.scene import spec_of

        drop |= {p: None for p in scene.explicit if "discrete" not in spec_of(p).solvers and p != "solver.kind"}
    return scene.replace(**({"solver.kind": kind} | drop))


def problem_of(scene: Scene) -> HybridProblem:
    """The scene as a :class:`HybridProblem` (SceneError for what cannot run, before any mesh is built)."""
    unknown = [s for s in scene.outputs.series if s not in SERIES_OF["hybrid"]]
    if unknown:
        raise SceneError("outputs.series", f'"{unknown[0]}" is not recorded by the hybrid solver; allowed: '
                                           + ", ".join(SERIES_OF["hybrid"]))
    chain = chain_of(scene)
    n = chain.grains
    k = scene.hybrid.fem_spheres
    if k == 0:
        from discrete.problem import problem_of as discrete_problem

        discrete_scene = _as(scene, "discrete")
        return HybridProblem(scene, 0, n, discrete=discrete_problem(discrete_scene), discrete_scene=discrete_scene)
    from fem import solver as fem_solver

    fem_scene = _as(scene, "fem")
    if k == n:
        fem_solver.check(fem_scene)
        return HybridProblem(scene, k, n, fem=fem_solver.problem_of(fem_scene), fem_scene=fem_scene)
    full = fem_solver.problem_of(fem_scene)
    radii = tuple(float(r) for r in chain.radii_mm)
    coupling = TailCoupling(radii, k, full.material, Wall(scene.walls.tail), scene.hybrid.finite_grain,
                            scene.contact.law)
    body = SphereChain(radii[:k], scene.walls.head, Wall.NONE, tail_grain_mm=radii[k])
    problem = full.replace(body=body, couplings=(coupling,))
    _check_fem_part(fem_scene, problem)
    return HybridProblem(scene, k, n, fem=problem, fem_scene=fem_scene)


def _check_fem_part(fem_scene: Scene, problem) -> None:
    """fem/solver.py's checks on the FEM spheres only (the grains beyond need no mesh): the effects this FEM has,
    the resolution of their contacts and the interface's, the finite-strain patches (fem.solver.check's rules)."""
    from fem import solver as fem_solver
    from taperchain.model.options import Volumetric

    for name, allowed in fem_solver.IMPLEMENTED_EFFECTS.items():
        if getattr(fem_scene.effects, name) not in allowed:
            fem_solver.check(fem_scene)  # its one-line message
    fem_solver.check_contact_resolution(problem)
    e = problem.effects
    if e.volumetric != Volumetric.NODAL and not e.finite_strain:
        raise SceneError("fem.volumetric", f'= "{e.volumetric}" is read by finite-strain runs only '
                         "(effects.finite_strain = true)")
    if e.finite_strain:
        fem_solver.check_patches(problem)
    _check_interface(problem)


def _check_interface(problem) -> None:
    """The interface's patch resolves its expected Hertz contact (≥ MIN_ELEMENTS_ACROSS_CONTACT elements across
    2a, as every FEM contact); with finite strain its patch covers the predicted plastic contact."""
    from fem.mesh import mesh_request
    from meshes.sizing import plan_mesh

    site = plan_mesh(mesh_request(problem)).contacts[-1]
    across = 2.0 * site.radius_mm / site.h_mm
    k = problem.spheres
    if across < MIN_ELEMENTS_ACROSS_CONTACT:
        raise SceneError("mesh.h_contact_mm", f"{site.h_mm:.4g} mm puts {shown_down(across)} elements across the "
                         f"{2.0 * site.radius_mm:.3g} mm Hertz contact of FEM sphere {k} and grain {k + 1} at "
                         f"{problem.velocity_m_s:g} m/s; needs ≥ {MIN_ELEMENTS_ACROSS_CONTACT:g}")
    if problem.effects.finite_strain and problem.effects.plastic:
        from fem.finite_strain import patch_need_mm, patch_too_small

        need, plastic_mm = patch_need_mm(problem, min(problem.radii_mm[-1], problem.body.tail_grain_mm))
        if patch_too_small(site.patch_mm, need):
            raise SceneError("mesh.patch_factor", f"= {problem.mesh.patch_factor:g} tags a {site.patch_mm:.3g} mm "
                             f"patch at the interface of FEM sphere {k} and grain {k + 1}, but finite strain at "
                             f"{problem.velocity_m_s:g} m/s predicts a {plastic_mm:.3g} mm plastic contact "
                             f"radius; needs ≥ {need / site.radius_mm:.2g}")
