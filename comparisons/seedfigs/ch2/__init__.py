"""Chapter 2 of the seed: the simple tapered chain (STC), one module per topic.

- :mod:`.hard_spheres` — the hard-sphere approximation (Fig. 2.2, 2.3);
- :mod:`.temporal` — the tail grain's KE in time (Fig. 2.4, 2.5);
- :mod:`.tail_grains` — grains 11–15 and the net forces on head and tail (Fig. 2.6, 2.7);
- :mod:`.surfaces` — numerical E_K and F_N surfaces and the hard-sphere gap (Fig. 2.8–2.10);
- :mod:`.partition` — energy partition, recurrence, KE per grain, landscape (Fig. 2.11–2.14);
- :mod:`.distributions` — velocity distributions, |v|max relaxation (Fig. 2.15, 2.16, 2.25);
- :mod:`.virial` — the virial theorem for the chain and per grain (Fig. 2.17–2.21);
- :mod:`.fluctuations` — F(t), ⟨F⟩ and eq. 2.13/2.14 (Fig. 2.22–2.24);
- :mod:`.weibull` — the E_K(ω, q) model of eq. 2.16/2.17 (Fig. 2.26).

Grains are numbered from the head (1 = impacted end) in every figure; the
seed numbers Fig. 2.15/2.16 from the tail.
"""
