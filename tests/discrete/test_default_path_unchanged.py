"""The default (fixed-step) discrete path gives the same numbers, to the last bit, as before the
reliability work: E_K, F_out, F_tail_net, their times, the energy error, steps, dt and recorded series
of 16 scenes (tests/data/fingerprint.py made tests/data/default_path.json from the code before it)."""
import json
import sys
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data"


def test_default_path_numbers_are_unchanged_bit_for_bit():
    sys.path.insert(0, str(DATA))
    try:
        from fingerprint import fingerprint
    finally:
        sys.path.remove(str(DATA))
    stored = json.loads((DATA / "default_path.json").read_text())
    assert fingerprint() == stored
