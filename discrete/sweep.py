"""``taperchain sweep``: a parameter study over scene keys — batched, parallel, resumable.

    taperchain sweep [SCENE] --grid chain.grains=3:20 --grid chain.taper=0:0.10:0.01 \\
                             --grid contact.restitution=0:0.10:0.01 --seed-materials --out ch2.csv

Every grid point is a scene (the base scene with the point's keys replaced),
validated by :mod:`taperchain.scene` before anything runs or is written.
The points are grouped into batches for the batched kernel (batch.py) and
spread over local processes (``concurrent.futures``) or MPI ranks
(``mpi4py.futures``).

Output: a CSV table, one row per point, with the point's scene keys and
first-peak observables (E_K, F_out_kN, t_peak_us, t_F_out_us, KE_in_J,
dt_us, steps), and ``OUT.json`` beside it with the exact command, the
sweep's identity and the package versions.

Resuming: the CSV is append-only while the sweep runs. Each finished batch
is appended as whole lines in one ``write`` and ``fsync``-ed; every line
ends with the CRC-32 of the rest of the line. Re-running the same command
reads back the valid lines, drops a torn last line, and runs only the
missing points, so a SIGKILL loses at most the batches in flight. When every
point is done the table is rewritten in grid order (atomically).
"""
from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import logging
import math
import os
import sys
import time
import zlib
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from taperchain.errors import SceneError
from taperchain.output import atomic_write_text
from taperchain.progress import Progress
from taperchain.scene import SCHEMA, Scene, build_scene, load_scene, parse_value

from .batch import W, ChainSetup, prepare_kernel, setup_of, solve_batch

log = logging.getLogger(__name__)

#: Scene keys every table carries (grid axes come first, then these).
TABLE_KEYS = (
    "chain.kind", "chain.grains", "chain.taper", "chain.interstitial", "chain.head_radius_mm",
    "chain.material", "impact.velocity_m_s", "impact.end", "walls.head", "walls.tail",
    "contact.exponent", "contact.restitution", "contact.unloading_switch", "run.integrator", "run.timestep_us",
    "run.contact_time_fraction", "run.duration_us",
)
OBSERVABLES = ("E_K", "F_out_kN", "t_peak_us", "t_F_out_us", "KE_in_J", "dt_us", "steps")
#: Chains per job sent to a worker: a few SIMD blocks (resumability granularity).
JOB_CHAINS = 4 * W
#: Seed §1.3.2: Ti6Al4V grains for elastic (ω = 0) runs, SiC for lossy ones.
SEED_MATERIALS = {"elastic": "Ti6Al4V", "lossy": "SiC"}
FORMAT = "taperchain-sweep/1"


# --------------------------------------------------------------------------
# The grid


def _schema_key(key: str):
    """The :class:`~taperchain.scene.Key` of ``section.key``; the scene's error if unknown."""
    section, _, name = key.partition(".")
    if section in SCHEMA and name in SCHEMA[section]:
        return SCHEMA[section][name]
    build_scene({section: {name: None}} if name else {key: None})  # raises the scene's message
    raise SceneError(key, "unknown key")


def _clean(x: float) -> float:
    """start + i·step without the binary noise (0.30000000000000004 → 0.3)."""
    return float(f"{x:.12g}")


def parse_axis(text: str) -> tuple[str, list]:
    """``KEY=start:stop[:step]``, ``KEY=a,b,c`` or ``KEY=[a, b, c]`` (TOML) → (key, values).

    Ranges include stop for integers, and for floats when stop lands on a
    step (to 1e-9 of a step); a float range needs its step.
    """
    if "=" not in text:
        raise SceneError(text, "a --grid takes KEY=start:stop[:step], KEY=a,b,c or KEY=[a, b, c]")
    key, spec = (part.strip() for part in text.split("=", 1))
    kind = _schema_key(key).kind
    if not spec:
        raise SceneError(key, "the grid axis has no values")
    if spec.startswith("["):
        values = parse_value(spec)
        if not isinstance(values, list) or not values:
            raise SceneError(key, f"a TOML list of values must be non-empty, like [1, 2, 3] (got {spec!r})")
    elif ":" in spec and not spec.startswith(("{", '"', "'")):
        values = _parse_range(key, kind, spec)
    else:
        values = [parse_value(part.strip()) for part in spec.split(",")]
        if any(part.strip() == "" for part in spec.split(",")):
            raise SceneError(key, f"empty value in the list {spec!r}")
    return key, values


def _parse_range(key: str, kind: str, spec: str) -> list:
    numeric = kind in ("int", "float", "float|auto")
    if not numeric:
        raise SceneError(key, f"a range start:stop[:step] needs a numeric key (this one is {kind}); list values a,b,c")
    parts = [parse_value(p.strip()) for p in spec.split(":")]
    if len(parts) not in (2, 3) or not all(isinstance(p, (int, float)) and not isinstance(p, bool) for p in parts):
        raise SceneError(key, f"a range is start:stop or start:stop:step with numbers (got {spec!r})")
    if not all(math.isfinite(p) for p in parts):
        raise SceneError(key, f"range bounds must be finite (got {spec!r})")
    start, stop = parts[0], parts[1]
    if kind == "int":
        step = parts[2] if len(parts) == 3 else 1
        if not all(isinstance(p, int) for p in (start, stop, step)):
            raise SceneError(key, f"an integer range takes integer start:stop:step (got {spec!r})")
    else:
        if len(parts) == 2:
            raise SceneError(key, f"a float range needs a step: start:stop:step (got {spec!r})")
        step = parts[2]
    if step == 0 or (stop - start) * step < 0:
        raise SceneError(key, f"the step must be non-zero and go from start towards stop (got {spec!r})")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > 1_000_000:
        raise SceneError(key, f"the range has {count} values; at most 1000000")
    if kind == "int":
        return [start + i * step for i in range(count)]
    return [_clean(start + i * step) for i in range(count)]


def parse_grid(texts: list[str]) -> list[tuple[str, list]]:
    """All ``--grid`` options, each key at most once."""
    axes = [parse_axis(t) for t in texts]
    seen = set()
    for key, _ in axes:
        if key in seen:
            raise SceneError(key, "appears in two --grid options; give each key once")
        seen.add(key)
    return axes


# --------------------------------------------------------------------------
# The plan: every point validated before anything is written


@dataclass(frozen=True)
class Plan:
    """A validated sweep: the points' scenes and chain set-ups, and the table's columns."""

    base: Scene
    axes: list
    seed_materials: bool
    scenes: list
    setups: list
    columns: list
    sweep_id: str

    def row_values(self, index: int) -> list:
        scene = self.scenes[index]
        return [index] + [_cell(scene.get(k)) for k in self.columns[1:len(self.columns) - len(OBSERVABLES) - 1]]


def _cell(value):
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return value


def plan_sweep(base: Scene, axes: list[tuple[str, list]], *, seed_materials: bool = False) -> Plan:
    """Build and validate the scene of every grid point (SceneError on the first bad one)."""
    if seed_materials and any(key == "chain.material" for key, _ in axes):
        raise SceneError("chain.material", "is a grid axis: drop it or drop --seed-materials")
    if seed_materials and "chain.material" in base.explicit:
        raise SceneError("chain.material", "is set by the scene: --seed-materials picks it "
                                           "(Ti6Al4V for ω = 0, SiC otherwise)")
    keys = [key for key, _ in axes]
    total = math.prod(len(v) for _, v in axes)
    if total > 10_000_000:
        raise SceneError(keys[0] if keys else "", f"the grid has {total} points; at most 10000000")
    scenes, setups = [], []
    for combo in itertools.product(*(values for _, values in axes)):
        values = dict(zip(keys, combo))
        if seed_materials:
            restitution = values.get("contact.restitution", base.contact.restitution)
            lossy = isinstance(restitution, (int, float)) and restitution > 0
            values["chain.material"] = SEED_MATERIALS["lossy" if lossy else "elastic"]
        scene = base.replace(**values) if values else base
        scenes.append(scene)
        setups.append(setup_of(scene))
    columns = ["point"] + keys + [k for k in TABLE_KEYS if k not in keys] + list(OBSERVABLES) + ["crc32"]
    identity = json.dumps({"format": FORMAT, "base": base.to_dict(), "axes": axes,
                           "seed_materials": seed_materials}, sort_keys=True, default=str)
    sweep_id = hashlib.sha256(identity.encode()).hexdigest()[:16]
    return Plan(base, axes, seed_materials, scenes, setups, columns, sweep_id)


# --------------------------------------------------------------------------
# The table: append-only lines, each with its CRC


def _format_line(fields: list) -> str:
    """One CSV line (no newline) ending in the CRC-32 of everything before it."""
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="").writerow(["" if f is None else (repr(float(f)) if isinstance(f, float) else f)
                                                    for f in fields])
    body = buffer.getvalue()
    return f"{body},{zlib.crc32(body.encode()):08x}"


def _parse_line(line: str):
    """The fields of a line if it is complete and its CRC matches, else None."""
    if not line.endswith("\n"):
        return None
    body, _, crc = line[:-1].rpartition(",")
    if not body or len(crc) != 8 or f"{zlib.crc32(body.encode()):08x}" != crc:
        return None
    return next(csv.reader([body]))


def _row_fields(plan: Plan, index: int, outcome) -> list:
    return plan.row_values(index) + [outcome.E_K, outcome.F_out_kN, outcome.t_peak_us, outcome.t_F_out_us,
                                     outcome.KE_in_J, outcome.dt_us, outcome.steps]


def read_table(path: str | Path) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a sweep table (CRC column dropped, invalid lines skipped)."""
    with open(path, newline="") as fh:
        header = next(csv.reader([fh.readline()]))
        rows = [fields for fields in map(_parse_line, fh) if fields is not None]
    return header[:-1], rows


def _fsync_dir(path: Path) -> None:
    fd = os.open(path.parent.resolve(), os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_atomically(path: Path, lines: list[str]) -> None:
    tmp = path.with_name(f".{path.name}.part")
    with open(tmp, "w", newline="") as fh:
        fh.writelines(lines)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path)


def _resume(plan: Plan, path: Path) -> dict[int, str]:
    """The valid lines already in ``path`` (point → line); repairs a torn tail."""
    header = ",".join(plan.columns) + "\n"
    if not path.exists():
        _write_atomically(path, [header])
        return {}
    with open(path, newline="") as fh:
        lines = fh.readlines()
    if not lines or lines[0] != header:
        _write_atomically(path, [header])
        return {}
    done: dict[int, str] = {}
    clean = True
    for line in lines[1:]:
        fields = _parse_line(line)
        index = _point_of(fields, plan)
        if index is None or index in done:
            clean = False
            continue
        done[index] = line
    if not clean:  # a torn last line (or worse): keep only the valid lines
        log.info("sweep: dropping %d incomplete line(s) of %s", len(lines) - 1 - len(done), path)
        _write_atomically(path, [header] + list(done.values()))
    return done


def _point_of(fields, plan: Plan) -> int | None:
    """The point a line belongs to, if its scene columns match that point."""
    if fields is None or len(fields) != len(plan.columns) - 1:
        return None
    try:
        index = int(fields[0])
    except ValueError:
        return None
    if not 0 <= index < len(plan.scenes):
        return None
    expected = next(csv.reader([_format_line(plan.row_values(index)).rpartition(",")[0]]))
    return index if fields[:len(expected)] == expected else None


# --------------------------------------------------------------------------
# Running


def _run_job(job: list[tuple[int, ChainSetup]]):
    """Worker side: one batch of points through the batched kernel."""
    outcomes, timing = solve_batch([setup for _, setup in job])
    return [index for index, _ in job], outcomes, timing


def _jobs(plan: Plan, todo: list[int]) -> list[list[tuple[int, ChainSetup]]]:
    """Batches of JOB_CHAINS points of one group, most expensive first."""
    groups: dict[tuple, list[int]] = {}
    for index in todo:
        groups.setdefault(plan.setups[index].group, []).append(index)
    jobs = []
    for members in groups.values():
        members.sort(key=lambda i: plan.setups[i].estimated_steps())
        for start in range(0, len(members), JOB_CHAINS):
            jobs.append([(i, plan.setups[i]) for i in members[start:start + JOB_CHAINS]])

    def cost(job):
        return sum(s.estimated_steps() * s.grains for _, s in job)

    return sorted(jobs, key=cost, reverse=True)


def _executor(workers: int, mpi: bool):
    if mpi:
        from mpi4py.futures import MPIPoolExecutor
        return MPIPoolExecutor()
    import multiprocessing
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"))


def _under_mpi_futures() -> bool:
    """True when started as ``mpirun -n K python -m mpi4py.futures ...`` with K > 1."""
    if "mpi4py.futures" not in sys.modules:
        return False
    from mpi4py import MPI
    return MPI.COMM_WORLD.Get_size() > 1


def versions() -> dict:
    import platform

    import numba
    import numpy

    from taperchain import __version__
    return {"python": platform.python_version(), "numpy": numpy.__version__, "numba": numba.__version__,
            "taperchain": __version__}


def run_sweep(base: Scene, axes: list[tuple[str, list]], out_path: str | Path, *, workers: int | None = None,
              progress: bool = False, mpi: bool | None = None, seed_materials: bool = False,
              command: list[str] | None = None) -> tuple[Path, dict]:
    """Run (or finish) the sweep; returns the table's path and a summary dict.

    ``workers`` local processes (default: every core; 1 = in this process),
    or MPI ranks when ``mpi`` (default: when under ``python -m mpi4py.futures``).
    """
    started = time.perf_counter()
    plan = plan_sweep(base, axes, seed_materials=seed_materials)   # validation: nothing written yet
    out = Path(out_path)
    sidecar = out.with_name(out.name + ".json") if out.suffix != ".csv" else out.with_suffix(".json")
    if sidecar.exists() and out.exists():
        try:
            previous = json.loads(sidecar.read_text()).get("sweep_id")
        except (OSError, ValueError):
            previous = None
        if previous != plan.sweep_id:
            raise SceneError("--out", f"{out} holds another sweep (different scene or grid); "
                                      "choose another --out or remove it")
    elif out.exists():
        raise SceneError("--out", f"{out} exists and is not a sweep table with a {sidecar.name}; "
                                  "choose another --out or remove it")
    mpi = _under_mpi_futures() if mpi is None else mpi
    workers = workers or len(os.sched_getaffinity(0))
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"format": FORMAT, "sweep_id": plan.sweep_id, "command": command or sys.argv,
            "cwd": os.getcwd(), "versions": versions(), "points": len(plan.scenes), "columns": plan.columns[:-1],
            "axes": [{"key": k, "values": v} for k, v in axes], "seed_materials": seed_materials,
            "base_scene": plan.base.to_dict(), "base_source": plan.base.source, "complete": False}
    atomic_write_text(sidecar, json.dumps(meta, indent=1, default=str) + "\n")

    done = _resume(plan, out)
    todo = [i for i in range(len(plan.scenes)) if i not in done]
    jobs = _jobs(plan, todo)
    kinds = {}
    for job in jobs:
        kinds.setdefault(job[0][1].group[1:], job[0][1])
    for setup in kinds.values():
        prepare_kernel(setup)  # compile (or load) once here: forked workers inherit it
    bar = Progress("sweep", force=progress, quiet_s=0.0, start_done=len(done))
    bar(len(done), len(plan.scenes))
    stats = {"grain_steps": 0, "lane_steps": 0, "kernel_s": 0.0}
    fd = os.open(out, os.O_WRONLY | os.O_APPEND)
    try:
        def record(result):
            indices, outcomes, timing = result
            text = "".join(_format_line(_row_fields(plan, i, o)) + "\n" for i, o in zip(indices, outcomes))
            os.write(fd, text.encode())
            os.fsync(fd)
            for i in indices:
                done[i] = True
            stats["grain_steps"] += timing.grain_steps
            stats["lane_steps"] += timing.lane_steps
            stats["kernel_s"] += timing.kernel_s
            bar(len(done), len(plan.scenes))

        if workers == 1 and not mpi or len(jobs) <= 1:
            for job in jobs:
                record(_run_job(job))
        else:
            with _executor(workers, mpi) as pool:
                pending = {pool.submit(_run_job, job) for job in jobs}
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in finished:
                        record(future.result())
    finally:
        os.close(fd)
        bar.close()

    _, rows = read_table(out)
    by_point = {int(r[0]): r for r in rows}
    lines = [",".join(plan.columns) + "\n"] + [_format_line(by_point[i]) + "\n" for i in range(len(plan.scenes))]
    _write_atomically(out, lines)
    wall = time.perf_counter() - started
    summary = {"points": len(plan.scenes), "ran": len(todo), "already_done": len(plan.scenes) - len(todo),
               "wall_s": wall, "workers": "mpi" if mpi else workers, **stats,
               "ns_per_grain_step": 1e9 * stats["kernel_s"] / max(stats["grain_steps"], 1)}
    meta.update(complete=True, last_run=summary)
    atomic_write_text(sidecar, json.dumps(meta, indent=1, default=str) + "\n")
    return out, summary


# --------------------------------------------------------------------------
# Command line


def add_arguments(parser) -> None:
    from taperchain.cli import add_scene_arguments

    add_scene_arguments(parser)
    parser.add_argument("--grid", action="append", default=[], metavar="KEY=VALUES",
                        help="a grid axis: KEY=start:stop[:step] (inclusive), KEY=a,b,c or KEY=[a, b] (repeatable)")
    parser.add_argument("--out", default="sweep.csv", metavar="FILE.csv",
                        help="results table (default sweep.csv); FILE.json beside it; re-run to resume")
    parser.add_argument("--workers", type=int, default=None, metavar="K",
                        help="local processes (default: all cores; 1 = no subprocesses)")
    parser.add_argument("--mpi", action="store_true",
                        help="spread over MPI ranks (mpirun -n K python -m mpi4py.futures -m taperchain.cli sweep ...)")
    parser.add_argument("--seed-materials", action="store_true",
                        help="Ti6Al4V where contact.restitution = 0, SiC otherwise (seed §1.3.2)")
    parser.add_argument("--progress", action="store_true", help="progress bar on stderr even when not a TTY")
    parser.add_argument("--bench", action="store_true", help="print kernel timing (ns per grain-step)")


def main(args) -> int:
    axes = parse_grid(args.grid)
    base = load_scene(args.scene, args.overrides)
    if args.workers is not None and args.workers < 1:
        raise SceneError("--workers", f"must be ≥ 1 (got {args.workers})")
    out, summary = run_sweep(base, axes, args.out, workers=args.workers, mpi=True if args.mpi else None,
                             progress=args.progress or sys.stderr.isatty(), seed_materials=args.seed_materials,
                             command=["taperchain"] + sys.argv[1:])
    print(f"sweep: {summary['points']} points ({summary['ran']} run, {summary['already_done']} already done) "
          f"→ {out} in {summary['wall_s']:.2f} s")
    if args.bench:
        print(json.dumps({k: summary[k] for k in ("points", "ran", "wall_s", "workers", "grain_steps",
                                                   "lane_steps", "kernel_s", "ns_per_grain_step")}))
    return 0
