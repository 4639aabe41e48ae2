"""The subcommands of ``taperchain``: each module has ``add_arguments(parser)`` and ``main(args) -> int``."""
