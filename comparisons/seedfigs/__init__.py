"""The seed's figures, one module per chapter (ch1, ch2, ch3, appendix D in ch3).

Each figure function takes a :class:`~comparisons.seedfigs.common.Context`
and returns a :class:`~comparisons.seedfigs.common.FigureResult`; the
registry that maps figure ids to them is in :mod:`comparisons.figures`.
"""
