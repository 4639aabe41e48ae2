"""Scenes: the TOML files that say what to simulate, and nothing more.

A scene has sections (``chain``, ``impact``, ``walls``, ``contact``, ``run``,
``outputs``, ``solver``, ``mesh``, ``fem``); every key has a type, a default
and an allowed range, listed in :data:`SCHEMA` (and in ``docs/scenes.md``).
A misspelt key fails at once with a suggestion, never a silent default::

    >>> load_scene(overrides=["chain.grain=20"])
    Traceback (most recent call last):
    ...
    taperchain.errors.SceneError: chain.grain: unknown key (did you mean 'chain.grains'?)

The scene is frozen: a run is a function of its scene.
"""
from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field, make_dataclass
from pathlib import Path
from typing import Any, Callable

from .errors import SceneError

# --------------------------------------------------------------------------
# Key specifications


@dataclass(frozen=True)
class Key:
    """One scene key: its type, default, range check and meaning."""

    kind: str  # "int", "float", "str", "bool", "float|auto", "floats", "strs", "material", "str|auto"
    default: Any
    doc: str
    check: Callable[[Any], str | None] | None = None
    choices: tuple = ()


def _range(lo=None, hi=None, *, lo_open=False, hi_open=False):
    """A check for lo ≤ x ≤ hi (open ends as asked); returns the message or None."""

    def check(x):
        if x == "auto" or x is None:
            return None
        bad = (lo is not None and (x <= lo if lo_open else x < lo)) or (
            hi is not None and (x >= hi if hi_open else x > hi))
        if bad or (isinstance(x, float) and not math.isfinite(x)):
            left = "(" if lo_open else "["
            right = ")" if hi_open else "]"
            return f"must be in {left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"
        return None

    return check


SERIES = ("head_velocity", "positions", "velocities", "kinetic_energy", "contact_forces", "energy")

SCHEMA: dict[str, dict[str, Key]] = {
    "chain": {
        "kind": Key("str", "simple", "simple (STC), decorated (DTC) or custom", choices=("simple", "decorated", "custom")),
        "grains": Key("int", 10, "number of grains N", _range(1, 100000)),
        "taper": Key("float", 0.08, "taper q as a fraction (0.07 = 7 %)", _range(0.0, 1.0, hi_open=True)),
        "interstitial": Key("float", 0.5, "interstitial size f (decorated only): r = f·r_smallest", _range(0.0, 1.0, lo_open=True)),
        "head_radius_mm": Key("float", 5.0, "radius of the impacted-end reference grain", _range(0.0, None, lo_open=True)),
        "radii_mm": Key("floats", None, "custom only: radii, head first"),
        "material": Key("material", "Ti6Al4V", "SiC, Ti6Al4V, Cu, steel, or {E_GPa, nu, density_kg_m3}"),
    },
    "impact": {
        "velocity_m_s": Key("float", 10.0, "initial speed of the head grain", _range(0.0, 1.0e4, lo_open=True)),
        "end": Key("str", "large", "which end is hit: large (seed default) or small (seed Fig. 2.3)", choices=("large", "small")),
    },
    "walls": {
        "head": Key("str", "elastic", "wall behind the head grain", choices=("elastic", "rigid", "none")),
        "tail": Key("str", "elastic", "wall after the tail grain", choices=("elastic", "rigid", "none")),
    },
    "contact": {
        "exponent": Key("float", 2.5, "n of the overlap potential a·δⁿ (2.5 = Hertz)", _range(1.0, 20.0, lo_open=True)),
        "restitution": Key("float", 0.0, "Walton–Braun ω: unloading force is (1 − ω)·loading", _range(0.0, 1.0, hi_open=True)),
        "unloading_switch": Key("str", "located", "where the ω jump happens: located (turn of δ found between steps, 2nd order) or seed (first step after the turn, Appendix A, 1st order)", choices=("located", "seed")),
    },
    "run": {
        "duration_us": Key("float|auto", "auto", "simulated time; auto = until the first-peak observables are known", _range(0.0, 1.0e9, lo_open=True)),
        "timestep_us": Key("float|auto", "auto", "time step; auto = contact_time_fraction × shortest Hertz contact time", _range(0.0, None, lo_open=True)),
        "contact_time_fraction": Key("float", 1.0 / 1500.0, "auto time step as a fraction of the shortest contact time", _range(0.0, 0.1, lo_open=True)),
        "integrator": Key("str", "verlet", "velocity Verlet (seed §1.3.5) or 4th-order symplectic", choices=("verlet", "yoshida4")),
    },
    "outputs": {
        "series": Key("strs", ["head_velocity"], f"time series written with --out, from {', '.join(SERIES)}", choices=SERIES),
        "interval_us": Key("float|auto", "auto", "sampling interval of the series; auto = about 2000 samples", _range(0.0, None, lo_open=True)),
    },
    "solver": {
        "kind": Key("str", "discrete", "discrete (Hertz chain) or fem (dolfinx continuum)", choices=("discrete", "fem")),
    },
    "mesh": {
        "dim": Key("int", 2, "2 = axisymmetric (r, z), 3 = full 3-D", choices=(2, 3)),
        "h_contact_mm": Key("float|auto", "auto", "element size at the contact poles", _range(0.0, None, lo_open=True)),
        "h_bulk_mm": Key("float|auto", "auto", "element size in the sphere bulk", _range(0.0, None, lo_open=True)),
        "symmetry": Key("str", "full", "3-D only: full spheres, or a half (y ≥ 0) or quarter (x, y ≥ 0) with symmetry planes", choices=("full", "half", "quarter")),
        "wall_size_mm": Key("float|auto", "auto", "elastic wall block depth and half-width; auto = diameter of the grain it touches", _range(0.0, None, lo_open=True)),
        "patch_factor": Key("float", 3.0, "radius of the tagged contact patches / expected Hertz contact radius", _range(1.0, 100.0)),
        "grading": Key("float", 0.3, "growth of the element size with distance from a contact pole, dh/dd (mm per mm)", _range(0.0, 1.0, lo_open=True)),
        "max_elements": Key("int", 5000000, "refuse to mesh when the estimated element count is larger", _range(1, None)),
    },
    "fem": {
        "degree": Key("int", 1, "Lagrange degree of the displacement", choices=(1, 2)),
        "dt_safety": Key("float", 0.5, "time step as a fraction of the stable one", _range(0.0, 1.0, lo_open=True)),
    },
}


# --------------------------------------------------------------------------
# Materials given inline

MATERIAL_KEYS = ("E_GPa", "nu", "density_kg_m3")


def _check_material(value) -> str | None:
    from discrete.materials import MATERIALS

    if isinstance(value, str):
        if value not in MATERIALS:
            near = difflib.get_close_matches(value, MATERIALS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            return f"unknown material {value!r}; allowed: {', '.join(MATERIALS)} or an inline table {{{', '.join(MATERIAL_KEYS)}}}{hint}"
        return None
    if isinstance(value, dict):
        extra = set(value) - set(MATERIAL_KEYS)
        missing = set(MATERIAL_KEYS) - set(value)
        if extra or missing:
            return f"an inline material needs exactly the keys {', '.join(MATERIAL_KEYS)} (got {', '.join(sorted(value))})"
        for k in MATERIAL_KEYS:
            if not _is_number(value[k]):
                return f"{k} must be a number"
        if not (0 < value["E_GPa"] < 1e4):
            return "E_GPa must be in (0, 10000)"
        if not (-1 < value["nu"] < 0.5):
            return "nu must be in (-1, 0.5)"
        if not (0 < value["density_kg_m3"] < 1e5):
            return "density_kg_m3 must be in (0, 100000)"
        return None
    return "must be a material name or an inline table"


def material_of(value):
    """The :class:`discrete.materials.Material` a scene's ``chain.material`` names."""
    from discrete.materials import MATERIALS, Material

    if isinstance(value, str):
        return MATERIALS[value]
    return Material("custom", value["density_kg_m3"] / 1000.0, float(value["E_GPa"]), float(value["nu"]))


# --------------------------------------------------------------------------
# Type coercion


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _coerce(path: str, spec: Key, value):
    """Check the type and range of one value; return it normalised."""

    def fail(msg):
        raise SceneError(path, f"{msg} (got {value!r})")

    kind = spec.kind
    if kind == "int":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int) or isinstance(value, bool):
            fail("must be an integer")
    elif kind == "float":
        if not _is_number(value):
            fail("must be a number")
        value = float(value)
    elif kind in ("float|auto",):
        if value != "auto":
            if not _is_number(value):
                fail('must be a number or "auto"')
            value = float(value)
    elif kind == "str":
        if not isinstance(value, str):
            fail("must be a string")
    elif kind == "floats":
        if value is not None:
            if not isinstance(value, list) or not value or not all(_is_number(v) for v in value):
                fail("must be a non-empty list of numbers")
            value = [float(v) for v in value]
            if any(v <= 0 or not math.isfinite(v) for v in value):
                fail("every radius must be > 0")
    elif kind == "strs":
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            fail("must be a list of strings")
        bad = [v for v in value if v not in spec.choices]
        if bad:
            fail(f"allowed: {', '.join(spec.choices)}; unknown {bad[0]!r}")
        return list(dict.fromkeys(value))
    elif kind == "material":
        msg = _check_material(value)
        if msg:
            raise SceneError(path, msg)
        return value
    if spec.choices and kind != "strs" and value not in spec.choices:
        near = difflib.get_close_matches(str(value), [str(c) for c in spec.choices], n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        fail(f"allowed: {', '.join(map(str, spec.choices))}{hint}")
    if spec.check is not None:
        msg = spec.check(value)
        if msg:
            fail(msg)
    return value


# --------------------------------------------------------------------------
# The scene object

_SECTION_TYPES = {
    name: make_dataclass(name.capitalize(), [(k, Any) for k in keys], frozen=True)
    for name, keys in SCHEMA.items()
}


@dataclass(frozen=True)
class Scene:
    """A validated scene. ``explicit`` holds the keys the user set."""

    chain: Any
    impact: Any
    walls: Any
    contact: Any
    run: Any
    outputs: Any
    solver: Any
    mesh: Any
    fem: Any
    explicit: frozenset = field(default=frozenset())
    source: str = "<default>"

    def to_dict(self) -> dict:
        """Every key that applies to this scene with its value (defaults included)."""
        skip = not_applicable(self)
        return {s: {k: getattr(getattr(self, s), k) for k in SCHEMA[s] if f"{s}.{k}" not in skip}
                for s in SCHEMA}

    def get(self, path: str):
        section, key = path.split(".", 1)
        return getattr(getattr(self, section), key)

    def replace(self, **values) -> "Scene":
        """A new scene with ``{"section.key": value}`` changed (validated again)."""
        raw = _explicit_dict(self)
        for path, value in values.items():
            _set_path(raw, path, value)
        return build_scene(raw, source=self.source)


def _explicit_dict(scene: Scene) -> dict:
    raw: dict = {}
    for path in scene.explicit:
        _set_path(raw, path, scene.get(path))
    return raw


def _suggest(name: str, options) -> str:
    near = difflib.get_close_matches(name, list(options), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _set_path(raw: dict, path: str, value):
    if "." not in path:
        raise SceneError(path, f"keys are written section.key; sections: {', '.join(SCHEMA)}")
    section, key = path.split(".", 1)
    raw.setdefault(section, {})
    if not isinstance(raw[section], dict):
        raise SceneError(section, "must be a table")
    raw[section][key] = value


def parse_value(text: str):
    """A ``--set`` value: TOML syntax (numbers, lists, quoted strings), else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def build_scene(raw: dict, *, source: str = "<default>") -> Scene:
    """Validate a nested dict of scene keys and fill in the defaults."""
    values: dict[str, dict] = {}
    explicit = set()
    for section, keys in raw.items():
        if section not in SCHEMA:
            raise SceneError(section, f"unknown section{_suggest(section, SCHEMA)}; sections: {', '.join(SCHEMA)}")
        if not isinstance(keys, dict):
            raise SceneError(section, "must be a table of keys")
        for key, value in keys.items():
            path = f"{section}.{key}"
            if key not in SCHEMA[section]:
                options = [f"{section}.{k}" for k in SCHEMA[section]]
                raise SceneError(path, f"unknown key{_suggest(path, options)}; keys of [{section}]: {', '.join(SCHEMA[section])}")
            values.setdefault(section, {})[key] = _coerce(path, SCHEMA[section][key], value)
            explicit.add(path)
    chain = values.get("chain", {})
    if chain.get("kind") == "custom" and chain.get("radii_mm") and "grains" not in chain:
        chain["grains"] = len(chain["radii_mm"])
    sections = {}
    for section, keys in SCHEMA.items():
        given = values.get(section, {})
        sections[section] = _SECTION_TYPES[section](**{k: given.get(k, spec.default) for k, spec in keys.items()})
    scene = Scene(**sections, explicit=frozenset(explicit), source=source)
    _check_consistency(scene)
    return scene


def not_applicable(scene: Scene) -> set[str]:
    """Keys that mean nothing for this scene (and may not be set)."""
    kind = scene.chain.kind
    skip = set()
    if kind != "decorated":
        skip.add("chain.interstitial")
    if kind == "custom":
        skip |= {"chain.taper", "chain.head_radius_mm", "impact.end"}
    else:
        skip.add("chain.radii_mm")
    return skip


def _check_consistency(scene: Scene) -> None:
    """Cross-key rules (decorated needs odd N, custom needs radii, ...)."""
    c = scene.chain
    if c.kind == "decorated" and c.grains % 2 == 0:
        raise SceneError("chain.grains", f"must be odd for a decorated chain (got {c.grains})")
    if c.kind != "decorated" and "chain.interstitial" in scene.explicit:
        raise SceneError("chain.interstitial", f'only for chain.kind = "decorated" (kind is {c.kind!r})')
    if c.kind == "custom":
        if c.radii_mm is None:
            raise SceneError("chain.radii_mm", 'required for chain.kind = "custom": a list of radii, head first')
        if "chain.grains" in scene.explicit and c.grains != len(c.radii_mm):
            raise SceneError("chain.grains", f"is {c.grains} but chain.radii_mm has {len(c.radii_mm)} radii")
        for key in ("chain.taper", "chain.head_radius_mm", "impact.end"):
            if key in scene.explicit:
                raise SceneError(key, 'not used with chain.kind = "custom" (chain.radii_mm gives the radii, head first)')
    elif c.radii_mm is not None:
        raise SceneError("chain.radii_mm", f'only for chain.kind = "custom" (kind is {c.kind!r})')


def load_scene(path: str | Path | None = None, overrides: list[str] = ()) -> Scene:
    """Read a scene file (or the built-in default scene) and apply ``--set`` overrides."""
    raw: dict = {}
    source = "<default>"
    if path is not None:
        path = Path(path)
        source = str(path)
        try:
            raw = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise SceneError("", f"scene file not found: {path}") from None
        except tomllib.TOMLDecodeError as exc:
            raise SceneError("", f"{path}: not valid TOML: {exc}") from None
    for item in overrides:
        if "=" not in item:
            raise SceneError(item, "a --set takes section.key=value")
        key, text = item.split("=", 1)
        _set_path(raw, key.strip(), parse_value(text.strip()))
    return build_scene(raw, source=source)


def chain_of(scene: Scene):
    """The :class:`discrete.chain.Chain` a scene describes (head first)."""
    import numpy as np

    from discrete.chain import Chain, decorated_radii, simple_radii

    c = scene.chain
    small = scene.impact.end == "small"
    if c.kind == "simple":
        radii = simple_radii(c.grains, c.taper, c.head_radius_mm, small_end=small)
    elif c.kind == "decorated":
        radii = decorated_radii(c.grains, c.taper, c.interstitial, c.head_radius_mm, small_end=small)
    else:
        radii = np.asarray(c.radii_mm, dtype=float)
    return Chain(radii, material_of(c.material), scene.walls.head, scene.walls.tail)


def schema_markdown() -> str:
    """The scene reference (docs/scenes.md), generated from :data:`SCHEMA`."""
    lines = ["# Scene keys", "",
             "Generated from `taperchain/scene.py` (`python -m taperchain.scene > docs/scenes.md`).",
             "Set them in a TOML scene file or with `--set section.key=value`.", ""]
    for section, keys in SCHEMA.items():
        lines += [f"## [{section}]", "", "| key | default | meaning |", "|---|---|---|"]
        for key, spec in keys.items():
            meaning = spec.doc + (f" (one of: {', '.join(map(str, spec.choices))})" if spec.choices else "")
            lines.append(f"| `{section}.{key}` | `{spec.default!r}` | {meaning} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    print(schema_markdown())
