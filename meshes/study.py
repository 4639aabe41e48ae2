"""Accuracy versus cost of the chain mesh: sphere volume, contact resolution, meshing time.

Two one-factor sweeps around the scene's sizes (auto or given): the contact
sizes scaled by CONTACT_SCALES at the scene's bulk size, and the bulk sizes
scaled by BULK_SCALES[dim] at the scene's contact size. For each mesh:
the largest |V_mesh/V − 1| over the grains (P1 geometry: expected to fall as
h_bulk², fitted slope in the plot), the fewest elements across an expected
contact radius (a / h_pole, :mod:`meshes.stats`), cells, nodes, worst SICN
quality and the meshing time. Writes ``study.csv`` and ``study.png``.
"""
from __future__ import annotations

import logging
from dataclasses import replace
from pathlib import Path

import numpy as np

from taperchain.errors import SceneError

from .sizing import MeshPlan, estimate_cells

log = logging.getLogger(__name__)

CONTACT_SCALES = (4.0, 2.0, 1.0, 0.5)
BULK_SCALES = {2: (2.0, 1.0, 0.5, 0.25), 3: (2.0, 1.5, 1.0, 0.75)}


def scaled(plan: MeshPlan, chain, *, contact: float, bulk: float) -> MeshPlan:
    """``plan`` with every contact size × contact and every bulk size × bulk (contact ≤ bulk)."""
    h_bulk = plan.h_bulk_mm * bulk
    n = chain.grains
    contacts = tuple(replace(c, h_mm=min(c.h_mm * contact, *(h_bulk[g] for g in (c.left, c.right) if 0 <= g < n)))
                     for c in plan.contacts)
    new = replace(plan, contacts=contacts, h_bulk_mm=h_bulk)
    return replace(new, estimated_cells=estimate_cells(new, chain))


def study_plans(chain, plan, *, max_elements: int) -> list[tuple[float, float, MeshPlan]]:
    """(contact scale, bulk scale, plan) of both sweeps; SceneError if one is too large to mesh."""
    pairs = [(s, 1.0) for s in CONTACT_SCALES] + [(1.0, s) for s in BULK_SCALES[plan.dim] if s != 1.0]
    plans = [(c, b, scaled(plan, chain, contact=c, bulk=b)) for c, b in pairs]
    worst = max(p.estimated_cells for _, _, p in plans)
    if worst > max_elements:
        raise SceneError("mesh.max_elements", f"the finest study mesh would have about {worst:.3g} cells "
                         f"(> {max_elements}); coarsen the scene's mesh sizes or raise mesh.max_elements")
    return plans


def run_study(chain, plan, out: Path, *, max_elements: int) -> list[dict]:
    """Mesh every study plan, write study.csv + study.png to ``out``; returns the rows."""
    from taperchain.output import staged_directory, write_csv

    from .build import generate
    from .session import gmsh_session
    from .stats import measure

    rows = []
    for contact, bulk, p in study_plans(chain, plan, max_elements=max_elements):
        with gmsh_session() as gmsh:
            chain_mesh, seconds = generate(gmsh, chain, p)
            stats = measure(gmsh.model, chain_mesh, p, chain)
        requested = np.repeat([c.h_mm for c in p.contacts], 2)[1:-1]
        rows.append({"contact_scale": contact, "bulk_scale": bulk,
                     "h_contact_min_mm": min(c.h_mm for c in p.contacts if c.refined),
                     "h_bulk_over_R": float(np.max(p.h_bulk_mm / chain.radii_mm)),
                     "cells": stats.cells, "nodes": stats.nodes, "volume_error_max": stats.max_volume_error,
                     "across_min": min(stats.pole_across), "pole_h_over_requested_max": float(np.max(stats.pole_h_mm / requested)),
                     "worst_sicn": stats.worst_sicn, "mesh_s": seconds})
        log.info("study: contact × %g, bulk × %g: %d cells, %.2f s", contact, bulk, stats.cells, seconds)
    with staged_directory(out) as stage:
        write_csv(stage / "study.csv", {k: [r[k] for r in rows] for k in rows[0]})
        plot(rows, stage / "study.png", title=f"{chain.grains} grains, {plan.symmetry}")
    return rows


def plot(rows: list[dict], path: Path, *, title: str) -> None:
    """Three panels: volume error vs h_bulk/R (with fitted slope), resolution vs h_contact, time vs cells."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bulk = sorted((r for r in rows if r["contact_scale"] == 1.0), key=lambda r: r["h_bulk_over_R"])
    contact = sorted((r for r in rows if r["bulk_scale"] == 1.0), key=lambda r: r["h_contact_min_mm"])
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), layout="constrained")
    h = np.array([r["h_bulk_over_R"] for r in bulk])
    err = np.array([r["volume_error_max"] for r in bulk])
    slope = np.polyfit(np.log(h), np.log(err), 1)[0]
    axes[0].loglog(h, err, "o-", label=f"slope {slope:.2f}")
    axes[0].set(xlabel="h_bulk / R", ylabel="max |V_mesh / V − 1|", title="sphere volume")
    axes[0].legend()
    axes[1].loglog([r["h_contact_min_mm"] for r in contact], [r["across_min"] for r in contact], "s-")
    axes[1].set(xlabel="smallest h_contact (mm)", ylabel="elements across contact radius (min)", title="contact patch")
    axes[2].loglog([r["cells"] for r in rows], [r["mesh_s"] for r in rows], "^")
    axes[2].set(xlabel="cells", ylabel="meshing time (s)", title="cost")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
