"""x^μ for 0 < x ≲ 1 as inlined arithmetic, without a libm call, so that a loop over contacts vectorises.

The continuum-plastic law's unloading curve F = F_max·(h(δ − δ_p)/h(δ_max − δ_p))^μ (contact_law.py) is
evaluated for most closed contacts at every step; glibc's ``pow`` there was about half of that kernel's time,
and a loop that calls it is not vectorised. :func:`unit_power` computes

    x^μ = x·exp((μ − 1)·ln x)

with ln and exp in the forms of fdlibm's ``__ieee754_log`` and ``__ieee754_exp`` (Sun Microsystems, 1993;
as in musl's log.c and exp.c): ln x = k·ln2 + ln(1 + f) with 1 + f ∈ [√2/2, √2), ln(1 + f) from
s = f/(2 + f) and a degree-14 polynomial in s; exp y = 2^k·exp(r), |r| ≤ ln2/2, from its Remez rational
form. Each is within 1 ulp; μ − 1 is small (the fitted μ are 0.9–1), so the product's error stays within a
few ulp of x^μ, and μ = 1 gives x exactly. The exponent and mantissa are read and written through the bits
(:func:`bits_of`, :func:`float_of`), and k is rounded by the 1.5·2^52 shift, so there is no branch, no
float↔int conversion and no call.

Valid for normal x (2.2e-308 ≤ x ≤ ~1e300) and |μ − 1| ≤ 1; x = 0 gives 0. On an unloading curve the ratio
is normal (kernel.ratio_of). Measured against ``x**μ`` on 4e6 random x in (e^-40, 1], μ in [0.85, 1.05]: at
most 5 ulp (at most 2 for x above 5e-7), 64 % equal. Below, the relative error grows as |(μ − 1)·ln x| ulp
(~100 ulp at x = e^-700, μ = 1.2) while x^μ itself is < 1e-16 of F_max (tests/discrete/test_power.py).
"""
from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

LN2_HI = 6.93147180369123816490e-01
LN2_LO = 1.90821492927058770002e-10
INV_LN2 = 1.44269504088896338700e+00
LG1, LG2, LG3, LG4 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01, \
    2.222219843214978396e-01
LG5, LG6, LG7 = 1.818357216161805012e-01, 1.531383769920937332e-01, 1.479819860511658591e-01
P1, P2, P3 = 1.66666666666666019037e-01, -2.77777777770155933842e-03, 6.61375632143793436117e-05
P4, P5 = -1.65339022054652515390e-06, 4.13813679705723846039e-08
#: 1.5·2^52: adding it rounds a double of magnitude < 2^51 to an integer held in the low mantissa bits.
SHIFT = 6755399441055744.0
SHIFT_BITS = 0x4338000000000000
#: 1 + f is scaled into [√2/2, √2): 0x3fe6a09e… is the high word of √2/2.
SQRT_HALF_HI = 0x3fe6a09e00000000
ONE_HI = 0x3ff0000000000000
MANTISSA = 0x000fffffffffffff


@intrinsic
def bits_of(typingctx, x):
    """The IEEE-754 bits of a float64 as an int64 (a bitcast)."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def float_of(typingctx, n):
    """The float64 whose IEEE-754 bits are the int64 ``n`` (a bitcast)."""
    if n != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@numba.njit(inline="always")
def unit_power(x, mu):
    """x^μ = x·exp((μ − 1)·ln x) for a normal x > 0 (module docstring); x exactly for μ = 1, 0 for x = 0.

    One function, not a ln and an exp called from it: numba inlines every ``inline="always"`` call site anew, and
    the plastic kernel's compile time counts each.
    """
    # ln x (fdlibm): x = 2^k·(1 + f), 1 + f ∈ [√2/2, √2)
    ix = bits_of(x) + (ONE_HI - SQRT_HALF_HI)
    kf = float_of((ix >> 52) | SHIFT_BITS) - (SHIFT + 1023.0)    # k as a double: no int → float conversion
    f = float_of((ix & MANTISSA) + SQRT_HALF_HI) - 1.0
    hfsq = 0.5 * f * f
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (LG2 + w * (LG4 + w * LG6))
    t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)))
    ln_x = s * (hfsq + (t2 + t1)) + kf * LN2_LO - hfsq + f + kf * LN2_HI
    # exp y (fdlibm): y = k·ln2 + r, |r| ≤ ln2/2
    y = (mu - 1.0) * ln_x
    t = INV_LN2 * y + SHIFT            # k = round(y/ln2) in the low bits of t
    ke = t - SHIFT
    hi = y - ke * LN2_HI
    lo = ke * LN2_LO
    r = hi - lo
    rr = r * r
    c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))))
    e = 1.0 + (r * c / (2.0 - c) - lo + hi)
    return x * (e * float_of((bits_of(t) - SHIFT_BITS + 1023) << 52))
