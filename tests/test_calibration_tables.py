"""The FEM's measured restitution tables the discrete model reads (contact.restitution = "fem-calibrated"):
taperchain/model/calibration/<material>_<pair>_<hardening>.csv, ``#`` provenance, then v_m_s,e."""
from pathlib import Path

import numpy as np
import pytest

from taperchain.model import hertz

CALIBRATION = Path(__file__).resolve().parents[1] / "taperchain" / "model" / "calibration"
TABLES = [f"ti6al4v_{pair}_{law}.csv" for pair in ("sphere_sphere", "sphere_wall") for law in ("johnson-cook", "linear")]


def read(name: str):
    lines = (CALIBRATION / name).read_text(encoding="utf-8").splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if ln and not ln.startswith("#")]
    return comments, body[0], np.array([[float(x) for x in ln.split(",")] for ln in body[1:]])


@pytest.mark.parametrize("name", TABLES)
def test_each_table_has_its_provenance_and_a_decreasing_e_from_near_yield_to_100_m_s(name):
    comments, header, rows = read(name)
    assert header == "v_m_s,e"
    text = "\n".join(comments)
    for what in ("command:", "date:", "commit", "h_contact"):
        assert what in text, what
    v, e = rows.T
    assert len(v) >= 8 and np.all(np.diff(v) > 0) and v[-1] == 100.0 and v[0] <= 1.0
    assert np.all((e > 0) & (e <= 1)) and np.all(np.diff(e) < 0)  # e falls monotonically above V_y


def test_the_pair_table_is_the_wall_table_at_the_same_speed_over_the_yield_speed():
    # V_y of two equal spheres is 2× that of a sphere on a rigid wall (same m/R³, E* halved, R* halved):
    # e depends on v/V_y only, so e_pair(2v) = e_wall(v); measured within 0.0032 at the 6 shared points
    _, _, pair = read("ti6al4v_sphere_sphere_johnson-cook.csv")
    _, _, wall = read("ti6al4v_sphere_wall_johnson-cook.csv")
    wall_e = dict(zip(wall[:, 0], wall[:, 1]))
    shared = [(e, wall_e[v / 2]) for v, e in pair if v / 2 in wall_e]
    assert len(shared) >= 6
    assert max(abs(a - b) for a, b in shared) < 0.005


def test_the_fem_restitution_lies_above_thornton_s_elastic_perfectly_plastic_model():
    # Thornton caps the pressure at first yield (1.6 Y); the FE contact hardens towards ≈ 3 Y
    _, _, wall = read("ti6al4v_sphere_wall_linear.csv")
    v_y = 0.1963  # m/s, hertz.yield_velocity_mm_us of R = 5 mm Ti6Al4V on a rigid wall (1.6 Y)
    thornton = np.array([hertz.thornton_restitution(v_y, v) for v in wall[:, 0]])
    assert np.all(wall[:, 1] >= thornton - 0.005)
