"""Angle normalisations of ``robocode.util.Utils`` (spec §2.3), scalar; twin of ``paltorch.arena.angles``.

Java's ``%`` on doubles is C's ``fmod`` (exact), as ``np.fmod`` is. An angle already inside the
open interval ``(-m, m)`` is its own remainder (C99 7.12.10.1: the result has the sign of x and a
magnitude below |m|, and it is exact, so ``fmod(x, m) == x`` there, ``-0.0`` included), so
``_remainder`` calls libm only outside it: most angles the engine normalises are sums of two
normalised angles, and numba's ``np.fmod`` is a call into its helper (about 2% of the arena's time).
"""

from __future__ import annotations

import numpy as np

from paltorch.arena.constants import (
    DEGREES_TO_RADIANS,
    HALF_PI,
    NEAR_DELTA,
    PI,
    RADIANS_TO_DEGREES,
    THREE_HALF_PI,
    TWO_PI,
)
from paltorch.compiled.arena.jit import jit


@jit
def _remainder(angle: float, modulus: float) -> float:
    """``angle % modulus`` (Java's double ``%``, C's ``fmod``) for a positive ``modulus``; NaN stays NaN."""
    if -modulus < angle < modulus:
        return angle
    return np.fmod(angle, modulus)


@jit
def is_near(a: float, b: float) -> bool:
    """``Utils.isNear``: ``|a - b| < 1e-5``."""
    return abs(a - b) < NEAR_DELTA


@jit
def normal_absolute_angle(angle: float) -> float:
    """``Utils.normalAbsoluteAngle``: ``a % 2pi``, plus ``2pi`` if negative (a tiny negative gives 2pi)."""
    r = _remainder(angle, TWO_PI)
    return r if r >= 0 else r + TWO_PI


@jit
def normal_relative_angle(angle: float) -> float:
    """``Utils.normalRelativeAngle``: the angle in ``[-pi, pi)``."""
    r = _remainder(angle, TWO_PI)
    if r >= 0:
        return r if r < PI else r - TWO_PI
    return r if r >= -PI else r + TWO_PI


@jit
def normal_relative_angle_degrees(angle: float) -> float:
    """``Utils.normalRelativeAngleDegrees``: the angle in ``[-180, 180)`` degrees."""
    r = _remainder(angle, 360.0)
    if r >= 0:
        return r if r < 180.0 else r - 360.0
    return r if r >= -180.0 else r + 360.0


@jit
def to_degrees(angle: float) -> float:
    """``Math.toDegrees`` (Java 9+: one multiplication)."""
    return angle * RADIANS_TO_DEGREES


@jit
def to_radians(angle: float) -> float:
    """``Math.toRadians`` (Java 9+: one multiplication)."""
    return angle * DEGREES_TO_RADIANS


@jit
def normal_near_absolute_angle(angle: float) -> float:
    """``Utils.normalNearAbsoluteAngle``: snapped to 0, pi/2, pi, 3pi/2 within 1e-5 (2pi -> 0)."""
    a = normal_absolute_angle(angle)
    if is_near(a, PI):
        return PI
    if a < PI:
        if is_near(a, 0.0):
            return 0.0
        if is_near(a, HALF_PI):
            return HALF_PI
        return a
    if is_near(a, THREE_HALF_PI):
        return THREE_HALF_PI
    if is_near(a, TWO_PI):
        return 0.0
    return a
