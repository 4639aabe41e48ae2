"""Hard-sphere approximation versus the soft-sphere (Hertz) chain, over a grid.

The table behind seed Figs 2.2, 2.3 (HSA surfaces), 2.10 (HSA minus numeric,
lossless STC) and 3.2 (DTC HSA surface, against Fig. 3.3). Each row holds

- ``E_K_hsa``: the closed form (eq. 2.7, Fig. 2.3's reversed form, eq. 3.25);
- ``E_K_event``: the event-driven hard-sphere chain without walls (tail KE
  after its first hit), and ``cascade_holds`` — where False the closed form's
  assumption of one collision per grain fails even for hard spheres;
- ``E_K_numeric``: :func:`discrete.solver.solve` (first peak of the tail KE,
  seed §2.3.2) for the same chain with the scene's walls, exponent, material;
- ``difference`` = E_K_hsa − E_K_numeric (the sign of seed Fig. 2.10 is not
  legible in the OCR; plot −difference for numeric − HSA).

No plotting here; the figures work plots the rows.
"""
from __future__ import annotations

import itertools

from taperchain.model.scene import chain_of, load_scene

from . import hardsphere
from .eventdriven import simulate
from .solver import solve


def hsa_energy_ratio(kind: str, grains: int, taper: float, interstitial: float, *, small_end: bool = False) -> float:
    """The closed-form E_K of a simple (eq. 2.7, Fig. 2.3) or decorated (eq. 3.25) chain."""
    if kind == "simple":
        return float(hardsphere.simple_lossless(grains, taper, small_end=small_end))
    if small_end:
        raise ValueError("the seed's decorated HSA (eq. 3.25) is for impacts on the large end only")
    return float(hardsphere.decorated(grains, taper, interstitial))


def hsa_versus_numeric(kind: str = "simple", *, grains=range(3, 21), tapers=(0.0, 0.025, 0.05, 0.075, 0.1),
                       interstitials=(0.5,), small_end: bool = False, overrides=()) -> list[dict]:
    """Rows of E_K(HSA), E_K(event-driven), E_K(soft spheres) over N × q (× f).

    ``kind``: "simple" (``interstitials`` ignored) or "decorated" (odd N only;
    even N are skipped). ``overrides``: extra scene settings for the soft run
    (e.g. ``["contact.exponent=3"]``); the default scene is the seed's (Ti6Al4V,
    10 m/s, elastic walls, Hertz, ω = 0).
    """
    if kind not in ("simple", "decorated"):
        raise ValueError(f"kind must be 'simple' or 'decorated' (got {kind!r})")
    sizes = (None,) if kind == "simple" else tuple(interstitials)
    rows = []
    for n, q, f in itertools.product(grains, tapers, sizes):
        if kind == "decorated" and n % 2 == 0:
            continue
        settings = [f"chain.kind={kind}", f"chain.grains={n}", f"chain.taper={q}",
                    f"impact.end={'small' if small_end else 'large'}"]
        if f is not None:
            settings.append(f"chain.interstitial={f}")
        scene = load_scene(overrides=settings + list(overrides))
        hsa = hsa_energy_ratio(kind, n, q, f, small_end=small_end)
        event = simulate(chain_of(scene), head_wall=False, tail_wall=False)
        numeric = solve(scene).observables.E_K
        rows.append({"kind": kind, "grains": n, "taper": q, "interstitial": f, "small_end": small_end,
                     "E_K_hsa": hsa, "E_K_event": event.E_K, "cascade_holds": event.cascade_holds,
                     "E_K_numeric": numeric, "difference": hsa - numeric})
    return rows
