"""Radar scans (RobotPeer.scan / intersects; spec §9).

A scan is the pie sector of radius 1200 from the radar heading at the start of the turn to the
one after it, centred on the scanner's position after moving, tested against the other robots'
float32 boxes with ``Arc2D.intersects`` plus the segment to the sector's start point (so a radar
that did not turn still sees robots on its line). All robots move first, then all scan.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from paltorch.arena import flat, mathfn
from paltorch.arena.angles import normal_absolute_angle, normal_relative_angle
from paltorch.arena.constants import HALF_PI, PI, RADAR_SCAN_RADIUS, TWO_PI
from paltorch.arena.geometry import PieArc


def scan_sweep(last_radar_heading: Tensor, radar_heading: Tensor) -> tuple[Tensor, Tensor]:
    """The Arc2D start angle and extent, degrees, as ``RobotPeer.scan`` sets them.

    Robocode's angles are clockwise with y up; Arc2D's counter-clockwise with y down, so the start
    is shifted by -90 deg and the same numbers describe the same sector.
    """
    sweep = radar_heading - last_radar_heading  # [...] rad
    sweep = torch.where(sweep < -PI, TWO_PI + sweep, torch.where(sweep > PI, sweep - TWO_PI, sweep))
    start = normal_absolute_angle(last_radar_heading - HALF_PI)
    return 180.0 * start / PI, 180.0 * sweep / PI


# Half the diagonal of a robot box, px: no point of the box is farther from its centre.
_BOX_HALF_DIAGONAL = 18.0 * math.sqrt(2.0)
# Margin of the broad phase, rad and px: far above any rounding, far below a robot's size.
_BROAD_MARGIN = 1e-6


def _in_sweep(rel: Tensor, sweep: Tensor, half_width: Tensor) -> Tensor:
    """Is a target at relative angle ``rel`` (rad, wrapped) within ``half_width`` of the sweep?"""
    rel = torch.where(sweep < 0, -rel, rel)
    ext = sweep.abs()
    out = torch.zeros_like(rel, dtype=torch.bool)
    for shift in (-TWO_PI, 0.0, TWO_PI):
        r = rel + shift
        out = out | ((r >= -half_width) & (r <= ext + half_width))
    return out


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

    A broad phase keeps the (scanner, target) pairs whose box can reach the swept sector (by
    centre distance and angle, with a margin); only those go through the exact Arc2D test.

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
    eye = torch.eye(n, dtype=torch.bool, device=x.device)
    dx = x[..., None, :] - x[..., :, None]  # [B, N, N] scanner i -> target j
    dy = y[..., None, :] - y[..., :, None]
    dist2 = dx * dx + dy * dy
    sweep = radar_heading - last_radar_heading
    sweep = torch.where(sweep < -PI, TWO_PI + sweep, torch.where(sweep > PI, sweep - TWO_PI, sweep))  # [B, N]
    pair = scanning[..., :, None] & targets[..., None, :] & ~eye
    reach = RADAR_SCAN_RADIUS + _BOX_HALF_DIAGONAL + 1.0
    pair = pair & (dist2 <= reach * reach)
    p = flat.nonzero(pair)  # [P] pairs in range, flat into [B, N, N]
    scanner = flat.rows(p, n)  # [P] flat into [B, N]
    target = flat.rows(p, n * n) * n + p % n  # [P] flat into [B, N]
    dist = torch.sqrt(flat.take(dist2, p))
    rel = normal_relative_angle(
        mathfn.atan2(flat.take(dx, p), flat.take(dy, p)) - flat.take(last_radar_heading, scanner)
    )
    ratio = torch.clamp(_BOX_HALF_DIAGONAL / torch.clamp(dist, min=1e-9), max=1.0)
    half_width = torch.where(dist <= _BOX_HALF_DIAGONAL + 1.0, PI, torch.asin(ratio) + _BROAD_MARGIN)
    keep = _in_sweep(rel, flat.take(sweep, scanner), half_width)
    p, scanner, target = p[keep], scanner[keep], target[keep]
    start, extent = scan_sweep(flat.take(last_radar_heading, scanner), flat.take(radar_heading, scanner))
    arc = PieArc(flat.take(x, scanner), flat.take(y, scanner), RADAR_SCAN_RADIUS, start, extent)
    bx, by = flat.take(box_x, target), flat.take(box_y, target)
    start_line = arc.start_line_touches(bx, by)  # RobotPeer.intersects tests it before Arc2D.intersects
    seen = start_line | arc.intersects_box(bx, by, start_line)
    p, scanner = p[seen], scanner[seen]
    pdx, pdy = flat.take(dx, p), flat.take(dy, p)
    scanned = flat.put(torch.zeros_like(pair), p, torch.ones_like(p, dtype=torch.bool))
    bearing = flat.put(
        torch.zeros_like(dx), p, normal_relative_angle(mathfn.atan2(pdx, pdy) - flat.take(heading, scanner))
    )
    distance = flat.put(torch.zeros_like(dx), p, mathfn.hypot(pdx, pdy))
    return scanned, bearing, distance
