"""A pymunk reference for the arena's geometry: the same turn, other answers to "what touches what".

``step(state, commands)`` here is ``paltorch.arena.step.step`` with a ``PymunkGeometry``: every
Robocode rule (order of the turn, damage, energy, velocities, who is at fault) is the shared torch
code; only the geometric predicates are answered by pymunk (Chipmunk 2D, float64), one
``pymunk.Space`` per battle, with Python loops over battles, robots and bullets. It is the readable
reference the differential tests (``tests/arena/test_differential.py``) hold the batched torch
geometry against, not a fast path.

Each battle's space holds four static wall slabs just outside the field and one kinematic body per
robot carrying a 36 x 36 ``Poly`` whose body sits on the robot's float32-rounded box corner (spec
§1.3; with the vertices at (0, 0)..(36, 36) the world corners are exact). The questions:

- bullet vs wall (``BulletPeer.checkWallCollision``): the bullet point's distance to a wall slab
  (``Poly.point_query``; negative inside) is at most 3 px;
- bullet vs robot (``BulletPeer.checkRobotCollision``): ``Poly.segment_query`` of the bullet's
  segment against the boxes the space's index returns, plus ``Poly.point_query`` of its end points
  (inclusive of the boundary and of a segment inside, as ``Rectangle2D.intersectsLine``; see
  ``BattleSpace.robots_on_segment`` for why the end points are needed); the lowest-index living
  non-owner is the victim;
- bullet vs bullet (``BulletPeer.intersect``): ``Segment.segment_query`` each way plus
  ``Segment.point_query`` of the four end points (Robocode's test includes the end points, a
  Chipmunk segment query does not); parallel directions never collide, as Robocode's division by
  their cross product (NaN) decides;
- robot vs wall (``RobotPeer.checkWallCollision``): ``Space.point_query`` of the robot's centre
  against the slabs, strictly closer than 18 px (the box is axis-aligned, so that is the box
  overlapping the wall; touching is no hit);
- robot vs robot (``RobotPeer.checkRobotCollision``): ``Space.shape_query`` of the robot's new box
  against the other boxes. Chipmunk's EPA depth is not exact (about 1e-14 px off for touching
  boxes, and 0 for two coincident boxes), so the strict test of ``Rectangle2D.intersects`` is read
  off the shapes' bounding boxes, which for axis-aligned boxes are the boxes themselves.
- radar: **kept in torch** (``rules.radar.scan``). A scan is ``Arc2D.intersects`` of a pie sector
  of radius 1200 (spec §9.2) with Java's own special cases; pymunk has no arc shape, and a polygon
  approximating the arc is not the same test, so the differential tests do not cover the radar.

Exactness: where a segment passes exactly through a box corner or along an edge at an oblique
angle, or a bullet's end point lies exactly on another bullet's oblique segment, the answer
depends on the rounding of two different algorithms (Cohen-Sutherland clipping in Java, plane
distances in Chipmunk). Such float64 ties (offsets below about 1e-12 px) can differ between the
backends; axis-aligned ties (integer positions, headings at multiples of 90 deg) are exact in both.
"""

from __future__ import annotations

import pymunk
import torch
from torch import Tensor

from paltorch.arena.commands import Commands
from paltorch.arena.constants import BULLET_RADIUS, ROBOT_HALF_WIDTH, ROBOT_WIDTH
from paltorch.arena.events import TurnEvents
from paltorch.arena.rules import radar
from paltorch.arena.state import ArenaState
from paltorch.arena.step import Geometry
from paltorch.arena.step import step as _shared_step

_WALL_THICKNESS = 1000.0  # px; thicker than any step a bullet (19.7) or a robot (8) takes past a wall
_WALLS = pymunk.ShapeFilter(categories=0b01, mask=0b01)
_ROBOTS = pymunk.ShapeFilter(categories=0b10, mask=0b10)
_BOX = [(0.0, 0.0), (ROBOT_WIDTH, 0.0), (ROBOT_WIDTH, ROBOT_WIDTH), (0.0, ROBOT_WIDTH)]


class BattleSpace:
    """One battle's ``pymunk.Space``: the field's four wall slabs and a box per robot.

    Args:
        width, height: field size, px.
        num_robots: N.
    """

    def __init__(self, width: float, height: float, num_robots: int) -> None:
        self.width, self.height = width, height
        self.space = pymunk.Space()
        w, h, t = width, height, _WALL_THICKNESS
        slabs = [  # left, right, bottom, top: the order of RobotPeer.checkWallCollision
            [(-t, -t), (0.0, -t), (0.0, h + t), (-t, h + t)],
            [(w, -t), (w + t, -t), (w + t, h + t), (w, h + t)],
            [(-t, -t), (w + t, -t), (w + t, 0.0), (-t, 0.0)],
            [(-t, h), (w + t, h), (w + t, h + t), (-t, h + t)],
        ]
        self.walls = []
        for i, vertices in enumerate(slabs):
            wall = pymunk.Poly(self.space.static_body, vertices)
            wall.filter, wall.wall = _WALLS, i
            self.walls.append(wall)
        self.space.add(*self.walls)
        self.bodies, self.boxes = [], []
        for i in range(num_robots):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            box = pymunk.Poly(body, _BOX)
            box.filter, box.robot = _ROBOTS, i
            self.space.add(body, box)
            self.bodies.append(body)
            self.boxes.append(box)
        self._probe_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self._probe = pymunk.Poly(self._probe_body, _BOX)
        self._probe.filter = _ROBOTS
        self.space.add(self._probe_body)  # the body only: the probe box is a query shape, not in the index

    def place_boxes(self, box_x: list[float], box_y: list[float]) -> None:
        """Moves each robot's box to its lower-left corner (box_x[i], box_y[i])."""
        for body, bx, by in zip(self.bodies, box_x, box_y, strict=True):
            if body.position != (bx, by):
                body.position = (bx, by)
                self.space.reindex_shapes_for_body(body)

    def wall_distances(self, px: float, py: float) -> list[float]:
        """Signed distance of a point to each wall slab (negative inside), left, right, bottom, top."""
        return [wall.point_query((px, py)).distance for wall in self.walls]

    def walls_within(self, px: float, py: float, distance: float) -> set[int]:
        """Walls strictly closer than ``distance`` to a point (``Space.point_query``)."""
        return {info.shape.wall for info in self.space.point_query((px, py), distance, _WALLS)}

    def robots_on_segment(self, x0: float, y0: float, x1: float, y1: float) -> list[int]:
        """Robots whose box the segment touches (boundary and inside included).

        Candidates come from the space's index (``bb_query`` of the segment's bounding box); each
        is hit if Chipmunk's segment query hits it or an end point lies in the closed box
        (``point_query`` distance <= 0). The end points are needed: on a segment along a box edge
        Chipmunk interpolates the crossing point as ``a (1 - t) + b t``, which can land 1 ulp
        outside the edge and miss (a bullet flying along x = 490 past a box whose left edge is 490).
        A bullet's segment (at most 19.7 px) is shorter than a box side, so a segment along an edge
        line that touches the edge has an end point on it.
        """
        a, b = (x0, y0), (x1, y1)
        bb = pymunk.BB(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
        hit = []
        for box in self.space.bb_query(bb, _ROBOTS):
            if (
                box.segment_query(a, b, 0.0) is not None
                or box.point_query(a).distance <= 0.0
                or box.point_query(b).distance <= 0.0
            ):
                hit.append(box.robot)
        return sorted(hit)

    def robots_overlapping(self, bx: float, by: float) -> list[int]:
        """Robots whose box strictly overlaps a box with lower-left corner (bx, by)."""
        self._probe_body.position = (bx, by)
        self._probe.cache_bb()
        probe = self._probe.bb
        out = []
        for info in self.space.shape_query(self._probe):
            other = info.shape.bb  # candidates include touching boxes: keep a positive overlap only
            if min(probe.right, other.right) > max(probe.left, other.left) and min(probe.top, other.top) > max(
                probe.bottom, other.bottom
            ):
                out.append(info.shape.robot)
        return sorted(out)


def bullet_segment(p0: tuple, p1: tuple, body: pymunk.Body) -> pymunk.Segment:
    """A zero-radius ``Segment`` shape from p0 to p1 (not added to a space; its BB is cached)."""
    seg = pymunk.Segment(body, p0, p1, 0.0)
    seg.cache_bb()
    return seg


def segments_collide(seg_a: pymunk.Segment, seg_b: pymunk.Segment) -> bool:
    """``BulletPeer.intersect`` of two bullet segments, with pymunk ``Segment`` queries.

    End points count (Robocode's parameters run over [0, 1] inclusive); parallel segments never
    collide (Robocode divides by the cross product of the directions).
    """
    a0, a1, b0, b1 = seg_a.a, seg_a.b, seg_b.a, seg_b.b
    if (a1.y - a0.y) * (b1.x - b0.x) == (a1.x - a0.x) * (b1.y - b0.y):
        return False
    if not seg_a.bb.intersects(seg_b.bb):  # broad phase: the BBs hold the segments, boundary included
        return False
    if seg_b.segment_query(a0, a1, 0.0) is not None or seg_a.segment_query(b0, b1, 0.0) is not None:
        return True
    ends = ((seg_b, a0), (seg_b, a1), (seg_a, b0), (seg_a, b1))
    return any(seg.point_query(p).distance <= 0.0 for seg, p in ends)


class PymunkGeometry:
    """The ``Geometry`` questions of ``paltorch.arena.step`` answered with one pymunk space per battle.

    The spaces are built on first use and rebuilt when B, N or a field size changes; every call
    moves the boxes to the positions it is given, so the object holds no state of the battle.
    Inputs and outputs are the torch functions' (any dtype and device; pymunk works in float64).

    Examples:
        >>> from paltorch.arena import Arena, ArenaConfig, Commands
        >>> arena = Arena(ArenaConfig(num_battles=2, backend="pymunk"))
        >>> state, events = arena.step(arena.reset(), Commands.idle(2, 10))
        >>> int(state.time[0])
        1
    """

    def __init__(self) -> None:
        self.spaces: list[BattleSpace] = []

    def as_geometry(self) -> Geometry:
        """The ``Geometry`` to pass to ``paltorch.arena.step.step``."""
        return Geometry(
            bullets_hit_walls=self.bullets_hit_walls,
            bullets_hit_robots=self.bullets_hit_robots,
            bullets_hit_bullets=self.bullets_hit_bullets,
            wall_contacts=self.wall_contacts,
            boxes_overlap=self.boxes_overlap,
            scan=radar.scan,
        )

    def _spaces(
        self, b: int, n: int | None = None, width: Tensor | None = None, height: Tensor | None = None
    ) -> list[BattleSpace]:
        """The B battles' spaces, rebuilt where the robot count N or the field size changed.

        ``n`` None keeps the current robot count (the bullet-only questions do not know N);
        ``width`` / ``height`` (``[B, 1]``) None keep the current fields (the robot-only ones).
        """
        old: list[BattleSpace | None] = list(self.spaces) if len(self.spaces) == b else [None] * b
        if n is None:
            n = len(old[0].boxes) if old and old[0] is not None else 0
        if width is not None:
            sizes = list(zip(width.reshape(-1).tolist(), height.reshape(-1).tolist(), strict=True))
        else:
            sizes = [(o.width, o.height) if o is not None else (800.0, 600.0) for o in old]
        self.spaces = [
            o if o is not None and len(o.boxes) == n and (o.width, o.height) == size else BattleSpace(*size, n)
            for o, size in zip(old, sizes, strict=True)
        ]
        return self.spaces

    def bullets_hit_walls(self, x: Tensor, y: Tensor, width: Tensor, height: Tensor, active: Tensor) -> Tensor:
        """``rules.bullets.bullets_hit_walls``: the bullet point is within 3 px of (or past) a wall."""
        b, k = x.shape
        spaces = self._spaces(b, None, width, height)
        xs, ys, act = x.tolist(), y.tolist(), active.tolist()
        out = [[False] * k for _ in range(b)]
        for i in range(b):
            for s in range(k):
                if act[i][s]:
                    out[i][s] = min(spaces[i].wall_distances(xs[i][s], ys[i][s])) <= BULLET_RADIUS
        return torch.tensor(out, dtype=torch.bool, device=x.device)

    def bullets_hit_robots(
        self,
        last_x: Tensor,
        last_y: Tensor,
        x: Tensor,
        y: Tensor,
        owner: Tensor,
        flying: Tensor,
        box_x: Tensor,
        box_y: Tensor,
        targets: Tensor,
    ) -> Tensor:
        """``rules.bullets.bullets_hit_robots``: victim ``[B, K]`` (lowest index touched, -1)."""
        b, k = x.shape
        spaces = self._spaces(b, box_x.shape[1])
        x0, y0, x1, y1 = last_x.tolist(), last_y.tolist(), x.tolist(), y.tolist()
        own, fly, alive = owner.tolist(), flying.tolist(), targets.tolist()
        bxs, bys = box_x.tolist(), box_y.tolist()
        out = [[-1] * k for _ in range(b)]
        for i in range(b):
            spaces[i].place_boxes(bxs[i], bys[i])
            for s in range(k):
                if not fly[i][s]:
                    continue
                hit = spaces[i].robots_on_segment(x0[i][s], y0[i][s], x1[i][s], y1[i][s])
                hit = [r for r in hit if alive[i][r] and r != own[i][s]]
                out[i][s] = hit[0] if hit else -1
        return torch.tensor(out, dtype=owner.dtype, device=owner.device)

    def bullets_hit_bullets(
        self, last_x: Tensor, last_y: Tensor, x: Tensor, y: Tensor, owner: Tensor, flying: Tensor
    ) -> Tensor:
        """``rules.bullets.bullets_hit_bullets``: partner slot ``[B, K]`` (lowest colliding slot, -1)."""
        b, k = x.shape
        spaces = self._spaces(b)
        x0, y0, x1, y1 = last_x.tolist(), last_y.tolist(), x.tolist(), y.tolist()
        own, fly = owner.tolist(), flying.tolist()
        out = [[-1] * k for _ in range(b)]
        for i in range(b):
            body = spaces[i].space.static_body
            slots = [s for s in range(k) if fly[i][s]]
            segs = {s: bullet_segment((x0[i][s], y0[i][s]), (x1[i][s], y1[i][s]), body) for s in slots}
            for n, s in enumerate(slots):
                for t in slots[n + 1 :]:
                    if own[i][s] != own[i][t] and segments_collide(segs[s], segs[t]):
                        out[i][s] = t if out[i][s] < 0 else min(out[i][s], t)
                        out[i][t] = s if out[i][t] < 0 else min(out[i][t], s)
        return torch.tensor(out, dtype=owner.dtype, device=owner.device)

    def wall_contacts(
        self, x: Tensor, y: Tensor, width: Tensor, height: Tensor
    ) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """``rules.collisions.wall_contacts``: left, right, bottom, top ``[B, N]`` bool."""
        b, n = x.shape
        spaces = self._spaces(b, n, width, height)
        xs, ys = x.tolist(), y.tolist()
        out = [[[False] * n for _ in range(b)] for _ in range(4)]
        for i in range(b):
            for r in range(n):
                for wall in spaces[i].walls_within(xs[i][r], ys[i][r], ROBOT_HALF_WIDTH):
                    out[wall][i][r] = True
        left, right, bottom, top = (torch.tensor(o, dtype=torch.bool, device=x.device) for o in out)
        return left, right, bottom, top

    def boxes_overlap(self, box_x: Tensor, box_y: Tensor, other_box_x: Tensor, other_box_y: Tensor) -> Tensor:
        """``rules.collisions.boxes_overlap``: ``[B, N, N]`` robot i's box strictly overlaps j's."""
        b, n = box_x.shape
        spaces = self._spaces(b, n)
        bxs, bys, oxs, oys = box_x.tolist(), box_y.tolist(), other_box_x.tolist(), other_box_y.tolist()
        out = torch.zeros(b, n, n, dtype=torch.bool)
        for i in range(b):
            spaces[i].place_boxes(oxs[i], oys[i])
            for r in range(n):
                for j in spaces[i].robots_overlapping(bxs[i][r], bys[i][r]):
                    out[i, r, j] = True
        return out.to(box_x.device)


def step(
    state: ArenaState, commands: Commands, validate: bool = True, geometry: PymunkGeometry | None = None
) -> tuple[ArenaState, TurnEvents]:
    """``paltorch.arena.step.step`` with pymunk geometry (a fresh ``PymunkGeometry`` if none is given)."""
    provider = geometry if geometry is not None else PymunkGeometry()
    return _shared_step(state, commands, validate, provider.as_geometry())
