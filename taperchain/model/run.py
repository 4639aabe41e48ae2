"""What every solver returns: a :class:`Run` of observables, named series and cost.

The observables have one definition for every solver (seed §2.3.2, Appendix E):

- ``E_K`` = KE_out/KE_in: KE_out is the first peak of the tail grain's kinetic
  energy (for a continuum sphere, of its centre-of-mass translation), KE_in
  the head grain's initial kinetic energy (``KE_in_J``);
- ``F_out_kN``: the first peak of the force the tail grain puts on the tail
  wall — what a protected object feels (None without a tail wall);
- ``F_tail_net_kN``: the seed's own F_out (§2.3.2, "the first minimum felt by
  the last grain", negative being into the wall): the first peak of the net
  force m·a pushing the tail grain towards the tail, before its kinetic-energy
  peak (None where not computed);
- ``t_arrival_us``: when the pulse reaches the tail grain: the first time its
  kinetic energy exceeds the detection threshold of every first peak,
  PEAK_THRESHOLD·KE_in (model/peaks.py), linear in v² between the two steps
  around it (None where not computed: the FEM does not yet);
- ``restitution_e``, ``t_contact_us``, ``F_max_kN``, ``delta_p_mm``: a one- or
  two-body scene's single impact (one sphere on a wall, two spheres, one
  struck): the restitution coefficient, contact time, peak force and residual
  indentation of its first contact, by the definitions of model/impact.py
  (None for chains of three or more grains, and where undefined);
- ``energy_error``: the relative change of the total energy over the run
  (None where the model dissipates and no account is kept);
- ``energy_final_J``: the energy left in the system at the end.

Series are time series in output units, each written as ``<name>.csv`` with a
``t_us`` column first and units in every column name; ``head_velocity``
(``t_us,v_m_s``, the head particle's velocity) comes first and is always there
when anything was recorded.

Units: µs, J, kN, m/s, as the names say.
"""
from __future__ import annotations

import dataclasses
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from taperchain.output import atomic_file, atomic_write_text, write_csv

from .chain import Chain
from .scene import Scene


def observable(doc: str, *, column: int | None = None, required: bool = False):
    """A field of :class:`Observables`: what it means, and its place among a sweep table's observable
    columns (``column``, 1 = first; None: not in tables). Every consumer reads these declarations: the
    run summary (:meth:`Observables.to_dict`), the sweep tables (taperchain/sweeps/plan.py)."""
    metadata = {"doc": doc, "column": column}
    return field(metadata=metadata) if required else field(default=None, metadata=metadata)


@dataclass(frozen=True, kw_only=True)
class Observables:
    """The headline numbers of a run (None where a peak was not reached or does not exist).

    An observable is declared here once, as one field (the module docstring defines it); a solver
    that computes it sets it by name, and the summary and the sweep table columns follow.
    """

    E_K: float | None = observable("KE_out/KE_in: the first peak of the tail's kinetic energy", column=1)
    F_out_kN: float | None = observable("first peak of the force on the tail wall", column=2)
    F_tail_net_kN: float | None = observable("the seed's F_out: first peak of the net force pushing the tail "
                                             "grain towards the tail", column=3)
    KE_in_J: float = observable("the head grain's initial kinetic energy", column=6, required=True)
    t_peak_us: float | None = observable("time of E_K's peak", column=4)
    t_F_out_us: float | None = observable("time of F_out's peak", column=5)
    t_F_tail_net_us: float | None = observable("time of F_tail_net's peak")
    t_arrival_us: float | None = observable("when the pulse reaches the tail grain (its KE above the threshold)",
                                            column=7)
    restitution_e: float | None = observable("one- and two-body scenes: the struck contact's relative normal "
                                             "speed after over before (model/impact.py)")
    t_contact_us: float | None = observable("one- and two-body scenes: the struck contact's contact time "
                                            "(model/events.py)")
    F_max_kN: float | None = observable("one- and two-body scenes: the struck contact's peak force")
    delta_p_mm: float | None = observable("one- and two-body scenes: the residual indentation of the struck "
                                          "contact (0 for elastic contact laws)")
    energy_error: float | None = observable("relative change of the total energy over the run")
    energy_final_J: float | None = observable("energy left in the system at the end")

    def to_dict(self) -> dict:
        """The observables as plain JSON numbers (None where undefined), in declaration order."""
        return {f.name: None if getattr(self, f.name) is None else float(getattr(self, f.name))
                for f in dataclasses.fields(self)}


#: The observables a sweep table carries, in its column order (the ``column`` of each declaration).
TABLE_OBSERVABLES = tuple(f.name for f in sorted((f for f in dataclasses.fields(Observables)
                                                  if f.metadata["column"] is not None),
                                                 key=lambda f: f.metadata["column"]))


@dataclass(frozen=True)
class Series:
    """A time series: ``values[i, j]`` is column ``columns[j]`` at ``t_us[i]``.

    Column names carry their units (``v_m_s``, ``z_3_mm``, ``F_1_2_kN``).
    """

    name: str
    t_us: np.ndarray
    columns: tuple[str, ...]
    values: np.ndarray

    def __post_init__(self):
        values = np.asarray(self.values, dtype=float)
        if values.ndim == 1:
            values = values[:, None]
        if values.shape != (len(self.t_us), len(self.columns)):
            raise ValueError(f"series {self.name}: values {values.shape} do not match "
                             f"{len(self.t_us)} times × {len(self.columns)} columns")
        object.__setattr__(self, "values", values)

    @property
    def names(self) -> tuple[str, ...]:
        """``t_us`` and the columns: every name ``series[name]`` takes."""
        return ("t_us",) + self.columns

    def column(self, name: str) -> np.ndarray:
        """The values of column ``name`` (``t_us`` included), a numpy array in the name's unit."""
        if name == "t_us":
            return self.t_us
        if name not in self.columns:
            raise KeyError(f"series {self.name} has no column {name!r}; it has: {', '.join(self.names)}")
        return self.values[:, self.columns.index(name)]

    def __getitem__(self, name: str) -> np.ndarray:
        """``series["v_m_s"]``: :meth:`column`."""
        return self.column(name)

    def to_dataframe(self):
        """A pandas DataFrame with the columns ``t_us``, then this series' columns (pandas imported here)."""
        try:
            import pandas
        except ModuleNotFoundError:
            raise ModuleNotFoundError("to_dataframe needs pandas (pip install pandas; pinned in "
                                      "requirements.lock); series[name] gives the numpy arrays without it") from None
        return pandas.DataFrame({name: self.column(name) for name in self.names})

    def write_csv(self, directory: str | Path) -> str:
        """``<name>.csv`` in ``directory``; returns the file name."""
        columns = {"t_us": self.t_us} | {c: self.values[:, j] for j, c in enumerate(self.columns)}
        write_csv(Path(directory) / f"{self.name}.csv", columns)
        return f"{self.name}.csv"


def force_column(left: int, right: int, grains: int) -> str:
    """The column name of the contact between ``left`` and ``right`` (−1 = head wall, ``grains`` = tail
    wall; grains numbered from 1 in the name): F_headwall_1_kN, F_1_2_kN, …, F_N_tailwall_kN."""
    a = "headwall" if left < 0 else str(left + 1)
    b = "tailwall" if right >= grains else str(right + 1)
    return f"F_{a}_{b}_kN"


def force_columns(grains: int) -> tuple[str, ...]:
    """Every contact's column in chain order: head wall, pairs, tail wall."""
    return tuple(force_column(i - 1, i, grains) for i in range(grains + 1))


@dataclass(frozen=True)
class Cost:
    """What a run cost: steps of dt_us (the smallest, where the step changed), kernel time (the
    time-stepping loop only) and wall time.

    ``elements`` and ``dofs`` where the solver has a mesh; ``grain_steps`` where it counts grains.
    """

    steps: int
    dt_us: float
    kernel_s: float
    wall_s: float
    elements: int | None = None
    dofs: int | None = None
    grain_steps: int | None = None
    t_end_us: float | None = None  # the simulated time where the step changed during the run (else steps × dt)

    def to_dict(self) -> dict:
        t_end = self.steps * self.dt_us if self.t_end_us is None else self.t_end_us
        out = {"steps": self.steps, "dt_us": self.dt_us, "t_end_us": t_end,
               "kernel_s": self.kernel_s, "wall_s": self.wall_s}
        for name in ("elements", "dofs", "grain_steps"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out


@dataclass(frozen=True)
class Run:
    """One solved scene.

    ``series`` maps names to :class:`Series` in writing order (head_velocity
    first); ``details`` holds solver-specific summary fields (JSON values);
    ``attachments`` are (name, path) of files or folders the solver wrote
    elsewhere (FEM fields), moved into the output folder by :meth:`write`.
    """

    solver: str
    scene: Scene
    chain: Chain
    observables: Observables
    cost: Cost
    series: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)
    interrupted: bool = False
    warnings: tuple = ()
    attachments: tuple = ()
    #: {"section.key": value} of the auto keys the solver resolved itself (mesh sizes, penalty, …), for
    #: scene_resolved.toml (taperchain.api.solve fills it from the solver registry).
    resolved: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """The JSON summary of ``taperchain run --json``: observables, cost, details."""
        return {"solver": self.solver, **self.observables.to_dict(), **self.cost.to_dict(), **self.details,
                "interrupted": self.interrupted, "warnings": list(self.warnings)}

    def write(self, directory: str | Path, *, summary: dict | None = None, resolved: dict | None = None,
              provenance: dict | None = None) -> list[str]:
        """Every series as CSV (head_velocity.csv first), the attachments, series.npz, summary.json and the scene
        twice: ``scene.toml`` as given (the keys the user set: ``taperchain run DIR/scene.toml`` re-runs it to
        the same numbers) and ``scene_resolved.toml`` (every key that applies to the scene's solver, each auto
        value as the number the run used, :meth:`resolved_values`, under a header with ``provenance``: the code
        version and the stack).

        Returns the file names in the order written.
        """
        directory = Path(directory)
        written = [s.write_csv(directory) for s in self.series.values()]
        for name, path in self.attachments:
            if Path(path).exists():
                shutil.move(str(path), str(directory / name))
                written.append(name)
        arrays = {"radii_mm": self.chain.radii_mm, "masses_mg": self.chain.masses_mg}
        for s in self.series.values():
            arrays[f"{s.name}__t_us"] = s.t_us
            arrays[s.name] = s.values
            arrays[f"{s.name}__columns"] = np.array(s.columns)
        with atomic_file(directory / "series.npz", "wb") as fh:
            np.savez_compressed(fh, **arrays)
        atomic_write_text(directory / "summary.json", json.dumps(summary or self.summary(), indent=2) + "\n")
        atomic_write_text(directory / "scene_resolved.toml", self.resolved_toml(resolved or {}, provenance or {}))
        atomic_write_text(directory / "scene.toml", self.given_toml())
        return written + ["series.npz", "summary.json", "scene_resolved.toml", "scene.toml"]

    def given_toml(self) -> str:
        """The scene as given: the keys the user set (file and --set), "auto" where they wrote auto."""
        header = [f"# taperchain scene as given (from {self.scene.source}); re-run: taperchain run <this file>",
                  "# every value and the code that ran it: scene_resolved.toml beside it"]
        return toml_text(self.scene.explicit_dict(), header)

    def resolved_values(self, extra: dict | None = None) -> dict:
        """{"section.key": value} of the auto keys the run resolved: the time step and simulated time (cost),
        the series interval (the recorded samples), and ``extra`` (the solver's own, e.g. mesh sizes)."""
        out = {"run.timestep_us": self.cost.dt_us, "run.duration_us": self.cost.to_dict()["t_end_us"]}
        if self.series:
            t = next(iter(self.series.values())).t_us
            if len(t) > 1:
                out["outputs.interval_us"] = float(np.median(np.diff(t)))
        return out | dict(extra or {})

    def resolved_toml(self, extra: dict, provenance: dict) -> str:
        """Every key that applies to the scene and its solver; auto values as the numbers this run used (a value
        that differs contact by contact is listed in a comment and stays auto)."""
        from .scene import spec_of

        solver = self.scene.solver.kind
        values = self.resolved_values(extra)
        tables: dict = {}
        notes = []
        for section, keys in self.scene.to_dict().items():
            for name, value in keys.items():
                path = f"{section}.{name}"
                if solver not in spec_of(path).solvers:
                    continue
                if value is None and path in values:
                    value = values[path]
                    if isinstance(value, (list, tuple)):  # per contact or per grain: a note, the key stays auto
                        notes.append(f"# {path} = auto: " + ", ".join(f"{v:.6g}" for v in value))
                        value = "auto"
                    elif spec_of(path).auto:
                        notes.append(f"# {path} = auto resolved to {value!r}")
                if value is not None:
                    tables.setdefault(section, {})[name] = value
        header = [f"# taperchain scene resolved (from {self.scene.source}): every key with the value the run used"]
        header += [f"# {k}: {v}" for k, v in provenance.items()] + notes
        return toml_text(tables, header)


    def to_dataframe(self, series: str = "head_velocity"):
        """The recorded series ``series`` as a pandas DataFrame (``t_us`` first; pandas imported here)."""
        if series not in self.series:
            recorded = ", ".join(self.series) or "none (solve with series=[...])"
            raise KeyError(f"{series!r} was not recorded; recorded: {recorded}")
        return self.series[series].to_dataframe()

    def save(self, directory: str | Path, *, summary: dict | None = None, force: bool = False) -> list[str]:
        """:meth:`write` into ``directory`` all at once: the folder ``taperchain run --out`` writes, its
        ``scene_resolved.toml`` with the keys the solver resolved (``resolved``) and the provenance.

        The files appear only when all are written (output.staged_directory): a failure leaves
        ``directory`` as it was. A folder that already holds files is refused unless ``force``, as
        ``--out`` is. Returns the file names.
        """
        from taperchain.output import check_target, refuse_existing, staged_directory
        from taperchain.provenance import provenance

        check_target(directory, kind="dir", option="directory")
        refuse_existing(directory, force=force, option="directory")
        with staged_directory(directory) as stage:
            return self.write(stage, summary=summary, resolved=self.resolved, provenance=provenance())

def toml_text(tables: dict, header: list[str]) -> str:
    """``{section: {key: value}}`` as TOML under the comment lines ``header`` (values: numbers, strings, booleans,
    lists; written as JSON, which is TOML for these)."""
    lines = list(header)
    for section, keys in tables.items():
        if keys:
            lines += [f"\n[{section}]"] + [f"{k} = {json.dumps(v, ensure_ascii=False)}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"
