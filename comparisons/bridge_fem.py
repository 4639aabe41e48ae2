"""The bridge, checked: the calibrated discrete chain against the FEM elastic–plastic chain (issue 12).

Question: with ω(v) fitted to the FEM's own e(v) (``contact.restitution = "fem-calibrated"``),
does the discrete N = 5, q = 0.07 Ti6Al4V chain hit at 30 m/s reproduce the FEM chain with
Johnson–Cook plasticity? Two observables: the head grain's velocity, as the RMS difference

    ε = √((1/T)∫₀ᵀ (v_discrete − v_FEM)² dt) / v₀      (comparisons/head_velocity.py)

and the seed's E_K (first peak of the tail grain's kinetic energy / KE_in). The elastic pair
(discrete ω = 0 against FEM without plasticity) is the baseline: what the two models differ by
before any plasticity.

Both sides run the same scene keys (free ends, as the seed's Fig. 4.4, so that no wall model
differs); the FEM side is either run here (``--run-fem``, slow: minutes to hours) or read from
``taperchain run`` output directories (``--fem-plastic DIR --fem-elastic DIR``)::

    taperchain run --set solver.kind=fem --set effects.plasticity=johnson-cook \\
        $(python -m comparisons.bridge_fem --print-keys) --out fem_jc
    python -m comparisons.bridge_fem --fem-plastic fem_jc --fem-elastic fem_el --out bridge.json
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from comparisons.head_velocity import read_head_velocity, rms_difference
from taperchain import solvers
from taperchain.model.scene import load_scene

#: The chain of issue 12's plasticity study, free ends (seed Fig. 4.4).
CHAIN = ["chain.grains=5", "chain.taper=0.07", "chain.material=Ti6Al4V", "walls.head=none", "walls.tail=none"]
SPEED_M_S = 30.0
DURATION_US = 150.0
WINDOW_US = 120.0


def keys(speed_m_s: float = SPEED_M_S, duration_us: float = DURATION_US) -> list[str]:
    """The scene keys both solvers share."""
    return [*CHAIN, f"impact.velocity_m_s={speed_m_s}", f"run.duration_us={duration_us}"]


def discrete_runs(speed_m_s: float = SPEED_M_S, duration_us: float = DURATION_US) -> dict:
    """The discrete chain, calibrated and elastic: {"calibrated": Run, "elastic": Run}."""
    out = {}
    for name, law in (("calibrated", ['contact.restitution="fem-calibrated"']), ("elastic", [])):
        scene = load_scene(None, keys(speed_m_s, duration_us) + law)
        out[name] = solvers.solve(scene, series=("head_velocity",))
    return out


def fem_run(plastic: bool, speed_m_s: float = SPEED_M_S, duration_us: float = DURATION_US):
    """The FEM chain (solver.kind = fem), with Johnson–Cook plasticity or elastic."""
    extra = ['solver.kind="fem"'] + (['effects.plasticity="johnson-cook"'] if plastic else [])
    return solvers.solve(load_scene(None, keys(speed_m_s, duration_us) + extra), series=("head_velocity",))


def _series(run_or_dir):
    """(t_us, v_m_s, E_K) of a Run or of a run's output directory."""
    if isinstance(run_or_dir, (str, Path)):
        t, v = read_head_velocity(run_or_dir)
        summary = json.loads((Path(run_or_dir) / "summary.json").read_text())
        e_k = summary.get("observables", summary).get("E_K")
        return t, v, e_k
    s = run_or_dir.series["head_velocity"]
    return np.asarray(s.t_us), np.asarray(s.values)[:, 0], run_or_dir.observables.E_K


def compare(discrete, fem, *, speed_m_s: float = SPEED_M_S, window_us: float = WINDOW_US) -> dict:
    """ε of the head velocity and both E_K."""
    t_d, v_d, e_d = _series(discrete)
    t_f, v_f, e_f = _series(fem)
    eps = rms_difference(t_d, v_d, t_f, v_f, window_us=window_us, v0_m_s=speed_m_s)
    return {"head_velocity_rms": eps, "E_K_discrete": e_d, "E_K_fem": e_f,
            "E_K_ratio": None if not (e_d and e_f) else e_d / e_f}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--speed-m-s", type=float, default=SPEED_M_S)
    parser.add_argument("--window-us", type=float, default=WINDOW_US)
    parser.add_argument("--fem-plastic", metavar="DIR", help="output of the FEM Johnson–Cook run")
    parser.add_argument("--fem-elastic", metavar="DIR", help="output of the FEM elastic run")
    parser.add_argument("--run-fem", action="store_true", help="run both FEM chains here (slow)")
    parser.add_argument("--print-keys", action="store_true", help="print the shared --set keys and stop")
    parser.add_argument("--tables", metavar="DIR", help="read the fem-calibrated tables from DIR (default: the "
                                                       "model's taperchain/model/calibration/)")
    parser.add_argument("--out", help="write the figures as JSON here")
    args = parser.parse_args(argv)
    if args.print_keys:
        print(" ".join(f"--set {k}" for k in keys(args.speed_m_s)))
        return 0
    if args.tables:
        import taperchain.model.restitution as R
        from discrete.problem import problem_of

        R.CALIBRATION_DIR = Path(args.tables)
        problem_of.cache_clear()
    discrete = discrete_runs(args.speed_m_s)
    if args.run_fem:
        fem = {"calibrated": fem_run(True, args.speed_m_s), "elastic": fem_run(False, args.speed_m_s)}
    elif args.fem_plastic:
        fem = {"calibrated": args.fem_plastic, "elastic": args.fem_elastic}
    else:
        print("bridge_fem: give --fem-plastic DIR [--fem-elastic DIR], or --run-fem", file=sys.stderr)
        return 2
    # calibrated discrete against the plastic FEM; the elastic discrete chain against the elastic FEM chain
    # when given, and against the plastic one (what the seed's model would say of the plastic chain)
    result = {"calibrated": compare(discrete["calibrated"], fem["calibrated"], speed_m_s=args.speed_m_s,
                                    window_us=args.window_us),
              "elastic_vs_plastic_fem": compare(discrete["elastic"], fem["calibrated"], speed_m_s=args.speed_m_s,
                                                window_us=args.window_us)}
    if fem["elastic"] is not None:
        result["elastic"] = compare(discrete["elastic"], fem["elastic"], speed_m_s=args.speed_m_s,
                                    window_us=args.window_us)
    result["speed_m_s"], result["window_us"] = args.speed_m_s, args.window_us
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
