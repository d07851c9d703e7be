"""Radar scans, scalar; twin of ``paltorch.arena.rules.radar`` (RobotPeer.scan / intersects; spec §9).

A scan is the pie sector of radius 1200 from the radar heading at the start of the turn to the one
after it, centred on the scanner's position after moving, tested against the other living robots'
float32 boxes with ``Arc2D.intersects`` plus the segment to the sector's start point.

Two early rejections and one early acceptance come before the exact test (``sector_verdict``), and
change no result: a box whose centre is more than 1200 px plus its half diagonal away, or whose
enclosing disc lies wholly outside one of the two half-planes that bound the swept wedge (the sweep
is at most pi, so the sector is their intersection with the disc), is not seen; a box whose
enclosing disc lies wholly inside both half-planes and the disc is seen (every corner is in the
sector, and ``Arc2D.intersects`` is True as soon as one corner is). All keep a margin (``_MARGIN``)
far above any rounding and far below a robot.
Bearings and distances use the fdlibm ``atan2``/``hypot`` of Java (spec §9.3).
"""

from __future__ import annotations

import math

from paltorch.arena.constants import HALF_PI, PI, RADAR_SCAN_RADIUS, ROBOT_HALF_WIDTH, TWO_PI
from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_absolute_angle, normal_relative_angle
from paltorch.compiled.arena.geometry import pie_arc, pie_intersects_box, pie_start_line_touches
from paltorch.compiled.arena.jit import jit, jit_inline

_BOX_HALF_DIAGONAL = ROBOT_HALF_WIDTH * math.sqrt(2.0)  # px: no point of a box is farther from its centre
_MARGIN = 1e-3  # px, of the early rejections and the early acceptance
_REACH = RADAR_SCAN_RADIUS + _BOX_HALF_DIAGONAL + _MARGIN  # px: a centre farther away is not seen
_INNER = RADAR_SCAN_RADIUS - _BOX_HALF_DIAGONAL - _MARGIN  # px: a box centred nearer is inside the disc
_CLEAR = _BOX_HALF_DIAGONAL + _MARGIN  # px: distance of the centre from a ray that decides its side
OUTSIDE, UNDECIDED, INSIDE = -1, 0, 1  # sector_verdict


@jit
def _sweep(last_radar_heading: float, radar_heading: float) -> float:
    """The radar's turn this turn, rad, wrapped into [-pi, pi] as ``RobotPeer.scan`` does."""
    sweep = radar_heading - last_radar_heading
    if sweep < -PI:
        return TWO_PI + sweep
    if sweep > PI:
        return sweep - TWO_PI
    return sweep


@jit
def scan_sweep(last_radar_heading: float, radar_heading: float) -> tuple[float, float]:
    """The Arc2D start angle and extent, degrees, as ``RobotPeer.scan`` sets them."""
    sweep = _sweep(last_radar_heading, radar_heading)
    start = normal_absolute_angle(last_radar_heading - HALF_PI)
    return 180.0 * start / PI, 180.0 * sweep / PI


@jit
def sector_rays(arc, sweep: float) -> tuple[float, float, float, float, float]:
    """The unit vectors ``u0, u1`` (heading convention, (sin h, cos h)) of the sector's start and end
    rays, read off the arc's own start and end points, and the sweep's sign (-1 if negative, else 1).

    No trigonometry: they differ from (sin, cos) of the start and end headings by about 2e-15, which
    moves a side test by about 5e-12 px, far below ``_MARGIN``.
    """
    sign = -1.0 if sweep < 0 else 1.0
    u0x, u0y = (arc.sx - arc.axc) / RADAR_SCAN_RADIUS, (arc.sy - arc.ayc) / RADAR_SCAN_RADIUS
    u1x, u1y = (arc.ex - arc.axc) / RADAR_SCAN_RADIUS, (arc.ey - arc.ayc) / RADAR_SCAN_RADIUS
    return u0x, u0y, u1x, u1y, sign


@jit
def sector_verdict(px: float, py: float, u0x: float, u0y: float, u1x: float, u1y: float, sign: float) -> int:
    """Whether the box centred at (px, py) (px, relative to the scanner) is certainly ``OUTSIDE`` or
    ``INSIDE`` the scan's pie sector, or ``UNDECIDED`` (the exact ``Arc2D`` test decides).

    ``u0, u1``: unit vectors of the sector's start and end rays (heading convention, (sin h, cos h));
    ``sign``: -1 for a negative sweep, else 1.
    """
    d2 = px * px + py * py
    if d2 > _REACH * _REACH:
        return OUTSIDE
    side0 = sign * (px * u0y - py * u0x)  # |p| sin(phi - h0): beyond the start ray when < 0
    side1 = sign * (u1x * py - u1y * px)  # |p| sin(h1 - phi): beyond the end ray when < 0
    if side0 < -_CLEAR or side1 < -_CLEAR:
        return OUTSIDE
    if side0 > _CLEAR and side1 > _CLEAR and d2 < _INNER * _INNER:
        return INSIDE
    return UNDECIDED


@jit
def scan_hits_box(arc, bx: float, by: float) -> bool:
    """The exact test of ``RobotPeer.scan``: the box (lower corner bx, by) touches the segment to the
    sector's start point or ``Arc2D.intersects`` it."""
    start_line = pie_start_line_touches(arc, bx, by)
    return start_line or pie_intersects_box(arc, bx, by, start_line)


@jit_inline
def scan(b: int, st, ev, i: int, last_radar_heading: float) -> None:
    """``RobotPeer.scan`` of robot ``i`` (after all robots moved): writes ``ev.scanned [b, i, :]``
    and the bearings (relative to i's body) and centre distances of the robots it sees.

    ``last_radar_heading``: i's radar heading at the start of the turn.
    """
    x, y = st.x[b, i], st.y[b, i]
    radar_heading = st.radar_heading[b, i]
    sweep = _sweep(last_radar_heading, radar_heading)
    start, extent = scan_sweep(last_radar_heading, radar_heading)
    arc = pie_arc(x, y, RADAR_SCAN_RADIUS, start, extent)
    u0x, u0y, u1x, u1y, sign = sector_rays(arc, sweep)
    heading = st.heading[b, i]
    for j in range(st.x.shape[1]):
        if j == i or not st.alive[b, j]:
            continue
        bx, by = st.box_x[b, j], st.box_y[b, j]
        px = bx + ROBOT_HALF_WIDTH - x  # the box's own centre (float32 corner), relative to the scanner
        py = by + ROBOT_HALF_WIDTH - y
        verdict = sector_verdict(px, py, u0x, u0y, u1x, u1y, sign)
        if verdict == OUTSIDE:
            continue
        if verdict == INSIDE or scan_hits_box(arc, bx, by):
            dx = st.x[b, j] - x
            dy = st.y[b, j] - y
            ev.scanned[b, i, j] = True
            ev.scan_bearing[b, i, j] = normal_relative_angle(fdlibm.atan2(dx, dy) - heading)
            ev.scan_distance[b, i, j] = fdlibm.hypot(dx, dy)
