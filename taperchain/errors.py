"""Errors a user can fix: each carries the offending key and prints as one line."""


class SceneError(ValueError):
    """Bad input: ``key`` names the scene key (``section.key``) at fault."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


class UnavailableError(RuntimeError):
    """A requested capability cannot run on this machine (e.g. no dolfinx ≥ 0.9)."""
