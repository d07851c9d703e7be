"""Angle normalisations of ``robocode.util.Utils`` (spec §2.3), shape-preserving.

Java's ``%`` on doubles is C's ``fmod`` (truncated remainder), which ``torch.fmod`` reproduces
bit for bit; the branches are written as ``torch.where`` so they vectorise.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.constants import (
    DEGREES_TO_RADIANS,
    HALF_PI,
    NEAR_DELTA,
    PI,
    RADIANS_TO_DEGREES,
    THREE_HALF_PI,
    TWO_PI,
)


def is_near(a: Tensor, b: float | Tensor) -> Tensor:
    """``Utils.isNear``: ``|a - b| < 1e-5``."""
    return (a - b).abs() < NEAR_DELTA


def normal_absolute_angle(angle: Tensor) -> Tensor:
    """``Utils.normalAbsoluteAngle``: ``a % 2pi``, plus ``2pi`` if negative.

    A tiny negative angle gives exactly ``2pi`` (not 0), as in Java (spec §2.3, [T:c t=189]).
    """
    r = torch.fmod(angle, TWO_PI)
    return torch.where(r >= 0, r, r + TWO_PI)


def normal_relative_angle(angle: Tensor) -> Tensor:
    """``Utils.normalRelativeAngle``: the angle in ``[-pi, pi)``."""
    r = torch.fmod(angle, TWO_PI)
    pos = torch.where(r < PI, r, r - TWO_PI)
    neg = torch.where(r >= -PI, r, r + TWO_PI)
    return torch.where(r >= 0, pos, neg)


def normal_relative_angle_degrees(angle: Tensor) -> Tensor:
    """``Utils.normalRelativeAngleDegrees``: the angle in ``[-180, 180)`` degrees."""
    r = torch.fmod(angle, 360.0)
    pos = torch.where(r < 180.0, r, r - 360.0)
    neg = torch.where(r >= -180.0, r, r + 360.0)
    return torch.where(r >= 0, pos, neg)


def to_degrees(angle: Tensor) -> Tensor:
    """``Math.toDegrees`` (Java 9+: one multiplication)."""
    return angle * RADIANS_TO_DEGREES


def to_radians(angle: Tensor) -> Tensor:
    """``Math.toRadians`` (Java 9+: one multiplication)."""
    return angle * DEGREES_TO_RADIANS


def normal_near_absolute_angle(angle: Tensor) -> Tensor:
    """``Utils.normalNearAbsoluteAngle``: absolute angle snapped to 0, pi/2, pi, 3pi/2 within 1e-5.

    A value within 1e-5 of ``2pi`` also becomes 0 (spec §2.3).
    """
    a = normal_absolute_angle(angle)
    low = a < PI
    snapped = torch.where(
        low,
        torch.where(is_near(a, 0.0), torch.zeros_like(a), torch.where(is_near(a, HALF_PI), HALF_PI, a)),
        torch.where(is_near(a, THREE_HALF_PI), THREE_HALF_PI, torch.where(is_near(a, TWO_PI), 0.0, a)),
    )
    return torch.where(is_near(a, PI), PI, snapped)
