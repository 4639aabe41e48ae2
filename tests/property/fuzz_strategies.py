"""Strategies for the property tests: random valid scenes within CI-sized bounds, and bad values for every key.

A scene is drawn as ``{"section.key": value}`` and run as the command line a user would type
(:func:`command_line`: ``taperchain run --json --set section.key=value ...``), so that a falsifying
example prints as something to paste into a shell.
"""
from __future__ import annotations

import io
import json
import math
import shlex
from contextlib import redirect_stderr, redirect_stdout

from hypothesis import settings
from hypothesis import strategies as st

from taperchain.cli import main
from taperchain.errors import shown_down
from taperchain.model import hertz
from taperchain.model.materials import MATERIALS

#: The FEM's materials (SiC has no Johnson–Cook or Mie–Grüneisen data: its plastic scenes are refused).
FEM_MATERIALS = ("Ti6Al4V", "Cu", "steel", "SiC")


def examples(n: int) -> int:
    """``n`` examples × the loaded profile's multiplier (tests/conftest.py: 1 in CI, 10 in the long profile)."""
    return n * settings.default.max_examples


def toml_text(value) -> str:
    """``value`` as the TOML text of a ``--set`` (what :func:`taperchain.model.scene.parse_value` reads back)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):  # a TOML basic string: JSON's escapes, and DEL, which TOML wants escaped too
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_text(v)}" for k, v in value.items()) + "}"
    return str(value)


def overrides(scene: dict) -> list[str]:
    return [f"{k}={toml_text(v)}" for k, v in scene.items()]


def command_line(scene: dict) -> str:
    """The shell command that runs ``scene``."""
    return "taperchain run --json " + " ".join(f"--set {shlex.quote(s)}" for s in overrides(scene))


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``taperchain ARGV`` in this process."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def log_uniform(low: float, high: float):
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: float(f"{10.0 ** e:.4g}"))


def fraction(low: float, high: float, digits: int = 3):
    return st.floats(low, high).map(lambda x: round(x, digits)).filter(lambda x: low <= x <= high)


@st.composite
def material_keys(draw, choices=tuple(MATERIALS)) -> dict:
    """chain.material and, sometimes, overrides of its elastic constants."""
    keys = {"chain.material": draw(st.sampled_from(choices))}
    if draw(st.booleans()):
        keys["material.E_GPa"] = draw(log_uniform(20.0, 1000.0))
    if draw(st.booleans()):
        keys["material.nu"] = draw(fraction(-0.2, 0.49))
    if draw(st.booleans()):
        keys["material.density_kg_m3"] = draw(log_uniform(1000.0, 20000.0))
    return keys


@st.composite
def discrete_scenes(draw) -> dict:
    """A valid discrete scene: chain kind, N, q, f, material and overrides, v 0.01–1000 m/s, walls, losses
    (restitution, a dashpot, the FEM-calibrated ω(v)), exponent, integrator, stepping, duration."""
    s: dict = {"solver.kind": "discrete"}
    kind = draw(st.sampled_from(["simple", "simple", "decorated", "custom"]))
    s["chain.kind"] = kind
    if kind == "custom":
        s["chain.radii_mm"] = draw(st.lists(log_uniform(0.05, 20.0), min_size=1, max_size=10))
    else:
        n = draw(st.integers(1, 30))
        s["chain.grains"] = 2 * (n // 2) + 1 if kind == "decorated" else n
        s["chain.taper"] = draw(st.one_of(st.just(0.0), fraction(0.0, 0.3)))
        if kind == "decorated":
            s["chain.interstitial"] = draw(fraction(0.05, 0.95))
        if draw(st.booleans()):
            s["chain.head_radius_mm"] = draw(log_uniform(0.001, 100.0))
        if draw(st.booleans()):
            s["impact.end"] = "small"
    s |= draw(material_keys())
    s["impact.velocity_m_s"] = draw(log_uniform(0.01, 1000.0))
    s["walls.head"] = draw(st.sampled_from(["elastic", "rigid", "none"]))
    s["walls.tail"] = draw(st.sampled_from(["elastic", "rigid", "none"]))
    loss = draw(st.sampled_from(["none", "none", "restitution", "kuwabara-kono", "linear", "fem-calibrated"]))
    if loss == "restitution":
        s["contact.restitution"] = draw(fraction(0.01, 0.9))
    elif loss == "fem-calibrated":
        s["contact.restitution"] = "fem-calibrated"
    elif loss == "kuwabara-kono":
        s["contact.damping"] = loss
        s["contact.damping_time_us"] = draw(log_uniform(1e-4, 0.1))
    elif loss == "linear":
        s["contact.damping"] = loss
        s["contact.dashpot_kg_s"] = draw(log_uniform(1e-3, 10.0))
    # each exponent is a compiled kernel of its own: a few values keep the compilation CI-sized
    s["contact.exponent"] = draw(st.sampled_from([2.5, 2.5, 2.5, 2.0, 3.0]))
    if loss == "none" and draw(st.booleans()):
        s["run.integrator"] = "yoshida4"
    if draw(st.booleans()):
        s["run.stepping"] = "adaptive"
    if draw(st.booleans()):
        s["run.contact_time_fraction"] = draw(st.sampled_from([1e-3, 1.0 / 1500.0, 1e-4]))
    s["run.max_steps"] = 20_000_000  # the CI bound: a run above it is refused with the reason
    return s


def _smallest_contact_radius_mm(scene: dict) -> float:
    """The smallest expected Hertz contact radius a of the scene's meshed contacts, as the FEM's refusal of a
    coarse contact mesh computes it (:func:`meshes.sizing.plan_mesh`: each contact at the impact speed, with the
    tapered grain's own radius). Only the geometry's keys are loaded (a SiC scene with plasticity is refused by
    the scene layer, later, as the property wants); the sizes planned with, the smallest radius, do not change a."""
    from meshes.sizing import MeshRequest, plan_mesh
    from taperchain.model.scene import chain_of, load_scene

    geometry = {k: v for k, v in scene.items() if k.split(".")[0] in ("solver", "chain", "impact", "walls", "mesh")}
    r_min = float(chain_of(load_scene(None, overrides(geometry))).radii_mm.min())
    probe = load_scene(None, overrides(geometry | {"mesh.h_contact_mm": r_min, "mesh.h_bulk_mm": r_min}))
    return min(c.radius_mm for c in plan_mesh(MeshRequest.of(probe)).contacts if c.refined)


@st.composite
def fem_scenes(draw) -> dict:
    """A valid FEM scene, CI-sized: one or two spheres (2-D axisymmetric, or a coarse 3-D half or quarter),
    the effects (plasticity, rate, heating, EOS, finite strain), v 1–500 m/s, walls, mesh sizes as
    fractions of the expected contact radius, a duration of a fraction of the contact time."""
    from taperchain.model.scene import load_scene, material_of

    s: dict = {"solver.kind": "fem"}
    material = draw(st.sampled_from(FEM_MATERIALS))
    s["chain.material"] = material
    v = draw(log_uniform(1.0, 500.0))
    s["impact.velocity_m_s"] = v
    dim = draw(st.sampled_from([2, 2, 2, 3]))
    s["mesh.dim"] = dim
    if dim == 3:
        s["mesh.symmetry"] = draw(st.sampled_from(["half", "quarter"]))
    grains = draw(st.sampled_from([1, 1, 2]))
    s["chain.grains"] = grains
    radius = draw(st.sampled_from([1.0, 2.0, 5.0]))
    s["chain.head_radius_mm"] = radius
    if grains > 1:
        s["chain.taper"] = draw(fraction(0.0, 0.2))
    s["walls.head"] = "none"
    s["walls.tail"] = draw(st.sampled_from(["rigid", "elastic"] if grains == 1 else ["rigid", "elastic", "none"]))
    plasticity = draw(st.sampled_from(["none", "linear", "johnson-cook"]))
    s["effects.plasticity"] = plasticity
    if plasticity == "johnson-cook":
        s["effects.rate"] = draw(st.booleans())
        s["effects.heating"] = draw(st.booleans())
    if plasticity == "linear":
        s["material.yield_MPa"] = draw(log_uniform(100.0, 2000.0))
    if draw(st.booleans()):
        s["effects.eos"] = "mie-gruneisen"
    if dim == 2 and plasticity != "none" and draw(st.booleans()):
        s["effects.finite_strain"] = True
    mat = material_of(load_scene(None, overrides({"chain.material": material})))
    a = _smallest_contact_radius_mm(s)
    # elements across the smallest contact's diameter 2a: 5 is the FEM's least (fem/solver.py), drawn at that
    # edge, so h is rounded down (to nearest, 4.997 elements would be refused)
    per_a = draw(st.sampled_from([5.0, 6.0, 8.0] if dim == 2 else [5.0]))
    s["mesh.h_contact_mm"] = float(shown_down(2.0 * a / per_a, 4))
    s["mesh.h_bulk_mm"] = float(f"{radius / draw(st.sampled_from([4.0, 6.0] if dim == 2 else [3.0])):.4g}")
    t_c = hertz.sphere_on_wall(mat, radius, v / 1000.0, wall="rigid").t_c_us
    s["run.duration_us"] = float(f"{t_c * draw(st.sampled_from([0.3, 0.6, 1.2])):.4g}")
    if draw(st.booleans()):
        s["fem.dt_safety"] = draw(st.sampled_from([0.5, 0.9, 1.0]))
    s["run.max_wall_s"] = 20.0  # the CI bound: a run estimated above it is refused with the reason
    return s
