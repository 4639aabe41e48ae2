"""Scene parsing: overrides, defaults, replacement, and the generated reference."""
from pathlib import Path

import pytest

from taperchain.errors import SceneError
from taperchain.scene import chain_of, load_scene, parse_value, schema_markdown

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


def test_inline_material():
    s = load_scene(overrides=["chain.material={E_GPa=110, nu=0.34, density_kg_m3=4430}"])
    m = chain_of(s).material
    assert m.density_mg_mm3 == pytest.approx(4.43)
    assert m.compliance_mm2_kN == pytest.approx(1.5 * (1 - 0.34**2) / 110)


def test_seed_materials_reproduce_table_1_1():
    from discrete.materials import MATERIALS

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
