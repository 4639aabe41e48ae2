"""A gmsh session: initialise, set deterministic options, always finalise.

gmsh is one process-wide library; whoever meshes owns its lifetime::

    with gmsh_session() as gmsh:
        model = gmsh.model
        ...

Options: no terminal output, no user configuration files, one thread, a
fixed random seed and fixed algorithms (Frontal-Delaunay surfaces, Delaunay
volumes), sizes from the mesh fields only (:mod:`meshes.sizing`), .msh 4.1.
The same scene then gives the same mesh, node for node.
"""
from __future__ import annotations

import contextlib

OPTIONS = {
    "General.Terminal": 0,
    "General.NumThreads": 1,
    "Mesh.MaxNumThreads1D": 1,
    "Mesh.MaxNumThreads2D": 1,
    "Mesh.MaxNumThreads3D": 1,
    "Mesh.RandomSeed": 1,
    "Mesh.Algorithm": 6,
    "Mesh.Algorithm3D": 1,
    "Mesh.MeshSizeFromPoints": 0,
    "Mesh.MeshSizeFromCurvature": 0,
    "Mesh.MeshSizeExtendFromBoundary": 0,
    "Mesh.ElementOrder": 1,
    "Mesh.MshFileVersion": 4.1,
    "Mesh.Binary": 0,
    "Mesh.SaveAll": 0,
}


@contextlib.contextmanager
def gmsh_session(name: str = "taperchain"):
    """Yield the initialised ``gmsh`` module with :data:`OPTIONS`; finalise on exit."""
    import gmsh

    if gmsh.isInitialized():
        raise RuntimeError("gmsh is already initialised: one gmsh_session at a time")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        for key, value in OPTIONS.items():
            gmsh.option.setNumber(key, value)
        gmsh.model.add(name)
        yield gmsh
    finally:
        gmsh.finalize()
