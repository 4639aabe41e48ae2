"""Test-session configuration.

NUMBA_CPU_NAME = generic: numba compiles for the generic x86-64 target, not the host CPU, so that the
bit-for-bit pins (tests/data/default_path.json, the BEFORE values of test_damping.py, the pins of
test_restitution_table.py and test_kernel_speedpaths.py) hold on any x86-64 machine. On the host target the
kernels' fastmath={"contract"} fuses a·b + c into FMA instructions where the CPU has them, and the last bits
then depend on the machine: measured on this development machine (AVX2 + FMA) against generic, E_K differs by
1e-16 … 3.2e-14 relative (n = 10 largest), the energy error by up to 7e-5 relative, and every recorded series'
digest. The LLVM that compiles is pinned with llvmlite in requirements.lock. The FEM kernels' cost is the same
within the noise of this machine (0.30–0.34 s against 0.26–0.31 s for a 6 µs plastic impact). The variable
must be set before numba is imported, hence here; subprocesses (mpiexec, the CLI) inherit it.

Hypothesis profiles of the property tests (tests/property/; docs/hard_cases.md, "Fuzzed"):

    pytest tests/property                              # "default": the CI part, ≤ 3 min on the 2-core test machine
    pytest tests/property --hypothesis-profile=long    # the nightly run: 10× the examples, drawn afresh

A profile's ``max_examples`` is the multiplier of each property test's own example count
(``fuzz_strategies.examples``). The default profile is derandomized (the same examples every run,
so a CI failure reproduces as seen); the long one draws new examples each night. Neither shrinks a
failure (a shrink re-runs the scene many times: minutes for an FEM one): each prints the failing example
as drawn, with the command line that reproduces it, and a ``@reproduce_failure`` blob.
Registered here, at the root of the tests, because pytest loads this file before the hypothesis
plugin reads ``--hypothesis-profile``.
"""
import os

os.environ["NUMBA_CPU_NAME"] = "generic"


# The order the test files start in, for the two workers of pytest-xdist (pyproject.toml's addopts).
#
# Each worker takes whole files (``--dist loadfile``) from one queue in collection order
# (``--no-loadscope-reorder``). The suite's time is mostly numba compiling kernels and FEM steps, spread very
# unevenly over the files, so the files measured to cost most start first and the cheap ones fill in at the
# end: the two workers then finish together instead of one waiting for the other's last long file. A file
# not listed here keeps its place after the listed ones; a stale list costs time, never a test.

#: The costliest files, most expensive first, from one profiled clean-cache run on the 2-core development
#: machine (CPU seconds of the test process and its subprocesses, numba compiling included; every kernel
#: is in numba's on-disk cache, so a kernel is compiled by whichever file asks for it first).
COSTLIEST_FIRST = (
    "tests/comparisons/test_seed_numbers.py",          # 136 s: 127 s of it numba compiling
    "tests/discrete/test_restitution_table.py",        # 118 s: 116 s of it numba compiling
    "tests/discrete/test_feature_batch.py",            # 105 s: 105 s of it numba compiling
    "tests/discrete/test_continuum_kernel.py",         # 85 s: 85 s of it numba compiling
    "tests/test_cli.py",                               # 75 s: 62 s of it numba compiling
    "tests/discrete/test_batch.py",                    # 72 s: 72 s of it numba compiling
    "tests/fem/test_finite_strain.py",                 # 60 s
    "tests/discrete/test_sweep.py",                    # 56 s: worker processes, a SIGKILL
    "tests/fem/test_mpi.py",                           # 42 s: 22 s of it numba compiling, mpiexec -n 2 runs
    "tests/discrete/test_stepping_and_stability.py",   # 38 s: 26 s of it numba compiling
    "tests/discrete/test_damping.py",                  # 32 s: 31 s of it numba compiling
    "tests/hybrid/test_hybrid_mpi.py",                 # 31 s: mpiexec -n 2 runs
    "tests/test_faults.py",                            # 29 s: subprocesses
    "tests/comparisons/test_accuracy_parts.py",        # 27 s
    "tests/comparisons/test_contact_calibration.py",   # 25 s
    "tests/fem/test_taylor.py",                        # 25 s
    "tests/fem/test_plane_strain.py",                  # 23 s
    "tests/fem/test_plasticity.py",                    # 20 s
    "tests/fem/test_finite_strain_3d.py",              # 20 s: 15 s of it numba compiling
    "tests/test_reproducible.py",                      # 19 s: 11 s of it numba compiling
    "tests/test_impact.py",                            # 19 s: 15 s of it numba compiling
    "tests/fem/test_heating.py",                       # 18 s
    "tests/discrete/test_hard_cases.py",               # 17 s: 10 s of it numba compiling
    "tests/fem/test_chain.py",                         # 17 s
    "tests/discrete/test_solver.py",                   # 16 s: 16 s of it numba compiling
    "tests/property/test_fuzz_scenes.py",              # 16 s: 13 s of it numba compiling
    # not measured there (their servers' CPU is not their children's): early, not at the end
    "tests/test_notebook.py",                          # a Jupyter kernel runs both solvers
    "tests/comparisons/test_report.py",                # a headless browser
    "tests/test_docs.py",                              # Sphinx, the api.md doctests
)


def pytest_collection_modifyitems(session, config, items):
    rank = {name: k for k, name in enumerate(COSTLIEST_FIRST)}
    position = {}
    for index, item in enumerate(items):
        position.setdefault(item.nodeid.split("::", 1)[0], index)

    def key(item):
        name = item.nodeid.split("::", 1)[0]
        return rank.get(name, len(rank)), position[name]

    items.sort(key=key)   # stable: the tests of a file keep their order
from hypothesis import HealthCheck, Phase, settings  # noqa: E402  (after the variable: hypothesis imports no numba)

_COMMON = dict(deadline=None, print_blob=True, database=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
_NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]  # a shrink re-runs a failing scene many times: minutes
settings.register_profile("default", max_examples=1, derandomize=True, phases=_NO_SHRINK, **_COMMON)
settings.register_profile("long", max_examples=10, derandomize=False, phases=_NO_SHRINK, **_COMMON)
settings.load_profile("default")
