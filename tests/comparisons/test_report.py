"""The comparison report (comparisons/report.py, taperchain compare): its numbers are the runs' own, its HTML
stands alone and a real browser draws it.

The two runs are the seed's Fig. 4.4 chain on the discrete solver between walls and with free ends (the
boundary mismatch of the seed's Fig. 4.4; ε = 0.45 v0, test_head_velocity.py): the report machinery
is the same whichever solver wrote the folders.
"""
import base64
import csv
import html.parser
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from comparisons.report import COST_ROWS, SUMMARY_ROWS, first_contact
from taperchain.cli import main

ROOT = Path(__file__).resolve().parents[2]
SERIES = 'outputs.series=["head_velocity","contact_forces","energy"]'


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    for name, walls in (("walls", "elastic"), ("free", "none")):
        assert main(["run", str(ROOT / "scenes" / "fig4_4_discrete.toml"), "--set", SERIES, "--set", "run.duration_us=150",
                     "--set", f'walls.head="{walls}"', "--set", f'walls.tail="{walls}"', "--out",
                     str(root / name)]) == 0
    assert main(["compare", str(root / "walls"), str(root / "free"), "--out", str(root / "report")]) == 0
    return root


class Tables(html.parser.HTMLParser):
    """Rows of every <table> by its class, cell text as strings."""

    def __init__(self):
        super().__init__()
        self.tables, self.current, self.cell = {}, None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.current = self.tables.setdefault(dict(attrs).get("class"), [])
        elif tag == "tr" and self.current is not None:
            self.current.append([])
        elif tag in ("td", "th"):
            self.cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.current is not None:
            self.current[-1].append(self.cell)
            self.cell = None
        elif tag == "table":
            self.current = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data


def number(text):
    return None if text == "—" else float(text)


def close(shown, value):
    """A displayed number (6 significant digits) is the JSON value rounded."""
    if value is None:
        return shown is None
    return shown is not None and shown == pytest.approx(value, rel=5e-6, abs=1e-300)


def test_every_number_in_the_report_is_the_runs_own(report):
    page = (report / "report" / "report.html").read_text()
    parser = Tables()
    parser.feed(page)
    summaries = [json.loads((report / name / "summary.json").read_text()) for name in ("walls", "free")]
    labels = {v: k for k, v in (SUMMARY_ROWS | COST_ROWS).items()}
    rows = parser.tables["numbers"][1:]
    assert len(rows) >= 12
    for label, a, b, diff, _ in rows:
        key = labels[label]
        assert close(number(a), summaries[0].get(key)), (key, a)
        assert close(number(b), summaries[1].get(key)), (key, b)
        if summaries[0].get(key) is not None and summaries[1].get(key) is not None:
            assert close(number(diff), summaries[1][key] - summaries[0][key]), (key, diff)
    # the RMS difference: the one comparison.json holds, recomputed here from the two CSVs
    comparison = json.loads((report / "report" / "comparison.json").read_text())
    shown = float(re.search(r'<strong id="rms">([^<]+)</strong>', page).group(1))
    assert close(shown, comparison["rms_difference_over_v0"])
    t_a, v_a = np.loadtxt(report / "walls" / "head_velocity.csv", delimiter=",", skiprows=1).T
    t_b, v_b = np.loadtxt(report / "free" / "head_velocity.csv", delimiter=",", skiprows=1).T
    inside = t_a <= comparison["window_us"] + 1e-9
    d2 = (v_a[inside] - np.interp(t_a[inside], t_b, v_b)) ** 2
    rms = np.sqrt(np.trapezoid(d2, t_a[inside]) / (t_a[inside][-1] - t_a[0])) / 10.0
    assert close(shown, rms) and 0.4 < rms < 0.5


def test_contact_times_are_those_of_the_force_series(report):
    parser = Tables()
    parser.feed((report / "report" / "report.html").read_text())
    with open(report / "free" / "contact_forces.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    shown = {r[0]: r for r in parser.tables["contacts"][1:]}
    for j, name in enumerate(rows[0][1:], start=1):
        force = data[:, j]
        if not np.any(force > 0):
            assert all(c == "—" for c in shown[name][4:]), name
            continue
        on = np.flatnonzero(force > 1e-3 * force.max())
        t_on = data[on[0], 0]
        t_off = data[on[0] + np.flatnonzero(force[on[0]:] <= 1e-3 * force.max())[0], 0]
        assert close(number(shown[name][4]), t_on) and close(number(shown[name][5]), t_off), name
    # the first pair's contact lasts its Hertz time at ≈ 10 m/s: 22.3 µs (discrete, both runs alike)
    assert number(shown["F_1_2_kN"][3]) == pytest.approx(22.3, abs=0.2)
    assert first_contact(np.arange(4.0), np.array([0.0, 1.0, 1.0, 1.0])) == [1.0, None, None]


def test_markdown_carries_the_same_numbers_and_the_command(report):
    md = (report / "report" / "report.md").read_text()
    numbers = json.loads((report / "report" / "report.json").read_text())
    assert md.splitlines()[4].strip() == numbers["command"]
    assert numbers["command"].startswith("taperchain compare ")
    for row in numbers["rows"]:
        line = next(line for line in md.splitlines() if line.startswith(f"| {row['label']} |"))
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert close(number(cells[1]), row["a"]) and close(number(cells[2]), row["b"]), row["key"]
    assert (report / "report" / "report_head_velocity.png").stat().st_size > 10_000


def test_the_html_page_stands_alone(report):
    page = (report / "report" / "report.html").read_text()
    sources = re.findall(r'(?:src|href)="([^"]+)"', page)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    for s in sources:
        assert base64.b64decode(s.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert page.index('id="command"') < page.index("<img")  # the reproduce command first


def test_compare_scene_names_the_solver_that_refuses(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["compare", str(ROOT / "scenes" / "compare" / "copper_500.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "the discrete solver refuses effects." in err[0] and "not modelled" in err[0]
    assert "the fem solver refuses" not in err[0]  # finite strain with the EOS runs in the FEM (issue 13)
    assert not out.exists()


def test_an_elastic_plastic_scene_meets_the_fem_calibrated_discrete_chain():
    from taperchain.commands.compare import scene_for
    from taperchain.model.scene import load_scene

    base = load_scene(ROOT / "scenes" / "compare" / "plastic_50.toml")
    discrete, fem = scene_for(base, "discrete"), scene_for(base, "fem")
    assert (discrete.contact.restitution, discrete.contact.calibration_hardening) == ("fem-calibrated", "johnson-cook")
    assert discrete.effects.plasticity == "none" and not discrete.keys_not_for("discrete")
    assert (fem.effects.plasticity, fem.effects.rate, fem.contact.restitution) == ("johnson-cook", True, 0.0)


def test_comparison_scenes_load():
    from taperchain.model.scene import load_scene

    from taperchain.commands.compare import scene_for

    for path in sorted((ROOT / "scenes" / "compare").glob("*.toml")):
        base = load_scene(path)
        discrete = scene_for(base, "discrete")
        assert not any(k.startswith(("mesh.", "fem.")) for k in discrete.explicit), path
        assert scene_for(base, "fem").solver.kind == "fem"
    # the FEM's wall-time limit goes to the FEM alone (the discrete solver would refuse it by name)
    base = load_scene(overrides=["run.max_wall_s=10"])
    assert "run.max_wall_s" not in scene_for(base, "discrete").explicit and scene_for(base, "fem").run.max_wall_s == 10


def chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:  # not skipped: setup.sh installs Debian's chromium for this test
        pytest.fail("no chromium on PATH: setup.sh installs Debian's chromium (APT_TEST)")
    return found


def test_a_headless_browser_draws_the_page_and_its_images(report, tmp_path):
    browser = chromium()
    # the page as written, plus a probe that records in the DOM whether every image decoded
    probe = ("<script>addEventListener('load', () => { const ok = [...document.images].map("
             "i => i.complete && i.naturalWidth > 0); document.body.setAttribute('data-images', "
             "ok.length + ':' + ok.filter(Boolean).length); });</script>")
    page = (report / "report" / "report.html").read_text().replace("</body>", probe + "</body>")
    probed = tmp_path / "probed.html"
    probed.write_text(page)
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--user-data-dir={tmp_path / 'p'}"]
    dom = subprocess.run([browser, *flags, "--virtual-time-budget=5000", "--dump-dom", probed.as_uri()],
                         capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    images = re.search(r'data-images="(\d+):(\d+)"', dom.stdout)
    assert images is not None, dom.stdout[-2000:]
    assert int(images.group(1)) >= 1 and images.group(1) == images.group(2)  # every image loaded
    shot = tmp_path / "shot.png"
    done = subprocess.run([browser, *flags, f"--screenshot={shot}", "--window-size=900,1300",
                           (report / "report" / "report.html").as_uri()], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert pixels.shape[:2] == (1300, 900)
    assert np.mean(np.any(pixels < 240, axis=2)) > 0.03   # text, tables and the plot: not blank
    # matplotlib's first line colour (C0, #1f77b4) is on the page only inside the plot image
    blue = np.all(np.abs(pixels - [31, 119, 180]) < 12, axis=2)
    assert blue.sum() > 200


def test_compare_scene_runs_both_solvers_and_reports_their_numbers(tmp_path):
    """The Fig. 4.4 comparison scene over its first 30 µs (the FEM part ≈ 3 s at the scene's CI mesh)."""
    out = tmp_path / "c"
    assert main(["compare", str(ROOT / "scenes" / "compare" / "fig4_4.toml"), "--set", "run.duration_us=30",
                 "--out", str(out)]) == 0
    numbers = json.loads((out / "report.json").read_text())
    assert numbers["a"]["solver"] == "discrete" and numbers["b"]["solver"] == "fem"
    summaries = {side: json.loads((out / run / "summary.json").read_text())
                 for side, run in (("a", "discrete"), ("b", "fem"))}
    for row in numbers["rows"]:
        assert row["a"] == summaries["a"].get(row["key"]) and row["b"] == summaries["b"].get(row["key"])
    # matched boundaries: both free ends, the same chain and impact (KE_in: FEM's polygonal spheres, −0.09 %)
    assert summaries["b"]["KE_in_J"] == pytest.approx(summaries["a"]["KE_in_J"], rel=2e-3)
    # the first pair's contact: Hertz 22.3 µs in the chain; the continuum's is ≈ 1–2 % shorter
    pair = next(c for c in numbers["contact_times_us"] if c["contact"] == "F_1_2_kN")
    assert pair["a"][2] == pytest.approx(22.3, abs=0.2) and 0.97 < pair["b"][2] / pair["a"][2] < 1.0
    # vibration: the FEM's energy.csv, last row, summed over the spheres
    with open(out / "fem" / "energy.csv", newline="") as fh:
        columns = next(csv.reader(fh))
    data = np.loadtxt(out / "fem" / "energy.csv", delimiter=",", skiprows=1)
    vib = sum(data[-1, j] for j, c in enumerate(columns) if c.startswith("vibration_"))
    assert numbers["vibration"]["b"]["vibration_final_J"] == pytest.approx(vib, rel=1e-12)
    assert numbers["vibration"]["a"]["vibration_final_J"] == 0.0
    # within the 3 % the FEM comparison must meet (test_head_velocity.py): measured ε = 0.0134 v0 over these
    # 30 µs, 0.0100 v0 over the scene's full 150 µs
    assert numbers["rms_difference_over_v0"] < 0.03
    assert "taperchain compare" in (out / "report.html").read_text().split("<img")[0]
