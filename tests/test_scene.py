"""Scene parsing: overrides, defaults, replacement, and the generated reference."""
from pathlib import Path

import pytest

from taperchain.errors import SceneError
from taperchain.model.scene import chain_of, load_scene, material_of, parse_value, schema_markdown

ROOT = Path(__file__).resolve().parents[1]


def test_default_scene_is_seed_fig_2_1():
    s = load_scene()
    c = chain_of(s)
    assert (s.chain.kind, s.chain.grains, s.chain.taper, s.chain.material) == ("simple", 10, 0.08, "Ti6Al4V")
    # seed Fig. 2.1: N = 10, q = 8 %, r_1 = 5 mm, L = 70.7 mm
    assert c.length_mm == pytest.approx(70.7, abs=0.05)


def test_written_default_scene_equals_built_in():
    assert load_scene(ROOT / "scenes" / "default.toml").to_dict() == load_scene().to_dict()


def test_override_values_parse_as_toml_or_bare_strings():
    assert parse_value("20") == 20 and parse_value("0.5") == 0.5
    assert parse_value("decorated") == "decorated" and parse_value('"x"') == "x"
    assert parse_value("[1, 2]") == [1, 2]


def test_replace_revalidates():
    s = load_scene()
    assert s.replace(**{"chain.grains": 20}).chain.grains == 20
    with pytest.raises(SceneError, match="chain.grains"):
        s.replace(**{"chain.grains": 0})


def test_custom_chain_takes_its_grain_count_from_the_radii():
    s = load_scene(overrides=["chain.kind=custom", "chain.radii_mm=[5, 4, 3]"])
    assert s.chain.grains == 3
    assert list(chain_of(s).radii_mm) == [5.0, 4.0, 3.0]
    with pytest.raises(SceneError, match="chain.grains"):
        load_scene(overrides=["chain.kind=custom", "chain.radii_mm=[5, 4, 3]", "chain.grains=4"])


def test_material_constants_are_overridden_from_the_scene():
    s = load_scene(overrides=["material.E_GPa=110", "material.nu=0.34", "material.density_kg_m3=4430"])
    m = chain_of(s).material
    assert m.density_mg_mm3 == pytest.approx(4.43)
    assert m.compliance_mm2_kN == pytest.approx(1.5 * (1 - 0.34**2) / 110)
    # strength constants in MPa and 1/s in the scene, GPa and 1/µs inside
    cu = material_of(load_scene(overrides=["chain.material=Cu", "material.jc_A_MPa=100",
                                           "material.jc_reference_rate_per_s=10"]))
    assert cu.johnson_cook.A_GPa == pytest.approx(0.1) and cu.johnson_cook.B_GPa == pytest.approx(0.292)
    assert cu.johnson_cook.reference_rate_per_us == pytest.approx(1e-5)


@pytest.mark.parametrize("overrides, key, words", [
    (["material.jc_B_MPa=-5"], "material.jc_B_MPa", "[0.0,"),
    (["material.jc_n=0"], "material.jc_n", "(0.0,"),
    (["material.melt_K=250"], "material.melt_K", "above the room temperature"),
    (["chain.material=SiC", "material.jc_A_MPa=100"], "material.jc_B_MPa", "no Johnson–Cook data"),
    (["effects.rate=true"], "effects.rate", "needs effects.plasticity"),
    (["effects.heating=true"], "effects.heating", "needs effects.plasticity"),
    (["effects.plasticity=linear", "effects.rate=true"], "effects.rate", "johnson-cook"),
    (["mesh.symmetry=quarter"], "mesh.symmetry", "only for mesh.dim = 3"),
])
def test_non_physical_or_contradictory_constants_are_refused(overrides, key, words):
    with pytest.raises(SceneError) as info:
        load_scene(overrides=overrides)
    assert info.value.key == key and words in str(info.value)


def test_auto_is_none_inside_and_auto_again_in_files():
    s = load_scene(overrides=["run.timestep_us=auto", "run.duration_us=120"])
    assert s.run.timestep_us is None and s.run.duration_us == 120.0
    assert s.explicit_dict()["run"] == {"duration_us": 120.0, "timestep_us": "auto"}
    assert load_scene(overrides=["run.timestep_us=auto"]).replace(**{"run.timestep_us": None}).run.timestep_us is None


def test_seed_materials_reproduce_table_1_1():
    from taperchain.model.materials import MATERIALS

    # ρ and D exactly as printed in seed Table 1.1
    assert MATERIALS["SiC"].density_mg_mm3 == 3.2
    assert MATERIALS["SiC"].compliance_mm2_kN == pytest.approx(0.003266, rel=1e-12)
    assert MATERIALS["Ti6Al4V"].density_mg_mm3 == 4.42
    assert MATERIALS["Ti6Al4V"].compliance_mm2_kN == pytest.approx(0.01206, rel=1e-12)


def test_decorated_radii_follow_appendix_B():
    s = load_scene(overrides=["chain.kind=decorated", "chain.grains=7", "chain.taper=0.1", "chain.interstitial=0.3"])
    r = chain_of(s).radii_mm
    large = 5.0 * 0.9 ** (r[0::2] * 0 + range(4))
    assert r[0::2] == pytest.approx(large)
    assert r[1::2] == pytest.approx([0.3 * 5.0 * 0.9**3] * 3)


def test_scene_reference_doc_is_current():
    assert (ROOT / "docs" / "scenes.md").read_text().strip() == schema_markdown().strip()
