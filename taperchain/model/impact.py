"""Observables of a single impact: one sphere on a wall (or between two walls), or two spheres, one struck.

A chain's headline numbers (E_K, t_peak_us, F_out: :mod:`.run`) describe a
pulse transmitted from the head to the tail grain. With one body there is
no chain to transmit through: the head is the tail, E_K = 1 at t = 0 by
definition, which says nothing (:func:`warnings`). What one impact does
say is read off its first contact, the *struck contact* (the first that
closes by the one definition of :mod:`.events`):

- the contact time t_c = t_off − t_on (µs), :func:`.events.first_contact`;
- the peak force F_max = max |F| over [t_on, t_off) (kN);
- the restitution coefficient, the relative normal speed after over before::

      e = −(v_l − v_r)_after / (v_l − v_r)_before

  with v_l, v_r the velocities along the chain axis of the contact's left
  and right body (a wall: 0), "before" the largest closing speed up to t_on
  (the free-flight speed: the force below the closing threshold has
  already slowed the bodies a little by t_on) and "after" the last sample
  before any contact closes again (free flight: the centres of mass move at
  constant speed, so this sample holds every bit of the impulse, also the
  part below the opening threshold). e is
  undefined (None) where another contact closes while the struck one is
  closed (not an isolated impact: two grains against a tail wall), or where
  the struck contact has not opened by the end of the record;
- the residual indentation δ_p (mm): the bodies' approach while the contact
  was closed, ∫ (v_l − v_r) dt over [t_on, t_off] (trapezoid rule). An
  elastic contact unloads along its loading curve, so it opens at the
  overlap it closed at and δ_p = 0: reported as exactly 0 where the contact
  law is elastic (``plastic=False``). For a plastic contact the integral
  starts at the overlap of the closing threshold, (CONTACT_ON_FRACTION)^{2/3}
  = 1 % of the maximum overlap of a Hertzian loading: δ_p is low by that.

Units: µs, mm/µs, kN, mm.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .events import closed, first_contact

#: The scenes with impact observables: at most this many bodies (one sphere on a wall, two spheres).
IMPACT_BODIES = 2
#: The observables an impact gives (Observables' field names).
IMPACT_OBSERVABLES = ("restitution_e", "t_contact_us", "F_max_kN", "delta_p_mm")


def is_impact(grains: int) -> bool:
    """Whether a scene of ``grains`` bodies has impact observables (1 or 2 bodies)."""
    return 1 <= grains <= IMPACT_BODIES


def warnings(grains: int) -> list[str]:
    """Why E_K and t_peak_us mean nothing for this scene (empty when they do): one line each."""
    if grains == 1:
        return ["one body: E_K = 1 and t_peak_us = 0 by definition (the head is the tail, there is no chain to "
                "transmit through); read restitution_e, t_contact_us, F_max_kN and delta_p_mm instead"]
    return []


@dataclass(frozen=True)
class ImpactRecord:
    """What a solver recorded of a one- or two-body run, on one set of sample times.

    t_us (n,); velocity_mm_us (n, bodies): each body's (centre-of-mass) velocity along the chain axis,
    towards the tail positive; contacts: (left, right) of each force column (−1 the head wall, ``bodies``
    the tail wall); force_kN (n, len(contacts)): each contact's force (compressive positive).
    """

    t_us: np.ndarray
    velocity_mm_us: np.ndarray
    contacts: tuple
    force_kN: np.ndarray

    def relative_speed(self, k: int) -> np.ndarray:
        """(n,) the closing speed v_l − v_r of contact ``k`` (a wall does not move)."""
        left, right = self.contacts[k]
        bodies = self.velocity_mm_us.shape[1]
        v_l = self.velocity_mm_us[:, left] if left >= 0 else 0.0
        v_r = self.velocity_mm_us[:, right] if right < bodies else 0.0
        return v_l - v_r + np.zeros(len(self.t_us))


def impact_observables(record: ImpactRecord, *, plastic: bool) -> dict:
    """{restitution_e, t_contact_us, F_max_kN, delta_p_mm} of the struck contact (module docstring; None
    where undefined). ``plastic``: whether the contact law can leave a residual indentation."""
    out = dict.fromkeys(IMPACT_OBSERVABLES)
    t = np.asarray(record.t_us, dtype=float)
    force = np.asarray(record.force_kN, dtype=float).reshape(len(t), len(record.contacts))
    events = [first_contact(t, force[:, k]) for k in range(len(record.contacts))]
    closing = [(on, k) for k, (on, _) in enumerate(events) if on is not None]
    if not closing:
        return out
    t_on, k = min(closing)
    t_off = events[k][1]
    i_on = int(np.searchsorted(t, t_on))
    if t_off is None:
        out["F_max_kN"] = float(np.max(np.abs(force[i_on:, k])))
        return out
    i_off = int(np.searchsorted(t, t_off))
    out["t_contact_us"] = t_off - t_on
    out["F_max_kN"] = float(np.max(np.abs(force[i_on:i_off, k])))
    speed = record.relative_speed(k)
    out["delta_p_mm"] = float(np.trapezoid(speed[i_on:i_off + 1], t[i_on:i_off + 1])) if plastic else 0.0
    on = np.column_stack([closed(force[:, j]) for j in range(force.shape[1])])
    others = np.delete(on, k, axis=1)
    if others[i_on:i_off + 1].any():   # another contact closed while this one was: not an isolated impact
        return out
    again = np.flatnonzero(on[i_off + 1:].any(axis=1))
    i_after = i_off + int(again[0]) if len(again) else len(t) - 1
    before = float(np.max(speed[:i_on + 1]))
    if before > 0.0:
        out["restitution_e"] = float(-speed[i_after] / before)
    return out
