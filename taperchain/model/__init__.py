"""The solver-neutral model layer: what a scene means, before any solver sees it.

It holds the typed scene schema (:mod:`.scene`), the materials with all their
constants (:mod:`.materials`), the chain geometry (:mod:`.chain`), the Hertz
closed forms (:mod:`.hertz`), the units (:mod:`.units`), the first-peak
refinement every solver shares (:mod:`.peaks`) and the result every solver
returns (:mod:`.run`). Nothing here imports a solver, a mesher or a renderer.
"""
