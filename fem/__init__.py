"""Continuum model: explicit dynamic contact of elastic(-plastic) spheres on dolfinx 0.9.

Status: blocked on this machine. dolfinx 0.9 ships with Debian 13
(``python3-dolfinx``); Debian 12 offers only 0.5.2, which taperchain does not
build on. ``setup.sh`` records why in ``.venv/fem-unavailable``, and
``taperchain run --set solver.kind=fem`` refuses with that reason (exit 2).
"""
from __future__ import annotations

import sys
from pathlib import Path

REQUIRED_DOLFINX = (0, 9)


def unavailable_reason() -> str | None:
    """None if dolfinx ≥ 0.9 imports here, else why the FEM solver cannot run."""
    marker = Path(sys.prefix) / "fem-unavailable"
    if marker.exists():
        return marker.read_text().strip()
    try:
        import dolfinx
    except ImportError:
        return "dolfinx is not installed (run setup.sh on Debian 13)"
    version = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
    if version < REQUIRED_DOLFINX:
        return f"dolfinx {dolfinx.__version__} is older than 0.9"
    return None
