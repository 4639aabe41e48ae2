"""`taperchain figures --reduced` writes PNG, PDF and CSV for the ids asked."""
import csv

import pytest

from taperchain.cli import main

EXPECTED_COLUMNS = {
    "1.4": {"n", "v_mm_us", "half_period_us", "half_period_exact_us"},
    "2.6": {"t_us", "u_um_grain11_q0", "v_m_s_grain15_q0.1", "ke_J_grain13_q0"},
    "2.7": {"t_us", "F_head_kN_q0", "F_tail_kN_q0.1", "F_tail_wall_kN_q0.1"},
    "2.9": {"omega", "N", "q", "E_K", "F_out_kN", "F_N", "F_N_wall", "F_tail_net_kN", "F_head_net_kN"},
    "2.11": {"t_us", "ke_N20_q0", "pe_N20_q0.1"},
    "2.18": {"n", "mean_ke_over_E", "virial"},
    "2.26": {"q_percent", "omega", "E_K", "E_K_fit", "E_K_seed_model"},
    "3.3": {"f", "N", "q_d", "E_K", "F_N", "F_N_wall", "E_K_hard_sphere"},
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
    text = (out / "coefficients.txt").read_text()
    assert "Fig. 2.26  A = E_K(N=20, q=0, ω=0): ours 0.3554" in text and "→ agrees" in text
    assert "UNDOCUMENTED" not in text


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


@pytest.mark.parametrize("figure_id", ["1.8", "2.2", "4.4"])
def test_single_figures(tmp_path, figure_id):
    out = tmp_path / figure_id
    assert main(["figures", "--reduced", "--out", str(out), "--only", figure_id]) == 0
    assert sorted(p.suffix for p in out.iterdir() if p.name.startswith("fig")) >= [".csv", ".pdf", ".png"]


def test_tail_grains_match_the_seed_text():
    """Fig. 2.6: the radii of its caption and the times its text states (SiC, N = 15, ω = 0.05)."""
    from comparisons.seedfigs.ch2.tail_grains import tail_grains
    from comparisons.seedfigs.common import Context

    result = tail_grains(Context(reduced=True))
    times = result.tables["times"]
    # the caption prints the radii of grains 11–15 (q = 0.1) rounded to 0.01 mm
    assert abs(times["radius_mm_q0.1"] - [1.74, 1.57, 1.41, 1.27, 1.14]).max() <= 0.005
    # the text's times are read off its plots: to about ±1 µs (±0.5 µs where it gives a half µs)
    assert abs(times["peak_us_q0"][2] - 62.5) < 1.0          # "peak KE of particle 13 occurring at 62.5 µs"
    assert abs(times["reverse_us_q0.1"][-1] - 32.5) < 0.5    # "the tail particle rebounds at about 32.5 µs"
    assert abs(times["onset_us_q0.1"][0] - 25.0) < 1.0       # "particle 11 accelerates at about 25 µs"
    assert int(times["reverse_us_q0"].argmin()) == 3         # "the fourteenth grain is the first ... to reverse"
    pe_max = next(c for c in result.coefficients if c.name.startswith("q = 0: system PE maximum"))
    assert abs(pe_max.ours - 77.0) < 1.0                     # "at approximately 77 µs ... elastic potential energy"
