"""Robot boxes and the ``java.awt.geom`` tests Robocode uses on them, scalar (spec §1.3, §6.4, §9.2).

Twin of ``paltorch.arena.geometry``. Differences: ``intersects_line`` is Cohen-Sutherland as
``Rectangle2D.intersectsLine`` writes it, a real loop (the torch port unrolls it into a fixed number
of masked passes); ``PieArc`` is a namedtuple of the per-arc values, built once per scanner by
``pie_arc``, and its methods are the functions ``pie_contains``, ``pie_start_line_touches`` and
``pie_intersects_box``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from paltorch.arena.constants import DEGREES_TO_RADIANS, RADIANS_TO_DEGREES, ROBOT_HALF_WIDTH, ROBOT_WIDTH
from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.jit import jit

# The box of a segment never needs more clips than this (one vertical, one horizontal); the
# loop of Rectangle2D.intersectsLine ends by itself, the bound only guards against NaN input.
_MAX_CLIPS = 8

# Cohen-Sutherland outcode bits, as java.awt.geom.Rectangle2D.OUT_*
_OUT_LEFT = 1
_OUT_LOW_Y = 2  # y < box y (Java's OUT_TOP: y down)
_OUT_RIGHT = 4
_OUT_HIGH_Y = 8  # y > box y + 36 (Java's OUT_BOTTOM)


@jit
def box_corner(centre: float) -> float:
    """Lower corner of a robot box along one axis: ``float(c - 18)`` (BoundingRectangle.setRect)."""
    return float(np.float32(centre - ROBOT_HALF_WIDTH))


@jit
def boxes_intersect(ax: float, ay: float, bx: float, by: float) -> bool:
    """``Rectangle2D.intersects`` of two 36x36 boxes given by lower corners; touching is no hit."""
    return (bx + ROBOT_WIDTH > ax) and (by + ROBOT_WIDTH > ay) and (bx < ax + ROBOT_WIDTH) and (by < ay + ROBOT_WIDTH)


@jit
def box_contains(bx: float, by: float, px: float, py: float) -> bool:
    """``Rectangle2D.contains(x, y)``: left/bottom edges inclusive, right/top exclusive."""
    return (px >= bx) and (py >= by) and (px < bx + ROBOT_WIDTH) and (py < by + ROBOT_WIDTH)


@jit
def _outcode(bx: float, by: float, px: float, py: float) -> int:
    """``BoundingRectangle.outcode``: the boundary counts as inside (spec §1.3)."""
    out = 0
    if px < bx:
        out |= _OUT_LEFT
    elif px > bx + ROBOT_WIDTH:
        out |= _OUT_RIGHT
    if py < by:
        out |= _OUT_LOW_Y
    elif py > by + ROBOT_WIDTH:
        out |= _OUT_HIGH_Y
    return out


@jit
def intersects_line(bx: float, by: float, x1: float, y1: float, x2: float, y2: float) -> bool:
    """``Rectangle2D.intersectsLine``: does the segment (x1, y1)-(x2, y2) touch the box?

    Cohen-Sutherland: clip the first end point against one violated edge at a time until it lies
    inside (hit) or both end points lie beyond one edge (miss).
    """
    out2 = _outcode(bx, by, x2, y2)
    if out2 == 0:
        return True
    for _ in range(_MAX_CLIPS):
        out1 = _outcode(bx, by, x1, y1)
        if out1 == 0:
            return True
        if out1 & out2:
            return False
        if out1 & (_OUT_LEFT | _OUT_RIGHT):
            edge = bx + ROBOT_WIDTH if out1 & _OUT_RIGHT else bx
            y1 = y1 + (edge - x1) * (y2 - y1) / (x2 - x1)
            x1 = edge
        else:
            edge = by + ROBOT_WIDTH if out1 & _OUT_HIGH_Y else by
            x1 = x1 + (edge - y1) * (x2 - x1) / (y2 - y1)
            y1 = edge
    return _outcode(bx, by, x1, y1) == 0


@jit
def _normalize_degrees(angle: float) -> float:
    """``Arc2D.normalizeDegrees`` for angles in (-540, 540] (all the scan ever passes)."""
    if angle > 180.0:
        return angle - 360.0
    if angle <= -180.0:
        return angle + 360.0
    return angle


@jit
def arc_contains_angle(start: float, extent: float, angle: float) -> bool:
    """``Arc2D.containsAngle``: is ``angle`` (degrees) inside the arc's angular range?"""
    backwards = extent < 0.0
    ext = abs(extent)
    if ext >= 360.0:
        return True
    rel = _normalize_degrees(angle) - _normalize_degrees(start)
    if backwards:
        rel = -rel
    if rel < 0.0:
        rel = rel + 360.0
    return (rel >= 0.0) and (rel < ext)


# A PIE Arc2D.Double around (cx, cy): the frame, the centre, the start and end points, which of
# the four axis directions the arc contains (the per-arc part of Arc2D.intersects).
PieArc = namedtuple(
    "PieArc",
    ("ax", "ay", "size", "axw", "ayh", "axc", "ayc", "start", "extent", "sx", "sy", "ex", "ey",
     "has_0", "has_90", "has_180", "has_270"),
)  # fmt: skip


@jit
def pie_arc(cx: float, cy: float, radius: float, start: float, extent: float) -> PieArc:
    """``Arc2D.setArcByCenter(cx, cy, r, start, extent, PIE)`` (degrees, Java's y-down convention)."""
    ax = cx - radius
    ay = cy - radius
    size = 2.0 * radius
    a0 = -start * DEGREES_TO_RADIANS  # getStartPoint: toRadians(-start)
    a1 = (-start - extent) * DEGREES_TO_RADIANS  # getEndPoint: toRadians(-start - extent)
    return PieArc(
        ax,
        ay,
        size,
        ax + size,
        ay + size,
        ax + size / 2.0,
        ay + size / 2.0,
        start,
        extent,
        ax + (math.cos(a0) * 0.5 + 0.5) * size,
        ay + (math.sin(a0) * 0.5 + 0.5) * size,
        ax + (math.cos(a1) * 0.5 + 0.5) * size,
        ay + (math.sin(a1) * 0.5 + 0.5) * size,
        arc_contains_angle(start, extent, 0.0),
        arc_contains_angle(start, extent, 90.0),
        arc_contains_angle(start, extent, 180.0),
        arc_contains_angle(start, extent, 270.0),
    )


@jit
def pie_contains(arc: PieArc, px: float, py: float) -> bool:
    """``Arc2D.contains(x, y)`` for a PIE arc."""
    normx = (px - arc.ax) / arc.size - 0.5
    normy = (py - arc.ay) / arc.size - 0.5
    if not ((normx * normx + normy * normy) < 0.25):
        return False
    ang = -(fdlibm.atan2(normy, normx) * RADIANS_TO_DEGREES)
    return arc_contains_angle(arc.start, arc.extent, ang)


@jit
def pie_start_line_touches(arc: PieArc, bx: float, by: float) -> bool:
    """The box touches the segment from the centre to the start point (``intersectsLine``)."""
    return intersects_line(bx, by, arc.axc, arc.ayc, arc.sx, arc.sy)


@jit
def pie_intersects_box(arc: PieArc, bx: float, by: float, start_line: bool) -> bool:
    """``Arc2D.intersects(rect)`` of a PIE arc and a 36x36 box with lower corner (bx, by).

    ``start_line``: ``pie_start_line_touches(arc, bx, by)``, which the caller has already.
    """
    if arc.extent == 0.0:
        return False
    xw = bx + ROBOT_WIDTH
    yh = by + ROBOT_WIDTH
    if (bx >= arc.axw) or (by >= arc.ayh) or (xw <= arc.ax) or (yh <= arc.ay):
        return False
    if (arc.ayc >= by) and (arc.ayc <= yh):
        if (arc.sx < xw) and (arc.ex < xw) and (arc.axc < xw) and (arc.axw > bx) and arc.has_0:
            return True
        if (arc.sx > bx) and (arc.ex > bx) and (arc.axc > bx) and (arc.ax < xw) and arc.has_180:
            return True
    if (arc.axc >= bx) and (arc.axc <= xw):
        if (arc.sy > by) and (arc.ey > by) and (arc.ayc > by) and (arc.ay < yh) and arc.has_90:
            return True
        if (arc.sy < yh) and (arc.ey < yh) and (arc.ayc < yh) and (arc.ayh > by) and arc.has_270:
            return True
    if start_line or intersects_line(bx, by, arc.axc, arc.ayc, arc.ex, arc.ey):
        return True
    return (
        pie_contains(arc, bx, by) or pie_contains(arc, xw, by) or pie_contains(arc, bx, yh) or pie_contains(arc, xw, yh)
    )
