"""Chain geometry: radii, masses, initial positions and contact strengths.

Seed §2.2 (simple tapered chain, STC), §3.1 and Appendix B (decorated, DTC),
§1.3.4 (walls as spheres of infinite radius). Grains are numbered from the
impacted (head) end, index 0, to the tail, index N−1; the chain axis z points
from head to tail; the head grain touches the head wall's plane z = 0. All
grains start at rest and just touching.

The contact strength of every pair and wall is the seed's a = 2/(5D)·√R*
(:func:`taperchain.model.hertz.strength`): a pair has R* = R_i R_j/(R_i + R_j)
and the same-material D; an elastic wall R* = R and the same D; a rigid wall
keeps only the grain's compliance (D/2), so a_rigid = 2·a_elastic.

Units: mm, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import hertz
from .materials import Material

WALL_KINDS = ("elastic", "rigid", "none")


@dataclass(frozen=True)
class Chain:
    """A row of spheres between two walls.

    Attributes
    ----------
    radii_mm : (N,) radii, head first.
    material : grain material (walls of kind "elastic" are of it too).
    head_wall, tail_wall : "elastic", "rigid" or "none".
    """

    radii_mm: np.ndarray
    material: Material
    head_wall: str = "elastic"
    tail_wall: str = "elastic"

    def __post_init__(self):
        radii = np.ascontiguousarray(self.radii_mm, dtype=float)
        radii.setflags(write=False)
        object.__setattr__(self, "radii_mm", radii)

    @property
    def grains(self) -> int:
        return len(self.radii_mm)

    @property
    def masses_mg(self) -> np.ndarray:
        """(N,) m = 4/3·π·r³·ρ."""
        return 4.0 / 3.0 * math.pi * self.radii_mm**3 * self.material.density_mg_mm3

    @property
    def centres_mm(self) -> np.ndarray:
        """(N,) initial centre positions z, head grain touching z = 0 (the head wall)."""
        r = self.radii_mm
        return np.cumsum(r) + np.concatenate(([0.0], np.cumsum(r)[:-1]))

    @property
    def length_mm(self) -> float:
        """Wall-to-wall length, Σ 2r (seed Fig. 2.1: L)."""
        return float(2.0 * self.radii_mm.sum())

    @property
    def pair_radii_mm(self) -> np.ndarray:
        """(N−1,) reduced radius R* of each neighbour pair (i, i+1)."""
        r = self.radii_mm
        return r[:-1] * r[1:] / (r[:-1] + r[1:])

    @property
    def pair_masses_mg(self) -> np.ndarray:
        """(N−1,) reduced mass m* of each neighbour pair."""
        m = self.masses_mg
        return m[:-1] * m[1:] / (m[:-1] + m[1:])

    @property
    def pair_strengths(self) -> np.ndarray:
        """(N−1,) a of each neighbour pair (i, i+1), kN/mm^n."""
        return hertz.strength(self.pair_radii_mm, self.material.compliance_mm2_kN)

    def wall_kind(self, end: str) -> str:
        return self.head_wall if end == "head" else self.tail_wall

    def wall_compliance(self, end: str) -> float:
        """D of the grain–wall contact at ``end`` (inf where there is no wall)."""
        kind = self.wall_kind(end)
        if kind == "none":
            return math.inf
        d = self.material.compliance_mm2_kN
        return d if kind == "elastic" else 0.5 * d

    def wall_strength(self, end: str) -> float:
        """a of the head or tail wall contact (0 where there is no wall)."""
        if self.wall_kind(end) == "none":
            return 0.0
        radius = self.radii_mm[0] if end == "head" else self.radii_mm[-1]
        return float(hertz.strength(radius, self.wall_compliance(end)))


def cascade_speeds(masses_mg, speed_mm_us: float) -> np.ndarray:
    """Hard-sphere grain speeds along the chain, v_{i+1} = 2 m_i/(m_i + m_{i+1})·v_i (seed §2.2, the
    hard-sphere approximation: each collision an elastic two-body one with the next grain at rest).

    An upper bound of each grain's speed in a Hertz chain, so of each contact's closing speed
    (contact i–i+1 closes at most at v_i): what time steps and contact-size estimates use. mm/µs.
    """
    m = np.asarray(masses_mg, dtype=float)
    gains = 2.0 * m[:-1] / (m[:-1] + m[1:])
    return speed_mm_us * np.concatenate(([1.0], np.cumprod(gains)))


def simple_radii(grains: int, taper: float, head_radius_mm: float, *, small_end: bool = False) -> np.ndarray:
    """Simple tapered chain, seed §2.2: r_{i+1} = (1 − q)·r_i from the head.

    With ``small_end`` the impulse enters at the small end and the chain grows,
    r_{i+1} = (1 + q)·r_i (seed Fig. 2.3).
    """
    ratio = (1.0 + taper) if small_end else (1.0 - taper)
    return head_radius_mm * ratio ** np.arange(grains, dtype=float)


def decorated_radii(grains: int, taper: float, interstitial: float, head_radius_mm: float,
                    *, small_end: bool = False) -> np.ndarray:
    """Decorated tapered chain, seed §3.1 and Appendix B (N odd).

    The large grains (positions 0, 2, …, N−1) taper as r_{i+2} = (1 − q_d)·r_i;
    every interstitial grain (1, 3, …) has radius f·r_smallest-large-grain.
    With ``small_end`` the large grains grow by (1 + q_d) from the head and the
    head grain is the smallest large grain.
    """
    large = simple_radii((grains + 1) // 2, taper, head_radius_mm, small_end=small_end)
    radii = np.empty(grains)
    radii[0::2] = large
    radii[1::2] = interstitial * large.min()
    return radii
