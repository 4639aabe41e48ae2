# # Walton–Braun ω or a viscous dashpot: what the loss model does to a tapered chain
#
# This demo shows how to compare the seed's restitution with the
# velocity-dependent dashpots that DEM codes use (LAMMPS's `damping
# viscoelastic` and `damping velocity` among them). The seed (§1.3.3) scales
# the force of an unloading contact by 1 − ω,
#
# $$F = n a\,\delta^{n-1}\ (\dot\delta > 0),\qquad F = (1-\omega)\,n a\,\delta^{n-1}\ (\dot\delta \le 0),$$
#
# so a collision returns the fraction 1 − ω of the energy it stored: its
# coefficient of restitution is $e = \sqrt{1-\omega}$ at every impact speed.
# A dashpot in the overlap rate instead (`contact.damping`, never pulling),
#
# $$\text{Kuwabara–Kono:}\ F = k\big(\delta^{3/2} + A\,\tfrac{d}{dt}\delta^{3/2}\big),\qquad
#   \text{linear:}\ F = k\,\delta^{3/2} + \gamma\,\dot\delta,$$
#
# takes energy in proportion to how fast the contact moves, and to first order
# in the damping (m* the reduced mass, δ_m the peak overlap, B the beta function)
#
# $$1 - e = 1.730\,A\,(k/m^*)^{2/5}\,v^{1/5}\qquad\text{and}\qquad
#   1 - e = \frac{2\gamma\,\delta_m\,B(2/5, 3/2)}{n\,m^* v} \propto v^{-1/5}.$$
#
# Matched to the same e at the seed's 10 m/s, the three models agree there and
# part ways at other speeds: ω leaves the seed's E_K independent of the impact
# speed (the chain is self-similar), a Kuwabara–Kono chain lets less through
# the harder it is hit, a linear-dashpot chain more.
#
# ## Implementation
#
# `pair_restitution` collides two equal free grains; `matched` finds the
# dashpot coefficient giving a target e at 10 m/s (secant on the simulated e);
# `transmitted` is E_K of the seed's lossy chain (Fig. 2.4: N = 15, q = 0.05,
# SiC).

from __future__ import annotations

from pathlib import Path

import numpy as np

from taperchain.output import default_output

from taperchain.model.scene import load_scene
from taperchain.solvers import solve

OMEGA = 0.05
CHAIN = ["chain.grains=15", "chain.taper=0.05", "chain.material=SiC"]
SPEEDS_M_S = (1.0, 10.0, 100.0)
#: contact.damping → its coefficient key.
KEYS = {"kuwabara-kono": "contact.damping_time_us", "linear": "contact.dashpot_kg_s"}


def loss_keys(model: str, value: float) -> list[str]:
    """The scene keys of a loss model: "omega" (Walton–Braun ω) or a contact.damping kind with its coefficient."""
    if model == "omega":
        return [f"contact.restitution={value}"]
    return [f"contact.damping={model}", f"{KEYS[model]}={value}"]


def pair_restitution(model: str, value: float, *, speed_m_s: float = 10.0) -> float:
    """e = (v₂ − v₁)/v₀ after two equal free SiC grains (R = 5 mm) collide at v₀."""
    s = load_scene(overrides=["chain.grains=2", "chain.taper=0", "walls.head=none", "walls.tail=none",
                              "chain.material=SiC", f"impact.velocity_m_s={speed_m_s}", "run.duration_us=100"]
                   + loss_keys(model, value))
    return solve(s, series=()).observables.restitution_e   # (v₂ − v₁)/v₀ once they part (model/impact.py)


def matched(model: str, target: float, *, guess: float, iterations: int = 6) -> float:
    """The coefficient whose pair collision at 10 m/s has restitution ``target`` (secant in log 1 − e)."""
    x0, x1 = guess, 2.0 * guess
    y0, y1 = (np.log(1.0 - pair_restitution(model, x)) for x in (x0, x1))
    goal = np.log(1.0 - target)
    for _ in range(iterations):
        x2 = float(np.exp(np.log(x1) + (goal - y1) * (np.log(x1) - np.log(x0)) / (y1 - y0)))
        x0, y0, x1, y1 = x1, y1, x2, np.log(1.0 - pair_restitution(model, x2))
        if abs(y1 - goal) < 1e-9:
            break
    return x1


def transmitted(model: str, value: float, *, speed_m_s: float = 10.0) -> float:
    """E_K of the seed's lossy chain under the loss model."""
    return solve(load_scene(overrides=CHAIN + [f"impact.velocity_m_s={speed_m_s}"] + loss_keys(model, value))
                 ).observables.E_K


def compare(omega: float = OMEGA) -> dict:
    """The three models matched at 10 m/s: {model: {"value", "e" (per speed), "E_K" (per speed)}}."""
    target = np.sqrt(1.0 - omega)
    values = {"omega": omega, "kuwabara-kono": matched("kuwabara-kono", target, guess=0.1),
              "linear": matched("linear", target, guess=5.0)}
    return {model: {"value": value,
                    "e": np.array([pair_restitution(model, value, speed_m_s=v) for v in SPEEDS_M_S]),
                    "E_K": np.array([transmitted(model, value, speed_m_s=v) for v in SPEEDS_M_S])}
            for model, value in values.items()}


# ## The figure


def visualize(results: dict, path: str | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 3.6))
    left, right = fig.subplots(1, 2)
    names = {"omega": f"Walton–Braun ω = {OMEGA:g}", "kuwabara-kono": "Kuwabara–Kono A = {:.3g} µs",
             "linear": "linear γ = {:.3g} kg/s"}
    for model, r in results.items():
        label = names[model].format(r["value"])
        left.semilogx(SPEEDS_M_S, r["e"], "o-", label=label)
        right.semilogx(SPEEDS_M_S, r["E_K"], "o-", label=label)
    left.set(xlabel="impact speed (m/s)", ylabel="restitution e of a pair",
             title="matched at 10 m/s, apart elsewhere")
    right.set(xlabel="impact speed (m/s)", ylabel="E_K (N = 15, q = 0.05, SiC)",
              title="what reaches the tail")
    left.legend(fontsize=7)
    fig.tight_layout()
    path = path or default_output("demo_damping.png")  # never into the checkout
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    results = compare()
    for model, r in results.items():
        print(f"{model:14s} coefficient {r['value']:.5g}: e = " + ", ".join(f"{e:.5f}" for e in r["e"])
              + " | E_K = " + ", ".join(f"{x:.5f}" for x in r["E_K"]) + f"  (at {SPEEDS_M_S} m/s)")
    visualize(results)
    print(f"wrote {default_output('demo_damping.png')}")
