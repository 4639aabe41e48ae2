"""The literate examples run, and their numbers say what their text says."""
import importlib.util
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_demo_tapering(tmp_path):
    demo = load("demo_tapering")
    r = demo.transmitted_energy(10, [0.0, 0.05, 0.1])
    assert np.all(np.diff(r["soft"]) < 0)          # tapering absorbs
    assert np.all(r["soft"] < r["hard"])           # the hard-sphere cascade is an upper bound
    demo.visualize({10: r}, str(tmp_path / "t.png"))
    assert (tmp_path / "t.png").stat().st_size > 10_000


def test_demo_unloading_switch(tmp_path):
    demo = load("demo_unloading_switch")
    fractions = np.array([1 / 500, 1 / 1000, 1 / 2000, 1 / 4000])
    errors = demo.switch_errors(fractions)
    # the text's claim: the seed's switch is first order, the located one second
    assert 0.6 < demo.order(fractions, errors["seed"]) < 1.4
    assert 1.7 < demo.order(fractions, errors["located"]) < 2.7
    assert np.all(errors["located"] < errors["seed"])
    demo.visualize(fractions, errors, str(tmp_path / "s.png"))
    assert (tmp_path / "s.png").stat().st_size > 10_000
