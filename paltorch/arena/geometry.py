"""Robot boxes and the ``java.awt.geom`` tests Robocode uses on them (spec §1.3, §6.4, §9.2).

A robot's box is a ``Rectangle2D.Float``: its corner is rounded to float32 when set, and every
test is then evaluated in double from those float32 values. The float32 rounding decides real
outcomes ([T:j]), so boxes are stored as float32-rounded corners in the arena's dtype.

``intersects_line`` ports ``Rectangle2D.intersectsLine`` (Cohen-Sutherland clipping) with the
loop unrolled into masked passes; ``pie_intersects_box`` ports ``Arc2D.intersects`` for a PIE arc.
All functions broadcast over any leading shape.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.constants import DEGREES_TO_RADIANS, ROBOT_HALF_WIDTH, ROBOT_WIDTH

# Clipping passes of the unrolled Cohen-Sutherland loop. Each pass clips against one edge; a
# segment needs at most one vertical and one horizontal clip, the rest is headroom for rounding.
_CLIP_PASSES = 4
RADIANS_TO_DEGREES = 57.29577951308232  # Math.toDegrees factor on Java 9+


def box_corner(centre: Tensor) -> Tensor:
    """Lower corner of a robot box along one axis: ``float(c - 18)`` (BoundingRectangle.setRect)."""
    return (centre - ROBOT_HALF_WIDTH).to(torch.float32).to(centre.dtype)


def boxes_intersect(ax: Tensor, ay: Tensor, bx: Tensor, by: Tensor) -> Tensor:
    """``Rectangle2D.intersects`` of two 36x36 boxes given by lower corners; touching is no hit."""
    return (bx + ROBOT_WIDTH > ax) & (by + ROBOT_WIDTH > ay) & (bx < ax + ROBOT_WIDTH) & (by < ay + ROBOT_WIDTH)


def box_contains(bx: Tensor, by: Tensor, px: Tensor, py: Tensor) -> Tensor:
    """``Rectangle2D.contains(x, y)``: left/bottom edges inclusive, right/top exclusive."""
    return (px >= bx) & (py >= by) & (px < bx + ROBOT_WIDTH) & (py < by + ROBOT_WIDTH)


def _outcode(bx: Tensor, by: Tensor, px: Tensor, py: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """The four outcode bits (left, right, low-y, high-y) of a point against a box."""
    return px < bx, px > bx + ROBOT_WIDTH, py < by, py > by + ROBOT_WIDTH


def intersects_line(bx: Tensor, by: Tensor, x1: Tensor, y1: Tensor, x2: Tensor, y2: Tensor) -> Tensor:
    """``Rectangle2D.intersectsLine``: does the segment (x1, y1)-(x2, y2) touch the box?

    The boundary counts as inside (a segment that touches an edge hits, spec §1.3).
    """
    l2, r2, b2, t2 = _outcode(bx, by, x2, y2)
    result = ~(l2 | r2 | b2 | t2)
    done = result.clone()
    for _ in range(_CLIP_PASSES):
        l1, r1, b1, t1 = _outcode(bx, by, x1, y1)
        inside = ~(l1 | r1 | b1 | t1)
        result = result | (inside & ~done)
        done = done | inside | (l1 & l2) | (r1 & r2) | (b1 & b2) | (t1 & t2)
        clip_x = l1 | r1
        edge_x = torch.where(r1, bx + ROBOT_WIDTH, bx)
        edge_y = torch.where(t1, by + ROBOT_WIDTH, by)
        new_y_at_x = y1 + (edge_x - x1) * (y2 - y1) / (x2 - x1)
        new_x_at_y = x1 + (edge_y - y1) * (x2 - x1) / (y2 - y1)
        x1 = torch.where(done, x1, torch.where(clip_x, edge_x, new_x_at_y))
        y1 = torch.where(done, y1, torch.where(clip_x, new_y_at_x, edge_y))
    l1, r1, b1, t1 = _outcode(bx, by, x1, y1)
    return result | (~done & ~(l1 | r1 | b1 | t1))


def _normalize_degrees(angle: Tensor) -> Tensor:
    """``Arc2D.normalizeDegrees`` for angles in (-540, 540] (all the scan ever passes)."""
    return torch.where(angle > 180.0, angle - 360.0, torch.where(angle <= -180.0, angle + 360.0, angle))


def arc_contains_angle(start: Tensor, extent: Tensor, angle: Tensor | float) -> Tensor:
    """``Arc2D.containsAngle``: is ``angle`` (degrees) inside the arc's angular range?"""
    backwards = extent < 0.0
    ext = extent.abs()
    rel = _normalize_degrees(torch.as_tensor(angle, dtype=start.dtype)) - _normalize_degrees(start)
    rel = torch.where(backwards, -rel, rel)
    rel = torch.where(rel < 0.0, rel + 360.0, rel)
    return (ext >= 360.0) | ((rel >= 0.0) & (rel < ext))


class PieArc:
    """A PIE ``Arc2D.Double`` of radius ``r`` around (cx, cy); the per-arc part of the tests.

    Args:
        cx, cy: ``[...]`` centre, px.
        radius: px.
        start, extent: ``[...]`` start angle and extent in degrees, Java's y-down convention
            (counter-clockwise on screen), exactly as ``RobotPeer.scan`` passes them.
    """

    def __init__(self, cx: Tensor, cy: Tensor, radius: float, start: Tensor, extent: Tensor) -> None:
        self.ax = cx - radius  # [...] Arc2D x
        self.ay = cy - radius
        self.size = 2.0 * radius
        self.axw = self.ax + self.size
        self.ayh = self.ay + self.size
        self.axc = self.ax + self.size / 2.0  # getCenterX
        self.ayc = self.ay + self.size / 2.0
        self.start, self.extent = start, extent
        a0 = -start * DEGREES_TO_RADIANS  # getStartPoint: toRadians(-start)
        a1 = (-start - extent) * DEGREES_TO_RADIANS  # getEndPoint: toRadians(-start - extent)
        self.sx = self.ax + (torch.cos(a0) * 0.5 + 0.5) * self.size
        self.sy = self.ay + (torch.sin(a0) * 0.5 + 0.5) * self.size
        self.ex = self.ax + (torch.cos(a1) * 0.5 + 0.5) * self.size
        self.ey = self.ay + (torch.sin(a1) * 0.5 + 0.5) * self.size
        self.has_0 = arc_contains_angle(start, extent, 0.0)
        self.has_90 = arc_contains_angle(start, extent, 90.0)
        self.has_180 = arc_contains_angle(start, extent, 180.0)
        self.has_270 = arc_contains_angle(start, extent, 270.0)

    def contains(self, px: Tensor, py: Tensor) -> Tensor:
        """``Arc2D.contains(x, y)`` for a PIE arc."""
        normx = (px - self.ax) / self.size - 0.5
        normy = (py - self.ay) / self.size - 0.5
        inside = (normx * normx + normy * normy) < 0.25
        ang = -(mathfn.atan2(normy, normx) * RADIANS_TO_DEGREES)
        return inside & arc_contains_angle(self.start, self.extent, ang)

    def start_line_touches(self, bx: Tensor, by: Tensor) -> Tensor:
        """The box touches the segment from the centre to the start point (``intersectsLine``)."""
        return intersects_line(bx, by, self.axc, self.ayc, self.sx, self.sy)

    def intersects_box(self, bx: Tensor, by: Tensor, start_line: Tensor | None = None) -> Tensor:
        """``Arc2D.intersects(rect)`` of this PIE arc and a 36x36 box with lower corner (bx, by).

        ``start_line``: ``start_line_touches(bx, by)`` if the caller has it already.
        """
        xw = bx + ROBOT_WIDTH
        yh = by + ROBOT_WIDTH
        in_bbox = ~((bx >= self.axw) | (by >= self.ayh) | (xw <= self.ax) | (yh <= self.ay))
        axis_h = (
            (self.ayc >= by)
            & (self.ayc <= yh)
            & (
                ((self.sx < xw) & (self.ex < xw) & (self.axc < xw) & (self.axw > bx) & self.has_0)
                | ((self.sx > bx) & (self.ex > bx) & (self.axc > bx) & (self.ax < xw) & self.has_180)
            )
        )
        axis_v = (
            (self.axc >= bx)
            & (self.axc <= xw)
            & (
                ((self.sy > by) & (self.ey > by) & (self.ayc > by) & (self.ay < yh) & self.has_90)
                | ((self.sy < yh) & (self.ey < yh) & (self.ayc < yh) & (self.ayh > by) & self.has_270)
            )
        )
        if start_line is None:
            start_line = self.start_line_touches(bx, by)
        slices = start_line | intersects_line(bx, by, self.axc, self.ayc, self.ex, self.ey)
        corners = self.contains(bx, by) | self.contains(xw, by) | self.contains(bx, yh) | self.contains(xw, yh)
        return (self.extent != 0.0) & in_bbox & (axis_h | axis_v | slices | corners)
