"""Radar scans (RobotPeer.scan / intersects; spec §9).

A scan is the pie sector of radius 1200 from the radar heading at the start of the turn to the
one after it, centred on the scanner's position after moving, tested against the other robots'
float32 boxes with ``Arc2D.intersects`` plus the segment to the sector's start point (so a radar
that did not turn still sees robots on its line). All robots move first, then all scan.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.angles import normal_absolute_angle, normal_relative_angle
from paltorch.arena.constants import HALF_PI, PI, RADAR_SCAN_RADIUS, TWO_PI
from paltorch.arena.geometry import PieArc, intersects_line


def scan_sweep(last_radar_heading: Tensor, radar_heading: Tensor) -> tuple[Tensor, Tensor]:
    """The Arc2D start angle and extent, degrees, as ``RobotPeer.scan`` sets them.

    Robocode's angles are clockwise with y up; Arc2D's counter-clockwise with y down, so the start
    is shifted by -90 deg and the same numbers describe the same sector.
    """
    sweep = radar_heading - last_radar_heading  # [...] rad
    sweep = torch.where(sweep < -PI, TWO_PI + sweep, torch.where(sweep > PI, sweep - TWO_PI, sweep))
    start = normal_absolute_angle(last_radar_heading - HALF_PI)
    return 180.0 * start / PI, 180.0 * sweep / PI


def scan(
    x: Tensor,
    y: Tensor,
    heading: Tensor,
    last_radar_heading: Tensor,
    radar_heading: Tensor,
    box_x: Tensor,
    box_y: Tensor,
    scanning: Tensor,
    targets: Tensor,
) -> tuple[Tensor, Tensor, Tensor]:
    """Which robots each scanner sees this turn (ScannedRobotEvent), with bearing and distance.

    Args:
        x, y, heading: ``[B, N]`` after all robots moved.
        last_radar_heading, radar_heading: ``[B, N]`` radar before and after the turn.
        box_x, box_y: ``[B, N]`` the targets' boxes.
        scanning: ``[B, N]`` robots that scan (living, moved or turned or asked, not Droids).
        targets: ``[B, N]`` robots that can be seen (living).

    Returns:
        scanned ``[B, N, N]`` (scanner, target), bearing ``[B, N, N]`` relative to the scanner's
        body, distance ``[B, N, N]`` between centres (both 0 where not scanned).
    """
    n = x.shape[-1]
    start, extent = scan_sweep(last_radar_heading, radar_heading)
    arc = PieArc(x, y, RADAR_SCAN_RADIUS, start, extent).expand(lambda t: t[..., :, None])  # [B, N, 1]
    bx, by = box_x[..., None, :], box_y[..., None, :]  # [B, 1, N]
    seen = intersects_line(bx, by, arc.axc, arc.ayc, arc.sx, arc.sy) | arc.intersects_box(bx, by)
    eye = torch.eye(n, dtype=torch.bool, device=x.device)
    seen = seen & ~eye & scanning[..., :, None] & targets[..., None, :]  # [B, N, N]
    dx = x[..., None, :] - x[..., :, None]
    dy = y[..., None, :] - y[..., :, None]
    bearing = normal_relative_angle(torch.atan2(dx, dy) - heading[..., :, None])
    distance = torch.hypot(dx, dy)
    return seen, torch.where(seen, bearing, 0.0), torch.where(seen, distance, 0.0)
