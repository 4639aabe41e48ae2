"""The seed's figures: ch1, ch3 (with appendix D) and ch4 one module each; ch2 a package with one module per topic.

Each figure function takes a :class:`~comparisons.seedfigs.common.Context`
and returns a :class:`~comparisons.seedfigs.common.FigureResult`; the
registry that maps figure ids to them is in :mod:`comparisons.figures`.
"""
