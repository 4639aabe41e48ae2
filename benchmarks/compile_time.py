"""CPU seconds numba takes to compile the discrete kernels (docs/architecture.md, "Compile time").

    .venv/bin/python benchmarks/compile_time.py            # both parts
    .venv/bin/python benchmarks/compile_time.py single     # the single-chain kernels of seven scenes
    .venv/bin/python benchmarks/compile_time.py batched    # the batched kernel, a clean on-disk cache

Run it in a checkout of each commit to compare them (``PYTHONPATH=that/checkout``). Times are the
process's CPU time (``time.process_time``), not the wall clock, so that a shared machine's load does not
enter them; numba compiles in the calling thread.

- **single**: numba's ``numba:compile`` events (outermost only) around ``discrete.solver.solve`` of each
  scene below, after one warm-up solve that pays numba's own first-compile set-up (and the default
  kernel: its row is 0).
- **batched**: ``solve_many`` on two chains of each group, with ``NUMBA_CACHE_DIR`` a new empty folder,
  so that nothing comes from numba's on-disk cache.

Prints one JSON object per part. ``NUMBA_CPU_NAME=generic`` as in the tests.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time

os.environ.setdefault("NUMBA_CPU_NAME", "generic")
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="taperchain_numba_")   # before numba is imported

from numba.core import event  # noqa: E402

from discrete import solver  # noqa: E402
from taperchain.model.scene import load_scene  # noqa: E402

#: name: (scene overrides, series asked for)
SINGLE = {
    "default": ([], ()),
    "velocities": ([], ("velocities",)),
    "forces+energy": ([], ("velocities", "contact_forces", "energy")),
    "lossy": (["contact.restitution=0.8"], ()),
    "yoshida": (['run.integrator="yoshida4"'], ()),
    "no tail wall": (['walls.tail="none"'], ()),
    "fem-calibrated": (["chain.grains=5", "chain.taper=0.07", 'contact.restitution="fem-calibrated"'], ()),
    "continuum-plastic": (["chain.grains=5", "chain.taper=0.07", 'contact.law="continuum-plastic"'], ()),
}
#: name: overrides of the two-chain groups of the batched kernel
BATCHED = {
    "lossless": [],
    "omega": ["contact.restitution=0.9"],
    "kuwabara-kono": ['contact.damping="kuwabara-kono"', "contact.damping_time_us=0.001"],
}


class _Outermost(event.Listener):
    """CPU seconds inside outermost numba compiles."""

    def __init__(self):
        self.seconds, self._depth, self._start = 0.0, 0, 0.0

    def on_start(self, event_):
        self._depth += 1
        if self._depth == 1:
            self._start = time.process_time()

    def on_end(self, event_):
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.process_time() - self._start


def single() -> dict:
    solver.solve(load_scene(None, ["chain.grains=2"]))   # numba's set-up, not counted
    listener = _Outermost()
    event.register("numba:compile", listener)
    out = {}
    for name, (sets, series) in SINGLE.items():
        before = listener.seconds
        solver.solve(load_scene(None, sets), series=series)
        out[name] = round(listener.seconds - before, 2)
    event.unregister("numba:compile", listener)
    return out | {"total": round(sum(out.values()), 2)}


def batched() -> dict:
    out = {}
    base = ["chain.grains=10", "chain.taper=0.05"]
    for name, sets in BATCHED.items():
        scenes = [load_scene(None, [*base, *sets, f"impact.velocity_m_s={v}"]) for v in (5.0, 10.0)]
        start = time.process_time()
        solver.solve_many(scenes)
        out[name] = round(time.process_time() - start, 1)
    return out


if __name__ == "__main__":
    parts = sys.argv[1:] or ["single", "batched"]
    for part in parts:
        if part not in ("single", "batched"):
            print(f"part: {part!r} is not one of single, batched", file=sys.stderr)
            sys.exit(2)
        print(json.dumps({part: single() if part == "single" else batched()}))
