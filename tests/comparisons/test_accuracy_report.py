"""`taperchain accuracy --report`: every knob's error against wall time on one page, and its numbers are the studies'."""
import csv
import re

import pytest

from comparisons.accuracy_report import LEVELS, cheapest, fem_points
from taperchain.cli import main


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("accuracy") / "acc"
    # the FEM part, quick: the Fig. 4.4 chain over 40 µs, one knob at a time (≈ 18 s)
    assert main(["accuracy", "--part", "fem", "--quick", "--report", "--out", str(out)]) == 0
    return out


def test_the_page_has_a_plot_per_solver_and_the_reproduce_command(study):
    page = (study / "accuracy_report.html").read_text()
    assert page.count('src="data:image/png;base64,') == 1  # one solver studied: one figure
    command = re.search(r'<pre id="command">([^<]+)</pre>', page).group(1)
    assert command == f"taperchain accuracy --part fem --quick --out {study} --report"
    assert (study / "accuracy_report_fem.png").stat().st_size > 5_000


def test_the_cheapest_settings_are_the_study_rows(study):
    with open(study / "accuracy_fem.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert rows[0]["setting"] == "reference"
    assert {r["setting"] for r in rows[1:]} == {"h_contact_mm", "penalty_factor", "dt_safety"}
    points = fem_points(rows)
    md = (study / "accuracy_report.md").read_text()
    for metric, label in (("rms_head_v_over_v0", "RMS head-velocity error / v0"), ("contact_time_error", r"\|Δt_c\|/t_c")):
        line = next(line for line in md.splitlines() if line.startswith(f"| fem | chain | {label} |"))
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))][3:]
        assert len(cells) == len(LEVELS)
        for level, cell in zip(LEVELS, cells):
            best = cheapest([p for p in points if p.metric == metric], level)
            if best is None:
                assert cell == "—"
                continue
            knob, value, wall = re.fullmatch(r"(\S+) = (\S+) \((\S+) s\)", cell).groups()
            row = next(r for r in rows if r["setting"] == knob and float(r["value"]) == pytest.approx(float(value),
                                                                                                        rel=5e-3))
            assert float(row["wall_s"]) == pytest.approx(float(wall), rel=5e-3)  # shown to 3 digits
            assert abs(float(row[metric])) <= level
            # nothing cheaper reaches the level
            assert all(float(r["wall_s"]) >= float(row["wall_s"]) for r in rows[1:] if abs(float(r[metric])) <= level)
