"""What numba's on-disk cache keys a compiled kernel by, and how a kernel reaches its specialised parts.

numba (``cache=True``) keys a compiled function by its signature, its bytecode, the values in its
closure (pickled) and the time stamp of its own source file. Two consequences for kernels assembled
from factories' functions (kernel.py, batch.py):

- An edit to a module whose functions a kernel inlines would go unseen: :data:`SOURCE_STAMP`, a hash
  of every module of this package, is part of each cached kernel's key (:func:`variant_key`).
- A compiled function in the closure pickles with a new identity in every process, so the kernel would
  never be found again. The closure therefore holds one number, :func:`variant_key` of the kernel's
  compile-time constants, and the kernel reaches its specialised parts through global names bound in its
  own globals (:func:`cached`), which numba's key does not read: the constants decide what those names are
  bound to, so equal keys mean equal kernels.
"""
from __future__ import annotations

import hashlib
import types
from pathlib import Path

import numba


def source_stamp(directory: Path) -> int:
    """A 60-bit hash of the bytes of every ``*.py`` file in ``directory`` (sorted by name)."""
    digest = hashlib.sha256()
    for path in sorted(directory.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return int(digest.hexdigest()[:15], 16)


#: The stamp of this package's sources, in every cached kernel's closure.
SOURCE_STAMP = source_stamp(Path(__file__).parent)


def variant_key(*constants) -> int:
    """A 60-bit number naming one combination of a kernel's compile-time constants (their ``repr``) in this
    version of the package's sources (:data:`SOURCE_STAMP`): the one number in a cached kernel's closure."""
    return int(hashlib.sha256(repr((SOURCE_STAMP,) + constants).encode()).hexdigest()[:15], 16)


def cached(function: types.FunctionType, options: dict, **names):
    """``function`` compiled by numba with ``options`` and kept in its on-disk cache, with ``names`` bound in
    its globals (:func:`with_globals`): the kernel's specialised parts, named in its body."""
    return numba.njit(cache=True, **options)(with_globals(function, **names))


def with_globals(function: types.FunctionType, **names) -> types.FunctionType:
    """``function`` with ``names`` added to its globals: the same code, closure and defaults."""
    return types.FunctionType(function.__code__, {**function.__globals__, **names}, function.__name__,
                              function.__defaults__, function.__closure__)
