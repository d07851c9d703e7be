"""``paltorch.render``: hand-placed robots and bullets land on the right pixels (y up, headings
clockwise from north), the GIF has its frames, and ``CaseWriter.log_clip`` writes a real image tag.

The scene (one battle on the default 800 x 600 field, image row = 600 - y)::

    y=450  .                       R1 (600, 450) team 1, body east, gun north
    y=500  .        * bullet (400, 500)
    y=150  B0 (200, 150) team 0, body north, gun east, radar west, swept 0 -> 45 deg
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
import torch
from PIL import Image
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from paltorch.arena import Arena, ArenaConfig
from paltorch.metrics.tensorboard import CaseWriter
from paltorch.render import (
    BACKGROUND,
    BULLET,
    DEAD,
    GUN,
    RADAR,
    _mix,
    draw_frame,
    frames_to_gif,
    gif_bytes,
    team_colour,
)

H = 600  # field height: image row of world y is H - y at one pixel per px


def deg(d: float) -> float:
    return math.radians(d)


def scene(x0: float = 200.0):
    arena = Arena(ArenaConfig(num_battles=1, teams=[0, 1]))
    positions = torch.tensor([[[x0, 150.0, 0.0], [600.0, 450.0, deg(90)]]], dtype=torch.float64)
    s = arena.reset(positions=positions)
    active = torch.zeros_like(s.bullet_active)
    active[0, 0] = True
    bx, by, power = s.bullet_x.clone(), s.bullet_y.clone(), s.bullet_power.clone()
    bx[0, 0], by[0, 0], power[0, 0] = 400.0, 500.0, 3.0
    gun = torch.tensor([[deg(90), deg(0)]], dtype=torch.float64)
    radar = torch.tensor([[deg(270), deg(0)]], dtype=torch.float64)
    s = s.replace(gun_heading=gun, radar_heading=radar, bullet_active=active, bullet_x=bx, bullet_y=by,
                  bullet_power=power)  # fmt: skip
    return s


def px(frame: np.ndarray, x: float, y: float) -> tuple[int, int, int]:
    """The pixel at world (x, y), at one pixel per px."""
    return tuple(int(v) for v in frame[int(round(H - y)), int(round(x))])


def test_frame_shape_and_size():
    s = scene()
    frame = draw_frame(s)
    assert frame.shape == (600, 800, 3) and frame.dtype == np.uint8
    assert draw_frame(s, size=400).shape == (300, 400, 3)


def test_team_colours_at_the_robots_and_y_points_up():
    frame = draw_frame(scene())
    blue, red = team_colour(0), team_colour(1)
    assert blue != red
    # the back half of each hull is the plain team colour: robot 0 faces north, robot 1 east
    assert px(frame, 200, 150 - 8) == blue
    assert px(frame, 600 - 8, 450) == red
    # y up: robot 0 (y = 150) is in the lower half of the picture; its mirror image row is empty
    row = H - (150 - 8)
    assert row > H / 2 and frame[row, 200].tolist() == list(blue)
    assert px(frame, 200, H - 150) == BACKGROUND
    # the 36 px box around each robot is drawn in the team colour (outline) and nowhere near the other
    box = frame[H - 150 - 18 : H - 150 + 19, 200 - 18 : 200 + 19]
    assert (box == blue).all(-1).sum() > 150 and not (box == red).all(-1).any()


def test_headings_point_clockwise_from_north():
    frame = draw_frame(scene())
    c0, c1 = team_colour(0), team_colour(1)
    # robot 0: gun east (90 deg) sticks out of the box to the right, not to the left
    assert px(frame, 200 + 25, 150) == GUN and px(frame, 200 - 25, 150) != GUN
    # robot 0: radar west (270 deg)
    assert px(frame, 200 - 9, 150) == RADAR and px(frame, 200 + 9, 150) != RADAR
    # robot 0 faces north: the lighter front half is above the centre (larger y)
    front0 = _mix(c0, (255, 255, 255), 0.55)
    assert px(frame, 200 + 6, 150 + 8) == front0 and px(frame, 200 + 6, 150 - 8) == c0
    # robot 1 faces east (front to the right) and its gun points north (up in the picture)
    front1 = _mix(c1, (255, 255, 255), 0.55)
    assert px(frame, 600 + 8, 450 + 6) == front1 and px(frame, 600 - 8, 450 + 6) == c1
    assert px(frame, 600, 450 + 25) == GUN and px(frame, 600, 450 - 25) != GUN


def test_bullets_and_dead_robots():
    s = scene()
    frame = draw_frame(s)
    assert px(frame, 400, 500) == BULLET
    assert px(frame, 400, 100) != BULLET  # not at the mirrored y
    dead = s.replace(alive=torch.tensor([[True, False]]))
    frame = draw_frame(dead)
    assert px(frame, 600 - 8, 450) == BACKGROUND  # no hull
    assert px(frame, 600 - 18, 450) == DEAD  # grey outline of the box
    assert not (frame == team_colour(1)).all(-1).any()


def test_radar_sweep_covers_the_turn():
    s = scene()
    last = s.radar_heading.clone()
    last[0, 0] = deg(0)
    s = s.replace(radar_heading=torch.tensor([[deg(45), deg(0)]], dtype=torch.float64))
    frame = draw_frame(s, last_radar_heading=last)
    r = 150.0
    inside = px(frame, 200 + r * math.sin(deg(22)), 150 + r * math.cos(deg(22)))  # between 0 and 45 deg
    outside = px(frame, 200 + r * math.sin(deg(-22)), 150 + r * math.cos(deg(-22)))
    assert inside != BACKGROUND and inside[2] > inside[0]  # tinted blue (team 0)
    assert outside == BACKGROUND
    # without the previous heading no sweep is drawn
    assert px(draw_frame(s), 200 + r * math.sin(deg(22)), 150 + r * math.cos(deg(22))) == BACKGROUND


def test_gif_has_every_frame(tmp_path):
    frames = [draw_frame(scene(x0=200.0 + 10 * i), size=200) for i in range(5)]
    path = frames_to_gif(frames, tmp_path / "clip.gif", fps=10)
    gif = Image.open(path)
    assert gif.format == "GIF" and gif.n_frames == 5 and gif.size == (200, 150)
    assert gif.info["duration"] == 100 and gif.info.get("loop") == 0
    with pytest.raises(ValueError, match="at least one frame"):
        gif_bytes([])


def test_log_clip_writes_an_image_tag(tmp_path):
    frames = [draw_frame(scene(x0=200.0 + 10 * i), size=160) for i in range(4)]
    w = CaseWriter(tmp_path, 2)
    w.log_clip(frames, 7, fps=5)
    w.close()
    acc = EventAccumulator(str(tmp_path), size_guidance={"images": 0})
    acc.Reload()
    assert "battle/replay" in acc.Tags()["images"]
    (event,) = acc.Images("battle/replay")
    assert (event.step, event.width, event.height) == (7, 160, 120)
    gif = Image.open(io.BytesIO(event.encoded_image_string))
    assert gif.format == "GIF" and gif.n_frames == 4
