"""The ``taperchain`` command line.

Subcommands live in the modules named in :data:`COMMANDS`, imported only when
used (so ``taperchain run`` never imports gmsh or pyvista). Each module has
``add_arguments(parser)`` and ``main(args) -> int``.

Bad input (a :class:`~taperchain.errors.SceneError`) prints one line naming
the key and exits with status 2, leaving no output behind.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import sys

from .errors import SceneError, UnavailableError

COMMANDS = {
    "run": ("taperchain.commands.run", "run one scene (default: the built-in scene)"),
    "sweep": ("taperchain.commands.sweep", "parameter sweep over scene keys (resumable, parallel)"),
    "figures": ("comparisons.figures", "regenerate the seed's figures (PNG + PDF + CSV)"),
    "accuracy": ("comparisons.accuracy", "accuracy versus wall time of every solver knob"),
    "bench": ("taperchain.commands.bench", "speed benchmarks (ratios measured in one run)"),
    "mesh": ("taperchain.commands.mesh", "gmsh model of a scene's chain (axisymmetric or 3-D)"),
    "compare": ("comparisons.head_velocity", "head-particle velocity of two runs: RMS difference (seed Fig. 4.4)"),
}


def add_scene_arguments(parser: argparse.ArgumentParser, *, scene_optional: bool = True) -> None:
    """The scene file and ``--set section.key=value`` overrides, shared by subcommands."""
    parser.add_argument("scene", nargs="?" if scene_optional else None, default=None,
                        help="scene TOML file (default: the built-in default scene)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scene key, e.g. --set chain.grains=20 (repeatable)")


def build_parser(argv_command: str | None = None) -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="taperchain", description="Impulses in tapered granular chains: discrete Hertz chain, meshes, figures, accuracy studies.")
    parser.add_argument("--version", action="version", version=f"taperchain {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress and details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == argv_command:  # import only the module that is used
            importlib.import_module(module).add_arguments(p)
        else:
            p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:  # plain `taperchain` runs the built-in default scene
        argv = ["run"]
    command = next((a for a in argv if a in COMMANDS), None)
    parser = build_parser(command)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="taperchain: %(message)s")
    if args.command is None:
        parser.print_help()
        return 2
    module = importlib.import_module(COMMANDS[args.command][0])
    try:
        return int(module.main(args) or 0)
    except SceneError as exc:
        print(f"taperchain: error: {exc}", file=sys.stderr)
        return 2
    except UnavailableError as exc:
        print(f"taperchain: unavailable: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("taperchain: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
