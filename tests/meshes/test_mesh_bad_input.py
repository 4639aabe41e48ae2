"""Bad input: one line naming the key, exit status 2, nothing written."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from meshes.sizing import MeshRequest, plan_mesh
from taperchain.cli import main as cli_main
from taperchain.errors import SceneError
from taperchain.model.scene import load_scene


@pytest.mark.parametrize("setting, key", [
    ("mesh.h_contact_mm=0", "mesh.h_contact_mm"),
    ("mesh.h_bulk_mm=-1", "mesh.h_bulk_mm"),
    ("mesh.h_contact_mm=3.0", "mesh.h_contact_mm"),  # the tail grain has R = 2.36 mm
    ("mesh.h_bulk_mm=2.5", "mesh.h_bulk_mm"),
    ("mesh.symmetry=quarter", "mesh.symmetry"),  # 2-D is axisymmetric already
    ("mesh.wall_size_mm=0.5", "mesh.wall_size_mm"),  # smaller than the wall's contact patch
    ("mesh.patch_max_fraction=1.0", "mesh.patch_max_fraction"),  # the patches of a sphere would meet at its equator
    ("chain.taper=0.6", "chain.taper"),  # radii spanning 5 mm to 0.0013 mm
])
def test_cli_rejects_with_one_line_naming_the_key_and_writes_nothing(tmp_path, capsys, setting, key):
    out = tmp_path / "out"
    assert cli_main(["mesh", "--set", setting, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err
    assert not any(tmp_path.iterdir())


def test_bulk_smaller_than_contact_size_is_rejected():
    scene = load_scene(overrides=["mesh.h_contact_mm=0.5", "mesh.h_bulk_mm=0.2"])
    with pytest.raises(SceneError) as info:
        plan_mesh(MeshRequest.of(scene))
    assert info.value.key == "mesh.h_bulk_mm"


def test_too_many_elements_is_refused_before_meshing():
    scene = load_scene(overrides=["mesh.dim=3", "chain.grains=400", "chain.taper=0.0"])
    with pytest.raises(SceneError) as info:
        plan_mesh(MeshRequest.of(scene))
    assert info.value.key == "mesh.max_elements"


def test_overlapping_spheres_are_not_representable():
    # Chain always places the grains touching; a chain that overlaps (e.g. a future
    # precompressed one) must be refused rather than meshed as fused bodies.
    scene = load_scene(overrides=["chain.kind=custom", "chain.radii_mm=[1.0, 1.0]"])
    overlapping = SimpleNamespace(radii_mm=np.array([1.0, 1.0]), centres_mm=np.array([1.0, 2.9]))
    with pytest.raises(SceneError) as info:
        plan_mesh(dataclasses.replace(MeshRequest.of(scene), chain=overlapping))
    assert info.value.key == "chain.radii_mm" and "overlap" in str(info.value)


def test_study_needs_an_output_directory(capsys):
    assert cli_main(["mesh", "--study"]) == 2
    assert "--study" in capsys.readouterr().err
