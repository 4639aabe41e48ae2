"""taperchain: impulse propagation and shock absorption in tapered chains.

The top-level package holds only the scene (input) layer and the command line;
the physics lives in ``discrete``, ``meshes``, ``fem`` and ``comparisons``.
"""
__version__ = "0.1.0"
