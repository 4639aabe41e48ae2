"""Discrete Hertz-chain reference solver (seed §1.3, chapters 2-3, Appendix A/B).

Units everywhere: mm, µs, mg, kN, J (1 kN = 1 mg·mm/µs², 1 J = 1 kN·mm).
This package imports no dolfinx, gmsh or pyvista.
"""
