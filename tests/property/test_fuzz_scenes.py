"""Random valid scenes through ``taperchain run``: each runs and closes its energy account to its documented
tolerance, or is refused (exit 2) or stopped (exit 3) with one line. Never a traceback, never another exit
status, never more steps than it said it would take (within :data:`STEPS_OVER_ESTIMATE`).

The falsifying example prints as the command line that reproduces it (``note``). CI draws
:func:`fuzz_strategies.examples` of each (tests/conftest.py: ``--hypothesis-profile=long`` for 10×).
"""
import json
import math
import re

from fuzz_strategies import command_line, discrete_scenes, examples, fem_scenes, overrides, run_cli
from hypothesis import event, given, note, settings

#: The discrete solver's documented tolerance (docs/hard_cases.md: "|energy error| ≤ 1e-4 when lossless";
#: discrete/solver.py warns above it).
DISCRETE_ENERGY = 1.0e-4
#: The FEM's (docs/fem.md, "Energy"): its account closes to 2.6e-3 on every documented case; a run whose account
#: is off by more than 1 % is stopped (fem/run.py, ENERGY_STOP), so a finished one is within it.
FEM_ENERGY = 1.0e-2
#: A run may take at most this × its estimated steps (the estimates are within 0.34–1.53 on the cases of
#: docs/hard_cases.md) once it is long enough to matter: beyond both it would have run silently past what it
#: said. Below SILENT_S of estimated work (each step at the estimate's own cost per step) it may err more: a
#: 0.01 s run that takes 8× its estimated steps (an adaptive chain of two, found by this test) hides nothing.
STEPS_OVER_ESTIMATE = 4.0
SILENT_S = 2.0


def outcome(message: str) -> str:
    """A refusal's key, or a stop's kind, place and reason with its numbers as #, so that the statistics
    (``--hypothesis-show-statistics``) count alike stops together."""
    if message.split(":")[0].count(".") == 1 and " " not in message.split(":")[0]:  # "section.key: …", a refusal
        return message.split(":")[0]
    return re.sub(r"\d[\d.e+-]*", "#", message.split(";")[0])[:100]


def check_outcome(scene: dict, code: int, out: str, err: str, *, tolerance: float) -> dict | None:
    """Assert one of the outcomes; the summary of a finished run, None for a refused or stopped one."""
    note(command_line(scene))
    note(f"exit {code}; stderr: {err.strip()!r}")
    assert "Traceback" not in err and "Traceback" not in out
    assert code in (0, 2, 3), f"exit status {code}"
    lines = err.strip().splitlines()
    assert all(line.startswith("taperchain: ") for line in lines), lines
    errors = [line for line in lines if line.startswith("taperchain: error: ")]
    if code != 0:
        assert len(errors) == 1 and out == "", (errors, out)
        event(f"exit {code}: {outcome(errors[0].removeprefix('taperchain: error: '))}")
        return None
    event("exit 0")
    assert errors == []
    summary = json.loads(out)
    for name, value in summary.items():
        if isinstance(value, float):
            assert math.isfinite(value), f"{name} = {value}"
    ke_in = summary["KE_in_J"]
    if summary["energy_error"] is not None:  # lossless
        assert abs(summary["energy_error"]) <= tolerance, summary["energy_error"]
    else:  # lossy: the energy only falls
        assert summary["energy_final_J"] <= ke_in * (1.0 + tolerance), summary["energy_final_J"] / ke_in
    estimated_steps = summary.get("estimated_steps")
    estimated_s = summary.get("estimated_kernel_s", summary.get("estimated_wall_s"))
    if estimated_steps and estimated_s:
        per_step_s = estimated_s / estimated_steps
        allowed = max(STEPS_OVER_ESTIMATE * estimated_steps, SILENT_S / per_step_s)
        assert summary["steps"] <= allowed, (summary["steps"], estimated_steps, estimated_s)
        if summary["steps"] > STEPS_OVER_ESTIMATE * estimated_steps:  # allowed, but counted in the statistics
            event(f"steps > {STEPS_OVER_ESTIMATE:g}× the estimate, under {SILENT_S:g} s of estimated work")
    return summary


@settings(max_examples=examples(40))
@given(discrete_scenes())
def test_a_random_discrete_scene_runs_and_conserves_or_is_refused_or_stopped_in_one_line(scene):
    code, out, err = run_cli(["run", "--json", *[a for s in overrides(scene) for a in ("--set", s)]])
    check_outcome(scene, code, out, err, tolerance=DISCRETE_ENERGY)


@settings(max_examples=examples(8))
@given(fem_scenes())
def test_a_random_fem_scene_runs_and_closes_its_account_or_is_refused_or_stopped_in_one_line(scene):
    code, out, err = run_cli(["run", "--json", *[a for s in overrides(scene) for a in ("--set", s)]])
    check_outcome(scene, code, out, err, tolerance=FEM_ENERGY)
