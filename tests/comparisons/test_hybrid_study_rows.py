"""The hybrid study's CSV: a run at some speeds adds its rows to those of the others (comparisons/hybrid_study.py)."""
import csv

from comparisons.hybrid_study import merged_rows, write_csv


def test_a_study_at_one_speed_keeps_the_other_speeds_rows_in_order(tmp_path):
    path = tmp_path / "study.csv"
    write_csv(path, [{"v0_m_s": 10.0, "E_K_hybrid": 0.0019}, {"v0_m_s": 250.0, "E_K_hybrid": 0.0010}])
    rows = merged_rows(path, [{"v0_m_s": 100.0, "E_K_hybrid": 0.0011, "stopped_discrete": "breaks down"},
                              {"v0_m_s": 250.0, "E_K_hybrid": 0.0012, "stopped_discrete": None}])
    write_csv(path, rows)
    with open(path) as fh:
        back = list(csv.DictReader(fh))
    assert [float(r["v0_m_s"]) for r in back] == [10.0, 100.0, 250.0]
    assert [float(r["E_K_hybrid"]) for r in back] == [0.0019, 0.0011, 0.0012]  # 250 m/s: the new row replaces the old
    assert back[0]["stopped_discrete"] == "" and back[1]["stopped_discrete"] == "breaks down"


def test_no_csv_yet_gives_the_new_rows():
    from pathlib import Path

    rows = [{"v0_m_s": 500.0, "E_K_hybrid": 0.0009}]
    assert merged_rows(Path("/nonexistent/study.csv"), rows) == rows
