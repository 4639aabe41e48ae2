"""The scene's sections: one frozen dataclass per section, one :func:`~.spec.key` per field.

A section's keys have defaults, allowed ranges or sets of values, meanings and the solvers they
apply to; docs/scenes.md is generated from them (:mod:`.docs`). A new key is one field here (its
cross-key rules, if any, go to :mod:`.rules`).
"""
from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass

from taperchain.errors import SceneError

from ..materials import MATERIALS
from ..options import Eos, Geometry, Plasticity, Symmetry, Volumetric, Wall, WallFar, values
from .spec import DISCRETE, FEM, HYBRID, SCENE_SOLVERS, Spec, key

#: The values of contact.law (taperchain/model/contact_law.py).
CONTACT_LAWS = ("hertz", "continuum-elastic", "continuum-plastic", "continuum-plastic-rate")
#: The non-numeric values of contact.restitution (a number is a constant ω).
RESTITUTION_LAWS = ("fem-calibrated", "table")

SERIES_DISCRETE = ("head_velocity", "positions", "velocities", "kinetic_energy", "contact_forces", "energy")
SERIES_FEM = ("head_velocity", "velocities", "kinetic_energy", "contact_forces", "energy", "fields", "rod_shape")
SERIES_HYBRID = ("head_velocity", "velocities", "kinetic_energy", "contact_forces", "energy", "fields")
SERIES = tuple(dict.fromkeys(SERIES_DISCRETE + SERIES_FEM))
#: Which series each solver can record.
SERIES_OF = {"discrete": SERIES_DISCRETE, "fem": SERIES_FEM, "hybrid": SERIES_HYBRID}


@dataclass(frozen=True)
class ChainKeys:
    kind: str = key("simple", "simple (STC), decorated (DTC), custom, or rod: a Taylor cylinder of radius "
                    "chain.radii_mm = [R] and length chain.rod_length_mm on a rigid tail wall (fem only, docs/taylor.md)",
                    choices=("simple", "decorated", "custom", "rod"))
    grains: int = key(10, "number of grains N", low=1, high=100000)
    taper: float = key(0.08, "taper q as a fraction (0.07 = 7 %)", low=0.0, high=1.0, high_open=True)
    interstitial: float = key(0.5, "interstitial size f (decorated only): r = f·r_smallest", low=0.0, high=1.0,
                              low_open=True)
    head_radius_mm: float = key(5.0, "radius of the impacted-end reference grain", low=0.0, low_open=True)
    radii_mm: tuple[float, ...] | None = key(None, "custom only: radii, head first (rod: its one radius)",
                                             default_doc="—")
    rod_length_mm: float | None = key(None, "rod only: the cylinder's length", low=0.0, low_open=True,
                                      default_doc="—", solvers=FEM)
    striker_radius_mm: float | None = key(None, "a striker: a body of this radius ahead of the chain's first grain, "
                                          "carrying impact.velocity_m_s (the grains start at rest); it is body 1 of "
                                          "the outputs (head_velocity is its velocity), the chain's grains 2…N+1",
                                          low=0.0, low_open=True, default_doc="none")
    material: str = key("Ti6Al4V", "grain material; [material] overrides any of its constants",
                        choices=tuple(MATERIALS))


@dataclass(frozen=True)
class MaterialKeys:
    """Overrides of the named material's constants (unset: the material's own value)."""

    E_GPa: float | None = key(None, "Young's modulus E", low=0.0, high=1.0e4, low_open=True, high_open=True,
                              default_doc="material's")
    nu: float | None = key(None, "Poisson's ratio ν", low=-1.0, high=0.5, low_open=True, high_open=True,
                           default_doc="material's")
    density_kg_m3: float | None = key(None, "density ρ", low=0.0, high=1.0e5, low_open=True, high_open=True,
                                      default_doc="material's")
    yield_MPa: float | None = key(None, 'initial yield stress σ_y0 of effects.plasticity = "linear" (default: '
                                  "Johnson–Cook A)", low=0.0, low_open=True, solvers=FEM, default_doc="material's")
    hardening_MPa: float | None = key(None, 'linear hardening modulus H of effects.plasticity = "linear" '
                                      "(default 0: perfectly plastic)", low=0.0, solvers=FEM, default_doc="material's")
    jc_A_MPa: float | None = key(None, "Johnson–Cook A", low=0.0, low_open=True, solvers=FEM, default_doc="material's")
    jc_B_MPa: float | None = key(None, "Johnson–Cook B", low=0.0, solvers=FEM, default_doc="material's")
    jc_n: float | None = key(None, "Johnson–Cook hardening exponent n", low=0.0, low_open=True, solvers=FEM,
                             default_doc="material's")
    jc_C: float | None = key(None, "Johnson–Cook strain-rate coefficient C", low=0.0, solvers=FEM,
                             default_doc="material's")
    jc_m: float | None = key(None, "Johnson–Cook thermal-softening exponent m", low=0.0, low_open=True, solvers=FEM,
                             default_doc="material's")
    jc_reference_rate_per_s: float | None = key(None, "Johnson–Cook reference strain rate ε̇_0", low=0.0,
                                                low_open=True, solvers=FEM, default_doc="material's")
    melt_K: float | None = key(None, "melting temperature T_m", low=0.0, low_open=True, solvers=FEM,
                               default_doc="material's")
    room_K: float | None = key(None, "room (initial) temperature T_room", low=0.0, low_open=True, solvers=FEM,
                               default_doc="material's")
    specific_heat_J_kgK: float | None = key(None, "specific heat c_p", low=0.0, low_open=True, solvers=FEM,
                                            default_doc="material's")
    taylor_quinney: float | None = key(None, "Taylor–Quinney β: fraction of plastic work turned into heat",
                                       low=0.0, high=1.0, solvers=FEM, default_doc="material's")
    eos_c0_km_s: float | None = key(None, "Mie–Grüneisen bulk sound speed c0 (U_s = c0 + s·u_p)", low=0.0,
                                    low_open=True, solvers=FEM, default_doc="material's")
    eos_s: float | None = key(None, "Mie–Grüneisen Hugoniot slope s", low=0.0, low_open=True, solvers=FEM,
                              default_doc="material's")
    eos_gamma0: float | None = key(None, "Mie–Grüneisen Γ0", low=0.0, solvers=FEM, default_doc="material's")


@dataclass(frozen=True)
class ImpactKeys:
    velocity_m_s: float = key(10.0, "initial speed of the head grain", low=0.0, high=1.0e4, low_open=True)
    end: str = key("large", "which end is hit: large (seed default) or small (seed Fig. 2.3)",
                   choices=("large", "small"))


@dataclass(frozen=True)
class WallsKeys:
    head: str = key("elastic", "wall behind the head grain", choices=values(Wall))
    tail: str = key("elastic", "wall after the tail grain", choices=values(Wall))
    preload_kN: float = key(0.0, "static force F0 pressing the chain between the walls before the impact "
                            "(precompression; every contact carries F0 at rest; needs both walls)", low=0.0,
                            solvers=DISCRETE)


@dataclass(frozen=True)
class ContactKeys:
    exponent: float = key(2.5, "n of the overlap potential a·δⁿ (2.5 = Hertz)", low=1.0, high=20.0, low_open=True,
                          solvers=DISCRETE)
    law: str = key("hertz", "normal contact law: hertz (the seed's power law a·δⁿ) or a law calibrated on single FEM "
                   "impacts (taperchain/model/contact_tables/<material>.json, docs/contact_laws.md): "
                   "continuum-elastic (Hertz with the finite-sphere correction), continuum-plastic (then yield, "
                   "plastic loading, flattened unloading with memory; Johnson–Cook without its rate term) or "
                   "continuum-plastic-rate (with it); the discrete solver runs them with the fixed step, one chain at a "
                   "time (a sweep's points too); for the hybrid solver the law of its grains and of the first "
                   "grain's half at the FEM interface (docs/hybrid.md)", choices=CONTACT_LAWS,
                   solvers=("discrete", "hybrid"))
    restitution: float | str = key(0.0, "Walton–Braun ω: unloading force is (1 − ω)·loading, e = √(1 − ω); a "
                                   "number (constant ω), \"fem-calibrated\" (ω(v) from the FEM's measured e(v), "
                                   "taperchain/model/calibration/) or \"table\" (ω(v) from "
                                   "contact.restitution_table); ω(v) is fixed per contact when it starts unloading, "
                                   "from its largest approach speed since it closed (docs/discrete_features.md)",
                                   choices=RESTITUTION_LAWS, low=0.0, high=1.0, high_open=True, solvers=DISCRETE)
    restitution_table: tuple[tuple[float, float], ...] | None = key(
        None, 'contact.restitution = "table" only: [[v_m_s, e], ...], the restitution e at relative normal '
        "impact speeds v (≥ 2 points, v > 0 increasing, 0 < e ≤ 1); ω = 1 − e², linear in ln v between the "
        "points, the end values beyond them", solvers=DISCRETE, default_doc="—")
    calibration_hardening: str = key("johnson-cook", 'contact.restitution = "fem-calibrated" only: which FEM '
                                     "tables, <material>_<pair>_<hardening>.csv", choices=("johnson-cook", "linear"),
                                     solvers=DISCRETE)
    unloading_switch: str = key("located", "where the ω jump happens: located (turn of δ found between steps, "
                                "2nd order) or seed (first step after the turn, Appendix A, 1st order)",
                                choices=("located", "seed"), solvers=DISCRETE)
    damping: str = key("none", "viscous dashpot of every contact, instead of ω: kuwabara-kono "
                       "(F = k·(δ^(n−1) + A·d(δ^(n−1))/dt), LAMMPS damping viscoelastic) or linear "
                       "(F = k·δ^(n−1) + γ·dδ/dt, LAMMPS damping velocity); never attractive",
                       choices=("none", "kuwabara-kono", "linear"), solvers=DISCRETE)
    damping_time_us: float | None = key(None, 'Kuwabara–Kono dissipative time A (contact.damping = '
                                        '"kuwabara-kono" only)', low=0.0, low_open=True, solvers=DISCRETE,
                                        default_doc="—")
    dashpot_kg_s: float | None = key(None, 'linear dashpot coefficient γ, kg/s = mg/µs (contact.damping = '
                                     '"linear" only)', low=0.0, low_open=True, solvers=DISCRETE,
                                     default_doc="—")

    @property
    def lossy(self) -> bool:
        """Walton–Braun losses: a constant ω > 0, or an ω(v) law ("fem-calibrated", "table")."""
        return isinstance(self.restitution, str) or self.restitution > 0.0


@dataclass(frozen=True)
class EffectsKeys:
    plasticity: str = key("none", "J2 plasticity of the spheres: none (elastic), linear hardening or Johnson–Cook",
                          choices=values(Plasticity), solvers=FEM)
    rate: bool = key(False, "Johnson–Cook strain-rate term (needs effects.plasticity)", solvers=FEM)
    heating: bool = key(False, "adiabatic heating (Taylor–Quinney β of the plastic work) with Johnson–Cook thermal "
                               "softening (1 − T*ᵐ) (needs effects.plasticity = \"johnson-cook\")", solvers=FEM)
    eos: str = key("linear", "pressure: linear elastic or Mie–Grüneisen", choices=values(Eos),
                   solvers=FEM)
    finite_strain: bool | None = key(False, "finite strain (F = Fe·Fp, Hencky, total Lagrangian; axisymmetric or 3-D; "
                                     "the step follows the deformed cells); auto = on when the impact's predicted "
                                     "plastic strain is ≥ 5 % (docs/finite_strain.md)", auto=True, solvers=FEM)


@dataclass(frozen=True)
class RunKeys:
    duration_us: float | None = key(None, "simulated time; auto = until the first-peak observables are known",
                                    low=0.0, high=1.0e9, low_open=True, auto=True)
    timestep_us: float | None = key(None, "time step; auto = the solver's (discrete: contact_time_fraction × "
                                    "shortest Hertz contact time; fem: fem.dt_safety × stable step)",
                                    low=0.0, low_open=True, auto=True)
    contact_time_fraction: float = key(1.0 / 1500.0, "auto time step as a fraction of the shortest contact time",
                                       low=0.0, high=0.1, low_open=True, solvers=DISCRETE)
    integrator: str = key("verlet", "velocity Verlet (seed §1.3.5) or 4th-order symplectic",
                          choices=("verlet", "yoshida4"), solvers=DISCRETE)
    stepping: str = key("fixed", "fixed: one step for the whole run, set by the shortest contact (the reference); "
                        "adaptive: the step follows the active contacts (powers of two of the fixed step; "
                        "strongly tapered chains, discrete/adaptive.py)", choices=("fixed", "adaptive"),
                        solvers=DISCRETE)
    pass_through: str = key("stop", "when two grains' centres pass each other (overlap > R_i + R_i+1: the overlap "
                            "law means nothing beyond it): stop with an error, or warn and continue",
                            choices=("stop", "warn"), solvers=DISCRETE)
    max_steps: int = key(1_000_000_000, "refuse a run whose estimated step count is larger (the estimate, its "
                         "reason and a cheaper choice are in the message); a run never takes more",
                         low=1, solvers=DISCRETE)
    max_wall_s: float = key(3600.0, "refuse, before the first step, a run whose estimated wall time is longer "
                            "(cells × steps × the measured cost per cell-step of the scene's effects, ÷ ranks; "
                            "±2×, fem/cost.py; the estimate is in the message); default 3600 s = 1 h",
                            low=0.0, low_open=True, solvers=FEM)


@dataclass(frozen=True)
class OutputsKeys:
    series: tuple[str, ...] = key(("head_velocity",), "time series written with --out (head_velocity always)",
                                  choices=SERIES)
    interval_us: float | None = key(None, "sampling interval of the series; auto = 1/20 of the shortest Hertz "
                                    "contact time (every contact sampled ≥ 20 times)", low=0.0, low_open=True,
                                    auto=True)
    field_interval_us: float | None = key(None, 'interval of the FEM fields (outputs.series = "fields"); auto = '
                                          "1/4 of the shortest Hertz contact time", low=0.0, low_open=True,
                                          auto=True, solvers=FEM)


@dataclass(frozen=True)
class SolverKeys:
    kind: str = key("discrete", "discrete (Hertz chain), fem (DOLFINx continuum) or hybrid (the first "
                    "hybrid.fem_spheres spheres FEM, the rest discrete grains, in one run: docs/hybrid.md)",
                    choices=SCENE_SOLVERS)


@dataclass(frozen=True)
class HybridKeys:
    fem_spheres: int = key(1, "spheres 1 … k at the struck end that are FEM bodies (with every effect the scene "
                           "names); grains k+1 … N are discrete (contact.law), coupled to sphere k through its "
                           "surface (docs/hybrid.md); 0 = all discrete, N = all FEM", low=0, solvers=HYBRID)
    finite_grain: bool = key(True, "the first discrete grain's own finite-sphere stiffening at the FEM interface "
                             "with contact.law = \"hertz\" (Boussinesq, first order in a/R: docs/hybrid.md); "
                             "false = Hertz's half-space", solvers=HYBRID)


@dataclass(frozen=True)
class MeshKeys:
    dim: int = key(2, "2 = a 2-D section through the chain axis (its kinematics: mesh.geometry), 3 = full 3-D",
                   choices=(2, 3), solvers=FEM)
    geometry: str = key("axisymmetric", "what a 2-D mesh means: axisymmetric (spheres, revolved about the axis) or "
                        "plane-strain (infinitely long cylinders: disks; everything per mm of length; "
                        "taperchain/model/options.py: Geometry)", choices=values(Geometry), solvers=FEM)
    h_contact_mm: float | None = key(None, "element size at the contact poles; auto = a/10 (a = Hertz contact "
                                     "radius)", low=0.0, low_open=True, auto=True, solvers=FEM)
    h_bulk_mm: float | None = key(None, "element size in the sphere bulk; auto = R/16 (2-D), R/6 (3-D)", low=0.0,
                                  low_open=True, auto=True, solvers=FEM)
    symmetry: str = key("full", "3-D only: full spheres, or a half (y ≥ 0) or quarter (x, y ≥ 0) with symmetry "
                        "planes", choices=values(Symmetry), solvers=FEM)
    wall_size_mm: float | None = key(None, "elastic wall block depth and half-width; auto = diameter of the grain "
                                     "it touches", low=0.0, low_open=True, auto=True, solvers=FEM)
    patch_factor: float = key(3.0, "radius of the tagged contact patches / expected Hertz contact radius",
                              low=1.0, high=100.0, solvers=FEM)
    patch_max_fraction: float = key(0.9, "largest radius of a tagged contact patch / the smaller radius of its "
                                    "contact (the cap on mesh.patch_factor; a pancake's contact outgrows 0.9 R: "
                                    "docs/finite_strain.md)", low=0.5, high=0.98, solvers=FEM)
    grading: float = key(0.1, "growth of the element size with distance from a contact pole, dh/dd (mm per mm; 0.1 "
                         "resolves the contact's subsurface stress, 0.3 makes it ≈ 0.5 % stiffer, docs/fem.md)",
                         low=0.0, high=1.0, low_open=True, solvers=FEM)
    max_elements: int = key(5000000, "refuse to mesh when the estimated element count is larger", low=1,
                            solvers=FEM)


@dataclass(frozen=True)
class FemKeys:
    degree: int = key(1, "Lagrange degree of the displacement (P2 needs a mass lumping with positive vertex "
                      "masses: not implemented)", choices=(1,), solvers=FEM)
    dt_safety: float = key(0.9, "time step as a fraction of the estimated stable one (elements and contact "
                           "springs, fem/timestep.py; 0.9 measured stable on every test mesh)", low=0.0, high=1.0,
                           low_open=True, solvers=FEM)
    penalty_factor: float | None = key(None, "contact penalty ε = penalty_factor·E/h_contact (kN/mm³, "
                                       "fem/contact.py); larger: less penetration, a smaller stable step; auto = 5 "
                                       "for spheres, 2.5 for a rod's flat face (docs/taylor.md)", low=0.0, high=1.0e4,
                                       low_open=True, auto=True, solvers=FEM)
    max_penetration: float = key(0.1, "stop the run when a contact penetrates more than this fraction of its "
                                 "Hertz maximum overlap", low=0.0, low_open=True, solvers=FEM)
    force_window_us: float = key(0.5, "width of the moving window over which contact forces are the impulse "
                                 "rate (de-noises node-by-node contact; 0: the raw penalty sum)", low=0.0,
                                 solvers=FEM)
    wall_far: str = key("fixed", "far faces of elastic wall blocks: fixed, absorbing (dashpots) or free",
                        choices=values(WallFar), solvers=FEM)
    volumetric: str = key("nodal", "finite strain only: the volumetric stress from nodal volume ratios "
                          "(average nodal pressure, no volumetric locking of P1 at large plastic strain, "
                          "fem/nodal_pressure.py) or each point's own (locks)", choices=values(Volumetric),
                          solvers=FEM)
    wall_friction: float = key(0.0, "Coulomb friction coefficient μ of the rigid walls (0: frictionless; a "
                               "regularised stick–slip law, its work in the energy account, fem/contact_kernels.py; "
                               "needs a rigid wall)", low=0.0, high=2.0, solvers=FEM)


#: The sections in file order.
SECTIONS: dict[str, type] = {
    "chain": ChainKeys, "material": MaterialKeys, "impact": ImpactKeys, "walls": WallsKeys,
    "contact": ContactKeys, "effects": EffectsKeys, "run": RunKeys, "outputs": OutputsKeys,
    "solver": SolverKeys, "mesh": MeshKeys, "fem": FemKeys, "hybrid": HybridKeys,
}


def specs(section: str) -> dict[str, tuple[Spec, str, object]]:
    """{key: (spec, annotation, default)} of a section, in order."""
    return {f.name: (f.metadata["spec"], f.type, f.default) for f in dataclasses.fields(SECTIONS[section])}


def spec_of(path: str) -> Spec:
    """The :class:`Spec` of ``section.key`` (SceneError with a suggestion if unknown)."""
    section, _, name = path.partition(".")
    _known(section, name)
    return specs(section)[name][0]


def _suggest(name: str, options) -> str:
    near = difflib.get_close_matches(name, list(options), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _known(section: str, name: str) -> None:
    if section not in SECTIONS:
        raise SceneError(section, f"unknown section{_suggest(section, SECTIONS)}; sections: {', '.join(SECTIONS)}")
    names = [f.name for f in dataclasses.fields(SECTIONS[section])]
    if name not in names:
        path = f"{section}.{name}"
        raise SceneError(path, f"unknown key{_suggest(path, [f'{section}.{k}' for k in names])}; "
                               f"keys of [{section}]: {', '.join(names)}")
