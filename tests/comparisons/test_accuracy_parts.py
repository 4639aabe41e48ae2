"""`taperchain accuracy --part meshes`: the mesh knobs' accuracy against cost."""
import csv

from taperchain.cli import main


def test_mesh_part_measures_both_knobs(tmp_path, capsys):
    assert main(["accuracy", "--part", "meshes", "--quick", "--out", str(tmp_path / "acc")]) == 0
    with open(tmp_path / "acc" / "meshes" / "study.csv") as fh:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    contact = sorted((r for r in rows if r["bulk_scale"] == 1.0), key=lambda r: -r["contact_scale"])
    bulk = sorted((r for r in rows if r["contact_scale"] == 1.0), key=lambda r: -r["bulk_scale"])
    # refining the contact size resolves the Hertz contact radius proportionally (~10 at the default)
    across = [r["across_min"] for r in contact]
    assert all(b > 1.8 * a for a, b in zip(across, across[1:]))
    # refining the bulk size shrinks the sphere volume error as h² (P1 polygon), ~4× per halving
    errors = [r["volume_error_max"] for r in bulk]
    # (asymptotically: at the coarsest bulk size the graded contact regions, mesh.grading 0.1,
    # still hold part of the surface, measured ratios 2.7, 3.6, 3.9)
    assert all(a > b for a, b in zip(errors, errors[1:]))
    assert all(3.0 < a / b < 5.0 for a, b in zip(errors[1:], errors[2:]))
    # and costs cells
    assert all(b["cells"] > a["cells"] for a, b in zip(bulk, bulk[1:]))
