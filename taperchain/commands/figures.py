"""``taperchain figures``: the seed's figures (comparisons/figures.py), with its input checked first.

The figure ids of ``--only`` are checked against the registry before anything
is imported or computed (cli.py has already checked ``--out``), so a typo
costs nothing and writes nothing.
"""
from __future__ import annotations


def add_arguments(parser) -> None:
    from comparisons import figures

    figures.add_arguments(parser)


def main(args) -> int:
    from comparisons import figures

    if not getattr(args, "list", False):
        figures.selected_ids(args.only)   # SceneError naming --only for an unknown id
    return figures.main(args)
