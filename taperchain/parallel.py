"""Which MPI rank this process is, read from the launcher's environment (no MPI import).

Under ``mpiexec -n K taperchain run …`` every rank runs the command and the
solver's collective work; only rank 0 prints, reports progress and writes
the output folder. MPICH's Hydra launcher sets ``PMI_RANK``; a plain
(serial) process is rank 0.
"""
from __future__ import annotations

import os

#: Environment variables that carry the rank (MPICH/Hydra and PMIx launchers).
RANK_VARIABLES = ("PMI_RANK", "PMIX_RANK")


def rank() -> int:
    """This process's rank in the launch (0 when not launched by mpiexec)."""
    for name in RANK_VARIABLES:
        value = os.environ.get(name)
        if value is not None and value.strip().isdigit():
            return int(value)
    return 0


def is_writer() -> bool:
    """Whether this process prints and writes (rank 0)."""
    return rank() == 0
