"""Bad input to the new keys: one line naming the key, exit 2, nothing written (as tests/test_cli.py)."""
import pytest

from taperchain.cli import main

BAD = [
    (["walls.preload_kN=-1"], "walls.preload_kN", "[0.0, inf]"),
    (["walls.preload_kN=abc"], "walls.preload_kN", "must be a number"),
    (["walls.preload_kN=1", "walls.tail=none"], "walls.preload_kN", "needs both walls"),
    (["walls.preload_kN=1", "walls.head=none"], "walls.preload_kN", "walls.head is \"none\""),
    (["walls.preload_kN=1", "contact.restitution=0.05"], "walls.preload_kN", "use contact.damping"),
    (["walls.preload_kN=1e7"], "walls.preload_kN", "squeezes grain"),
    (["walls.preload_kN=1", "solver.kind=fem"], "walls.preload_kN", "applies to the discrete solver only"),
    (["contact.damping=viscous"], "contact.damping", "allowed: none, kuwabara-kono, linear"),
    (["contact.damping=kuwabara-kono"], "contact.damping_time_us", "required"),
    (["contact.damping=linear"], "contact.dashpot_kg_s", "required"),
    (["contact.damping_time_us=0.1"], "contact.damping_time_us", 'only for contact.damping = "kuwabara-kono"'),
    (["contact.damping=linear", "contact.damping_time_us=0.1", "contact.dashpot_kg_s=1"],
     "contact.damping_time_us", "only for"),
    (["contact.damping=kuwabara-kono", "contact.damping_time_us=-0.1"], "contact.damping_time_us", "(0.0, inf]"),
    (["contact.damping=kuwabara-kono", "contact.damping_time_us=0"], "contact.damping_time_us", "(0.0, inf]"),
    (["contact.damping=linear", "contact.dashpot_kg_s=-3"], "contact.dashpot_kg_s", "(0.0, inf]"),
    (["contact.damping=linear", "contact.dashpot_kg_s=1e9"], "contact.dashpot_kg_s", "too stiff a dashpot"),
    (["contact.damping=kuwabara-kono", "contact.damping_time_us=1e4"], "contact.damping_time_us",
     "too stiff a dashpot"),
    (["contact.damping=linear", "contact.dashpot_kg_s=1", "contact.restitution=0.05"], "contact.damping",
     "contact.restitution = 0"),
    (["contact.damping=linear", "contact.dashpot_kg_s=1", "run.integrator=yoshida4"], "run.integrator",
     "no contact.damping"),
    (["contact.damping=kuwabara-kono", "contact.damping_time_us=0.1", "contact.exponent=1.5"], "contact.damping",
     "exponent ≥ 2"),
]


@pytest.mark.parametrize("overrides, key, phrase", BAD, ids=[b[1] + ":" + " ".join(b[0]) for b in BAD])
def test_bad_feature_input_is_one_line_naming_the_key(capsys, tmp_path, overrides, key, phrase):
    out = tmp_path / "out"
    code = main(["run", *sum((["--set", o] for o in overrides), []), "--out", str(out)])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"taperchain: error: {key}: ") and phrase in lines[0], lines[0]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_the_good_ones_run(capsys):
    for overrides in (["walls.preload_kN=1"], ["contact.damping=linear", "contact.dashpot_kg_s=5"],
                      ["contact.damping=kuwabara-kono", "contact.damping_time_us=0.05", "walls.preload_kN=0.2"]):
        assert main(["run", *sum((["--set", o] for o in overrides), [])]) == 0
        assert "E_K" in capsys.readouterr().out
