"""`taperchain figures --reduced` writes PNG, PDF and CSV for the ids asked."""
import csv

import pytest

from taperchain.cli import main

EXPECTED_COLUMNS = {
    "1.4": {"n", "v_mm_us", "half_period_us", "half_period_exact_us"},
    "2.11": {"t_us", "ke_N20_q0", "pe_N20_q0.1"},
    "2.18": {"n", "mean_ke_over_E", "virial"},
    "2.26": {"q_percent", "omega", "E_K", "E_K_fit", "E_K_seed_model"},
    "3.3": {"f", "N", "q_d", "E_K", "E_K_hard_sphere"},
}


def test_reduced_figures_write_files(tmp_path):
    out = tmp_path / "figs"
    assert main(["figures", "--reduced", "--out", str(out), "--only", *EXPECTED_COLUMNS]) == 0
    for figure_id, columns in EXPECTED_COLUMNS.items():
        stem = "fig" + figure_id.replace(".", "_")
        for ext in ("png", "pdf", "csv"):
            assert (out / f"{stem}.{ext}").stat().st_size > 0, (figure_id, ext)
        with open(out / f"{stem}.csv") as fh:
            rows = list(csv.reader(fh))
        assert columns <= set(rows[0]), (figure_id, rows[0])
        assert len(rows) > 2
    assert "Fig. 2.26" in (out / "coefficients.txt").read_text()


def test_unknown_figure_id_writes_nothing(tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["figures", "--reduced", "--out", str(out), "--only", "9.9"]) == 2
    assert "unknown figure id" in capsys.readouterr().err
    assert not out.exists()


def test_every_registered_figure_resolves():
    import importlib

    from comparisons.figures import FIGURES

    for figure_id, (module, function, _) in FIGURES.items():
        assert callable(getattr(importlib.import_module(f"comparisons.seedfigs.{module}"), function)), figure_id


@pytest.mark.parametrize("figure_id", ["1.8", "2.2"])
def test_single_figures(tmp_path, figure_id):
    out = tmp_path / figure_id
    assert main(["figures", "--reduced", "--out", str(out), "--only", figure_id]) == 0
    assert sorted(p.suffix for p in out.iterdir() if p.name.startswith("fig")) >= [".csv", ".pdf", ".png"]
