"""Exported files: meshio reads back the counts and tags gmsh made; same scene, same bytes."""
import json

import matplotlib.image
import meshio
import numpy as np
import pytest
from mesh_helpers import COARSE_2D, COARSE_3D

from meshes.build import build
from meshes.export import CELL_TYPES
from meshes.sizing import MeshRequest, plan_mesh
from taperchain.cli import main as cli_main
from taperchain.model.scene import load_scene


def _write(tmp_path, *overrides, preview=False):
    request = MeshRequest.of(load_scene(overrides=list(overrides)))
    return build(request, plan_mesh(request), out=tmp_path, preview=preview)


def _counts_by_tag(tags_array):
    values, counts = np.unique(tags_array, return_counts=True)
    return dict(zip(values.tolist(), counts.tolist()))


@pytest.mark.parametrize("overrides", [COARSE_2D, COARSE_3D + ("mesh.symmetry=quarter",)])
def test_msh_and_xdmf_read_back_with_the_counts_and_tags_of_gmsh(tmp_path, overrides):
    summary = _write(tmp_path, "chain.grains=3", *overrides)
    description = json.loads((tmp_path / "mesh.json").read_text())
    dim = description["gdim"]
    cell_type, facet_type = CELL_TYPES[dim]
    expected = {g["tag"]: description["stats"]["group_counts"][name] for name, g in description["groups"].items()
                if g["dim"] == dim}
    expected_facets = {g["tag"]: description["stats"]["group_counts"][name] for name, g in description["groups"].items()
                       if g["dim"] == dim - 1}
    msh = meshio.read(tmp_path / "mesh.msh", file_format="gmsh")
    assert len(msh.points) == summary["nodes"]
    assert _counts_by_tag(msh.get_cell_data("gmsh:physical", cell_type)) == expected
    assert _counts_by_tag(msh.get_cell_data("gmsh:physical", facet_type)) == expected_facets
    cells = meshio.read(tmp_path / "mesh.xdmf")
    facets = meshio.read(tmp_path / "facets.xdmf")
    assert cells.points.shape == (summary["nodes"], dim)  # 2-D: (r, z) only, as dolfinx wants gdim = 2
    assert _counts_by_tag(cells.cell_data["cell_tags"][0]) == expected
    assert _counts_by_tag(facets.cell_data["facet_tags"][0]) == expected_facets
    assert np.array_equal(cells.cells_dict[cell_type], msh.cells_dict[cell_type])


def test_gmshio_conversion_gives_the_counts_and_groups_of_gmsh(tmp_path):
    # The live gmsh model converts with DOLFINx 0.11's dolfinx.io.gmsh (fem.mesh): the cell and
    # node counts and the count of every physical group must be gmsh's own.
    from mpi4py import MPI

    from fem.mesh import model_to_fem_mesh
    from meshes.build import generate
    from meshes.session import gmsh_session
    from meshes.stats import measure

    request = MeshRequest.of(load_scene(overrides=["chain.grains=2", *COARSE_2D]))
    chain = request.chain
    plan = plan_mesh(request)
    with gmsh_session() as gmsh:
        chain_mesh, _ = generate(gmsh, chain, plan)
        stats = measure(gmsh.model, chain_mesh, plan, chain)
        fem_mesh = model_to_fem_mesh(gmsh.model, MPI.COMM_WORLD, dim=2, contacts=(), wall_size_mm=(0.0, 0.0),
                                     model_fraction=1.0)
    mesh = fem_mesh.mesh
    assert mesh.topology.index_map(2).size_global == stats.cells
    assert mesh.geometry.index_map().size_global == stats.nodes
    by_dim = {d: {t: stats.group_counts[n] for n, (dd, t) in chain_mesh.groups.items() if dd == d} for d in (1, 2)}
    assert fem_mesh.owned_counts("cell") == by_dim[2]
    assert fem_mesh.owned_counts("facet") == by_dim[1]


def test_same_scene_gives_identical_files(tmp_path):
    for name in ("a", "b"):
        _write(tmp_path / name, "chain.grains=3", *COARSE_2D)
    for name in ("mesh.msh", "mesh.json", "mesh.h5", "facets.h5", "mesh.xdmf"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_cli_writes_everything_and_a_nonblank_preview(tmp_path, capsys):
    out = tmp_path / "mesh"
    assert cli_main(["mesh", "--set", "chain.grains=3", "--set", "mesh.h_contact_mm=0.1",
                     "--set", "mesh.h_bulk_mm=0.8", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["files"] == ["facets.h5", "facets.xdmf", "mesh.h5", "mesh.json", "mesh.msh", "mesh.xdmf", "preview.png"]
    assert summary["mesh_s"] > 0
    image = matplotlib.image.imread(out / "preview.png")[..., :3]
    assert image.shape[1] > image.shape[0] > 100
    assert np.mean(np.any(image < 0.9, axis=2)) > 0.05  # a mesh was drawn, not a blank window
    assert len(np.unique(image.reshape(-1, 3).round(2), axis=0)) > 5  # several bodies coloured apart
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # staging folder gone
