"""The first-peak observables of a discrete run, from the kernels' event brackets.

E_K = KE_out/KE_in (seed §2.3.2, Appendix E), F_out, the first peak of the
force on the tail wall, and F_tail_net, the seed's own F_out (the first
peak of the net force m·a pushing the tail grain towards the wall, before its
kinetic-energy peak), as :mod:`taperchain.model.run`
defines them for every solver. The kernels (kernel.py, batch.py) watch the tail grain and store the
two states around each peak in their ``events`` array; :func:`brackets` reads
that layout (the kernels' own, kernel.EV_*) into solver-neutral
:class:`~taperchain.model.peaks.Bracket`\\ s, and :func:`first_peaks` refines
them with :mod:`taperchain.model.peaks`:

- tail speed v(t) with dv/dt = a: KE_out = ½·m·v² at the zero of a;
- tail-wall overlap u(t) with du/dt = v: F_out = k_tail·u_max^(n−1);
- the tail grain's acceleration a at three steps: F_tail_net = m·a_max at
  the vertex of their parabola.

Without a tail wall the tail grain separates and flies off: its kinetic
energy stops growing when its last contact opens (m·v·a reaches 0), and that
plateau is KE_out; F_out is then undefined (None).

Under a preload F0 (preload.py) the observables stay those of the impact: the
tail grain's kinetic energy and net force are zero at rest anyway, and F_out
is the first peak of the tail-wall force above F0, k_tail·(u_max + Δ)^(n−1) − F0.
"""
from __future__ import annotations

from taperchain.model.peaks import (PEAK_THRESHOLD, Bracket, Samples, kinetic_energy_peak, overlap_peak,
                                    parabola_extremum)

from . import kernel as K

__all__ = ["PEAK_THRESHOLD", "brackets", "first_peaks"]


def brackets(events) -> tuple[Bracket | None, Bracket | None, Samples | None]:
    """(kinetic-energy bracket in (v, a), tail-wall bracket in (u, v), net-force samples of a) from ``events``."""
    ke = wall = net = None
    if events[K.EV_KE_FOUND] > 0:
        b = K.EV_KE_BRACKET
        ke = Bracket(int(events[K.EV_KE_STEP]), events[b], events[b + 1], events[b + 2], events[b + 3])
    if events[K.EV_F_FOUND] > 0:
        b = K.EV_F_BRACKET
        wall = Bracket(int(events[K.EV_F_STEP]), events[b], events[b + 1], events[b + 2], events[b + 3])
    if events[K.EV_N_FOUND] > 0:
        b = K.EV_N_BRACKET
        net = Samples(int(events[K.EV_N_STEP]), events[b], events[b + 1], events[b + 2])
    return ke, wall, net


def first_peaks(events, *, grains: int, tail_mass_mg: float, ke_in_J: float, k_tail: float,
                exponent: float, dt_us: float, tail_offset_mm: float = 0.0, preload_kN: float = 0.0):
    """(E_K, t_peak_us, F_out_kN, t_F_out_us, F_tail_net_kN, t_F_tail_net_us) from ``events``; None where not found.

    N = 1: the head is the tail and its kinetic energy peaks at t = 0 (E_K = 1).
    Preloaded: F_out is the peak's excess over F0 (the tail wall moved in by Δ).
    """
    e_k = t_peak = f_out = t_f = f_net = t_net = None
    ke, wall, net = brackets(events)
    if grains == 1:
        e_k, t_peak = 1.0, 0.0
    elif ke is not None:
        t_peak, ke_out = kinetic_energy_peak(ke, mass_mg=tail_mass_mg, dt_us=dt_us)
        e_k = ke_out / ke_in_J
    if wall is not None:
        t_f, u_peak = overlap_peak(wall, dt_us=dt_us)
        if preload_kN > 0.0:
            f_out = k_tail * (u_peak + tail_offset_mm) ** (exponent - 1.0) - preload_kN
        else:
            f_out = k_tail * u_peak ** (exponent - 1.0)
    if net is not None:
        t_net, a_max = parabola_extremum(net, dt_us=dt_us)
        f_net = tail_mass_mg * a_max
    return e_k, t_peak, f_out, t_f, f_net, t_net
