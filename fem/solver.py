"""The FEM solver's entry in the solver registry (taperchain/solvers.py).

The explicit dynamic-contact continuum model is being built on the
``fem-core`` branch; until it lands here, ``solver.kind = "fem"`` is refused
with that reason.
"""
from __future__ import annotations

from taperchain.errors import SceneError

NAME = "fem"


def check(scene) -> None:
    raise SceneError("solver.kind", 'the FEM solver is not part of this build yet; allowed here: "discrete"')


def solve(scene, *, series=(), progress=None):
    check(scene)
