"""Java's ``StrictMath.atan2`` and ``StrictMath.hypot`` (fdlibm 5.3), scalar (spec §9.3).

Java's ``Math.atan2`` / ``Math.hypot`` delegate to these routines, which are not correctly rounded: the C
library's ``atan2`` / ``hypot`` (and ``sqrt(dx*dx + dy*dy)``) are 1 ulp off them at times, and the traces
show Java's values. This is a port of fdlibm's ``e_atan2.c`` + ``s_atan.c`` and ``e_hypot.c`` (as in
OpenJDK's ``FdLibm.Atan2`` / ``FdLibm.Atan`` / ``FdLibm.Hypot``), operation by operation in float64.

fdlibm reads and writes the high and low 32-bit words of a double. Here ``_bits`` / ``_from_bits``
reinterpret a float64 as an int64 and back (an LLVM bitcast: no memory, works with ``cache=True``);
``_hi`` is the signed high word (Java's ``int``), ``_lo`` the low word as a non-negative int64. All word
arithmetic stays in int64, where it gives the same values as fdlibm's 32-bit ints (no overflow occurs).

The torch engine uses torch's ``atan2`` / ``hypot`` instead (``paltorch/arena/step.py``): its bearings and
distances can be 1 ulp from these, which the engines' 1e-9 agreement allows.
"""

from __future__ import annotations

import math

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from paltorch.arena.constants import PI
from paltorch.compiled.arena.jit import jit

# s_atan.c: atan(0.5), atan(1), atan(1.5), atan(inf) as hi + lo, and the polynomial coefficients aT[0..10].
_ATAN_HI_0 = float.fromhex("0x1.dac670561bb4fp-2")
_ATAN_HI_1 = float.fromhex("0x1.921fb54442d18p-1")
_ATAN_HI_2 = float.fromhex("0x1.f730bd281f69bp-1")
_ATAN_HI_3 = float.fromhex("0x1.921fb54442d18p0")
_ATAN_LO_0 = float.fromhex("0x1.a2b7f222f65e2p-56")
_ATAN_LO_1 = float.fromhex("0x1.1a62633145c07p-55")
_ATAN_LO_2 = float.fromhex("0x1.007887af0cbbdp-56")
_ATAN_LO_3 = float.fromhex("0x1.1a62633145c07p-54")
_AT0 = float.fromhex("0x1.555555555550dp-2")
_AT1 = float.fromhex("-0x1.999999998ebc4p-3")
_AT2 = float.fromhex("0x1.24924920083ffp-3")
_AT3 = float.fromhex("-0x1.c71c6fe231671p-4")
_AT4 = float.fromhex("0x1.745cdc54c206ep-4")
_AT5 = float.fromhex("-0x1.3b0f2af749a6dp-4")
_AT6 = float.fromhex("0x1.10d66a0d03d51p-4")
_AT7 = float.fromhex("-0x1.dde2d52defd9ap-5")
_AT8 = float.fromhex("0x1.97b4b24760debp-5")
_AT9 = float.fromhex("-0x1.2b4442c6a6c2fp-5")
_AT10 = float.fromhex("0x1.0ad3ae322da11p-6")
_HUGE = 1.0e300

# e_atan2.c
_TINY = 1.0e-300
_PI_O_4 = float.fromhex("0x1.921fb54442d18p-1")
_PI_O_2 = float.fromhex("0x1.921fb54442d18p0")
_PI_LO = float.fromhex("0x1.1a62633145c07p-53")

# e_hypot.c
_TWO_MINUS_600 = float.fromhex("0x1.0p-600")
_TWO_PLUS_600 = float.fromhex("0x1.0p600")
_TWO_PLUS_1022 = float.fromhex("0x1.0p1022")
_TWO_MINUS_1022 = float.fromhex("0x1.0p-1022")

_EXP_BITS = 0x7FF00000  # high word of +inf
_ABS_MASK = 0x7FFFFFFF  # high word without the sign
_LOW_MASK = 0xFFFFFFFF


@intrinsic
def _bits(typingctx, x):
    """``Double.doubleToRawLongBits(x)``."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, n):
    """``Double.longBitsToDouble(n)``."""
    if n != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@jit
def _hi(x: float) -> int:
    """fdlibm's ``__HI(x)``: the signed high 32-bit word."""
    return _bits(x) >> 32


@jit
def _lo(x: float) -> int:
    """fdlibm's ``__LO(x)``: the low 32-bit word (non-negative)."""
    return _bits(x) & _LOW_MASK


@jit
def _with_hi(high: int) -> float:
    """A double whose high word is ``high`` and low word 0 (fdlibm: ``t = 0; __HI(t) = high``)."""
    return _from_bits(high << 32)


@jit
def atan(x: float) -> float:
    """``StrictMath.atan(x)`` (fdlibm ``s_atan.c``)."""
    hx = _hi(x)
    ix = hx & _ABS_MASK
    if ix >= 0x44100000:  # |x| >= 2^66
        if ix > _EXP_BITS or (ix == _EXP_BITS and _lo(x) != 0):
            return x + x  # NaN
        if hx > 0:
            return _ATAN_HI_3 + _ATAN_LO_3
        return -_ATAN_HI_3 - _ATAN_LO_3
    if ix < 0x3FDC0000:  # |x| < 0.4375
        if ix < 0x3E200000:  # |x| < 2^-29
            if _HUGE + x > 1.0:  # (raises inexact in C)
                return x
        ident = -1
    else:
        x = abs(x)
        if ix < 0x3FF30000:  # |x| < 1.1875
            if ix < 0x3FE60000:  # 7/16 <= |x| < 11/16
                ident = 0
                x = (2.0 * x - 1.0) / (2.0 + x)
            else:  # 11/16 <= |x| < 19/16
                ident = 1
                x = (x - 1.0) / (x + 1.0)
        elif ix < 0x40038000:  # |x| < 2.4375
            ident = 2
            x = (x - 1.5) / (1.0 + 1.5 * x)
        else:  # 2.4375 <= |x| < 2^66
            ident = 3
            x = -1.0 / x
    z = x * x
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    if ident < 0:
        return x - x * (s1 + s2)
    if ident == 0:
        hi, lo = _ATAN_HI_0, _ATAN_LO_0
    elif ident == 1:
        hi, lo = _ATAN_HI_1, _ATAN_LO_1
    elif ident == 2:
        hi, lo = _ATAN_HI_2, _ATAN_LO_2
    else:
        hi, lo = _ATAN_HI_3, _ATAN_LO_3
    z = hi - ((x * (s1 + s2) - lo) - x)
    return -z if hx < 0 else z


@jit
def atan2(y: float, x: float) -> float:
    """``StrictMath.atan2(y, x)`` (fdlibm ``e_atan2.c``), the angle of the point (x, y)."""
    if math.isnan(x) or math.isnan(y):
        return x + y
    hx = _hi(x)
    ix = hx & _ABS_MASK
    lx = _lo(x)
    hy = _hi(y)
    iy = hy & _ABS_MASK
    ly = _lo(y)
    if ((hx - 0x3FF00000) | lx) == 0:  # x == 1.0
        return atan(y)
    m = (1 if hy < 0 else 0) | (2 if hx < 0 else 0)  # 2 * sign(x) + sign(y)
    if (iy | ly) == 0:  # y == +-0
        if m <= 1:
            return y
        return PI + _TINY if m == 2 else -PI - _TINY
    if (ix | lx) == 0:  # x == +-0
        return -_PI_O_2 - _TINY if hy < 0 else _PI_O_2 + _TINY
    if ix == _EXP_BITS:  # x == +-inf
        if iy == _EXP_BITS:
            if m == 0:
                return _PI_O_4 + _TINY
            if m == 1:
                return -_PI_O_4 - _TINY
            if m == 2:
                return 3.0 * _PI_O_4 + _TINY
            return -3.0 * _PI_O_4 - _TINY
        if m == 0:
            return 0.0
        if m == 1:
            return -0.0
        if m == 2:
            return PI + _TINY
        return -PI - _TINY
    if iy == _EXP_BITS:  # y == +-inf
        return -_PI_O_2 - _TINY if hy < 0 else _PI_O_2 + _TINY
    k = (iy - ix) >> 20
    if k > 60:  # |y / x| > 2^60
        z = _PI_O_2 + 0.5 * _PI_LO
    elif hx < 0 and k < -60:  # |y| / x < -2^60
        z = 0.0
    else:
        z = atan(abs(y / x))
    if m == 0:
        return z
    if m == 1:
        return -z
    if m == 2:
        return PI - (z - _PI_LO)
    return (z - _PI_LO) - PI


@jit
def hypot(x: float, y: float) -> float:
    """``StrictMath.hypot(x, y)`` (fdlibm ``e_hypot.c``): ``sqrt(x^2 + y^2)`` within 1 ulp, no overflow."""
    a = abs(x)
    b = abs(y)
    if math.isinf(a) or math.isinf(b):
        return math.inf
    if math.isnan(a) or math.isnan(b):
        return a + b
    if b > a:
        a, b = b, a
    ha = _hi(a)
    hb = _hi(b)
    if ha - hb > 0x3C00000:  # a / b > 2^60
        return a + b
    k = 0
    if ha > 0x5F300000:  # a > 2^500: scale a and b by 2^-600
        ha -= 0x25800000
        hb -= 0x25800000
        a = a * _TWO_MINUS_600
        b = b * _TWO_MINUS_600
        k += 600
    if hb < 0x20B00000:  # b < 2^-500
        if hb <= 0x000FFFFF:  # subnormal b or 0
            if b == 0.0:
                return a
            b *= _TWO_PLUS_1022
            a *= _TWO_PLUS_1022
            k -= 1022  # fdlibm keeps ha / hb of the unscaled values here (so does Java's port)
        else:  # scale a and b by 2^600
            ha += 0x25800000
            hb += 0x25800000
            a = a * _TWO_PLUS_600
            b = b * _TWO_PLUS_600
            k -= 600
    w = a - b
    if w > b:
        t1 = _with_hi(ha)
        t2 = a - t1
        w = math.sqrt(t1 * t1 - (b * (-b) - t2 * (a + t1)))
    else:
        a = a + a
        y1 = _with_hi(hb)
        y2 = b - y1
        t1 = _with_hi(ha + 0x00100000)
        t2 = a - t1
        w = math.sqrt(t1 * y1 - (w * (-w) - (t1 * y2 + t2 * b)))
    if k != 0:
        return _power_of_two(k) * w
    return w


@jit
def _power_of_two(k: int) -> float:
    """``2^k`` for a normal exponent ``k`` (fdlibm: ``t1 = 1.0; __HI(t1) += k << 20``)."""
    return _from_bits((k + 1023) << 52)
