"""Headless drawings of a battle: one frame as an RGB array, and frames as an animated GIF.

``draw_frame`` uses PIL only (no display, no matplotlib). The picture follows Robocode's frame:
x to the right, **y up** (image row 0 is the top wall, y = height), headings clockwise from north,
so a heading of 90 degrees points to the right of the picture. A frame shows

- each robot's axis-aligned 36 x 36 px box (``ROBOT_WIDTH``, the box the engine collides with),
  dark in its team colour, and inside it the hull turned to the body heading (team colour, the front
  half lighter), the gun (a long light-grey barrel, longer than the box) and the radar (a short
  yellow line with a dish at its end);
- an energy bar above each box (the share of the robot's starting energy, 100 / 200 for a leader
  / +20 for a droid) and, from 0.5 px per battlefield px up, its index and energy below it;
- dead robots as a grey outline;
- bullets as orange dots (bigger for more power) and, with ``events``, the turn's bullet hits as
  orange rings;
- with ``last_radar_heading``, the radar sweep of the turn as a translucent sector in the team
  colour (from the heading before the turn to the heading after it, radius 1200 px, as the engine
  scans, spec section 9), and with ``events`` a thin line from each scanner to each robot it saw;
- the round and turn (and an optional title) in the top-left corner.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from torch import Tensor

from paltorch.arena.constants import (
    DROID_ENERGY_BONUS,
    LEADER_ENERGY_BONUS,
    RADAR_SCAN_RADIUS,
    ROBOT_WIDTH,
    START_ENERGY,
)
from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState

RGB = tuple[int, int, int]

BACKGROUND: RGB = (28, 32, 36)
WALL: RGB = (120, 120, 120)
TEAM_COLOURS: tuple[RGB, ...] = (
    (60, 130, 240),  # team 0 (the PAL team): blue
    (230, 70, 55),  # team 1 (the opponent): red
    (70, 190, 90),
    (175, 95, 220),
    (40, 200, 200),
    (235, 120, 190),
)
GUN: RGB = (225, 225, 225)
RADAR: RGB = (250, 220, 50)
BULLET: RGB = (255, 150, 20)
DEAD: RGB = (95, 95, 95)
TEXT: RGB = (220, 220, 220)
ENERGY_BAR: RGB = (90, 210, 110)
ENERGY_BAR_LOW: RGB = (235, 170, 40)
ENERGY_BAR_BACK: RGB = (70, 70, 70)

HULL_LENGTH = 28.0  # px along the body heading; the hull fits inside the 36 px box at any heading
HULL_WIDTH = 22.0
GUN_LENGTH = 30.0  # px from the centre: the barrel sticks out of the box
RADAR_LENGTH = 13.0
RADAR_DISH = 10.0  # px across the dish at the radar's end
SCAN_ALPHA = 32  # 0..255 fill opacity of a radar sweep
SCAN_EDGE_ALPHA = 70  # its two edges


def team_colour(team_index: int) -> RGB:
    """The colour of the ``team_index``-th team of a battle (0 = the first team that appears)."""
    return TEAM_COLOURS[team_index % len(TEAM_COLOURS)]


def _mix(a: RGB, b: RGB, t: float) -> RGB:
    return tuple(int(round(x + (y - x) * t)) for x, y in zip(a, b, strict=True))  # type: ignore[return-value]


def _direction(heading: float) -> tuple[float, float]:
    """Image-space unit vector of a Robocode heading (0 = north = up, clockwise; image y points down)."""
    return math.sin(heading), -math.cos(heading)


def _font(px: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=px)
    except (TypeError, OSError, ImportError):  # Pillow < 10.1 or without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _battle(t: Tensor, battle: int) -> np.ndarray:
    return t[battle].detach().cpu().double().numpy() if t.is_floating_point() else t[battle].detach().cpu().numpy()


def draw_frame(
    state: ArenaState,
    battle: int = 0,
    events: TurnEvents | None = None,
    size: int | None = None,
    last_radar_heading: Tensor | None = None,
    title: str | None = None,
    labels: bool | None = None,
) -> np.ndarray:
    """Draws battle ``battle`` of ``state`` as an RGB picture (see the module docstring for what it shows).

    Args:
        state: the arena after a turn (any device and float dtype; B battles).
        battle: which of the B battles to draw.
        events: the turn's events (``env.last_events``); adds bullet hits and scan lines.
        size: picture width in pixels (the height follows the field's aspect ratio); None = one
            pixel per battlefield px.
        last_radar_heading: ``[B, N]`` radar headings before the turn (the previous state's
            ``radar_heading``); adds each robot's radar sweep of the turn.
        title: text after the round and turn in the corner (e.g. the case name).
        labels: draw index and energy under each robot; None = only when big enough to read.

    Returns:
        ``uint8 [H, W, 3]``.
    """
    field_w, field_h = float(state.width[battle]), float(state.height[battle])
    scale = 1.0 if size is None else float(size) / field_w
    img_w, img_h = max(1, int(round(field_w * scale))), max(1, int(round(field_h * scale)))
    if labels is None:
        labels = scale >= 0.5

    def to_px(x: float, y: float) -> tuple[float, float]:
        return x * scale, (field_h - y) * scale

    def width(px: float) -> int:
        return max(1, int(round(px * scale)))

    x, y = _battle(state.x, battle), _battle(state.y, battle)
    heading, gun, radar = (_battle(t, battle) for t in (state.heading, state.gun_heading, state.radar_heading))
    energy, alive, present = _battle(state.energy, battle), _battle(state.alive, battle), _battle(state.present, battle)
    team, leader, droid = (_battle(t, battle) for t in (state.team, state.is_leader, state.is_droid))
    teams = list(dict.fromkeys(team[present].tolist()))  # team ids in order of appearance
    colour = [team_colour(teams.index(t)) if p else DEAD for t, p in zip(team.tolist(), present, strict=True)]
    n = x.shape[0]

    image = Image.new("RGB", (img_w, img_h), BACKGROUND)
    # --- translucent layer: radar sweeps and scan lines, under the robots -------------------------
    overlay = Image.new("RGBA", (img_w, img_h), (0, 0, 0, 0))
    over = ImageDraw.Draw(overlay)
    if last_radar_heading is not None:
        last = _battle(last_radar_heading, battle)
        r = RADAR_SCAN_RADIUS * scale
        for i in range(n):
            if not (alive[i] and not droid[i]):
                continue
            cx, cy = to_px(x[i], y[i])
            # Robocode's scan arc starts at the last radar heading and extends by the (normalised)
            # turn of this turn; PIL angles are degrees clockwise from the image's +x axis.
            turn = math.remainder(radar[i] - last[i], 2 * math.pi)
            start = math.degrees(last[i] + min(turn, 0.0)) - 90.0
            end = math.degrees(last[i] + max(turn, 0.0)) - 90.0
            box = (cx - r, cy - r, cx + r, cy + r)
            if end - start > 1e-6:
                over.pieslice(box, start, end, fill=(*colour[i], SCAN_ALPHA), outline=(*colour[i], SCAN_EDGE_ALPHA))
            else:
                dx, dy = _direction(radar[i])
                over.line((cx, cy, cx + dx * r, cy + dy * r), fill=(*colour[i], SCAN_EDGE_ALPHA), width=1)
    if events is not None:
        scanned = _battle(events.scanned, battle)  # [N, N]
        for i, j in zip(*np.nonzero(scanned), strict=True):
            a, b = to_px(x[i], y[i]), to_px(x[j], y[j])
            over.line((*a, *b), fill=(*colour[i], 150), width=width(1.5))
    image = Image.alpha_composite(image.convert("RGBA"), overlay).convert("RGB")
    draw = ImageDraw.Draw(image)
    draw.rectangle((0, 0, img_w - 1, img_h - 1), outline=WALL, width=1)

    # --- robots -----------------------------------------------------------------------------------
    half = ROBOT_WIDTH / 2 * scale
    font = _font(max(8, int(round(13 * scale)))) if labels else None
    for i in range(n):
        if not present[i]:
            continue
        cx, cy = to_px(x[i], y[i])
        box = (cx - half, cy - half, cx + half, cy + half)
        if not alive[i]:
            draw.rectangle(box, outline=DEAD, width=width(2))
            continue
        c = colour[i]
        draw.rectangle(box, fill=_mix(BACKGROUND, c, 0.35), outline=c, width=width(2))
        # energy bar above the box (under the gun): the share of the robot's starting energy
        full = START_ENERGY + LEADER_ENERGY_BONUS * bool(leader[i]) + DROID_ENERGY_BONUS * bool(droid[i])
        share = min(max(energy[i] / full, 0.0), 1.0)
        top = cy - half - width(9)
        bar = (cx - half, top, cx + half, top + width(5))
        draw.rectangle(bar, fill=ENERGY_BAR_BACK)
        if share > 0:
            fill = ENERGY_BAR if share > 0.3 else ENERGY_BAR_LOW
            draw.rectangle((bar[0], bar[1], bar[0] + (bar[2] - bar[0]) * share, bar[3]), fill=fill)
        # hull: a rectangle turned to the body heading, its front half lighter
        fx, fy = _direction(heading[i])  # forward
        sx, sy = -fy, fx  # to the robot's right in the picture
        hl, hw = HULL_LENGTH / 2 * scale, HULL_WIDTH / 2 * scale
        back = [(cx - fx * hl + sx * s * hw, cy - fy * hl + sy * s * hw) for s in (-1, 1)]
        mid = [(cx + sx * s * hw, cy + sy * s * hw) for s in (-1, 1)]
        front = [(cx + fx * hl + sx * s * hw, cy + fy * hl + sy * s * hw) for s in (-1, 1)]
        draw.polygon([back[0], back[1], mid[1], mid[0]], fill=c)
        draw.polygon([mid[0], mid[1], front[1], front[0]], fill=_mix(c, (255, 255, 255), 0.55))
        # gun and radar from the centre
        gx, gy = _direction(gun[i])
        draw.line((cx, cy, cx + gx * GUN_LENGTH * scale, cy + gy * GUN_LENGTH * scale), fill=GUN, width=width(4))
        if not droid[i]:
            rx, ry = _direction(radar[i])
            ex, ey = cx + rx * RADAR_LENGTH * scale, cy + ry * RADAR_LENGTH * scale
            draw.line((cx, cy, ex, ey), fill=RADAR, width=width(2))
            d = RADAR_DISH / 2 * scale
            draw.line((ex - ry * d, ey + rx * d, ex + ry * d, ey - rx * d), fill=RADAR, width=width(3))
        if font is not None:
            text = f"{i}{'*' if leader[i] else ''} {energy[i]:.1f}"
            half_text = draw.textlength(text, font=font) / 2
            tx = min(max(cx, half_text + 1), img_w - half_text - 1)  # keep labels at the walls readable
            # left-aligned at a computed x: bitmap fonts (Pillow without FreeType) support no anchors
            draw.text((tx - half_text, cy + half + width(2)), text, fill=TEXT, font=font)

    # --- bullets and hits -------------------------------------------------------------------------
    active = _battle(state.bullet_active, battle)
    bx, by, power = (_battle(t, battle) for t in (state.bullet_x, state.bullet_y, state.bullet_power))
    for k in np.nonzero(active)[0]:
        px, py = to_px(bx[k], by[k])
        r = max(1.5, (2.0 + power[k]) * scale)
        draw.ellipse((px - r, py - r, px + r, py + r), fill=BULLET)
    if events is not None:
        victim = _battle(events.bullet_victim, battle)
        hx, hy = _battle(events.bullet_hit_x, battle), _battle(events.bullet_hit_y, battle)
        for k in np.nonzero(victim >= 0)[0]:
            px, py = to_px(hx[k], hy[k])
            r = max(2.0, 9.0 * scale)
            draw.ellipse((px - r, py - r, px + r, py + r), outline=BULLET, width=width(2))

    # --- corner text ------------------------------------------------------------------------------
    corner = f"round {int(state.round[battle])}  turn {int(state.time[battle])}"
    if title:
        corner += f"  {title}"
    draw.text((width(6), width(5)), corner, fill=TEXT, font=_font(max(8, int(round(14 * scale)))))
    return np.asarray(image, dtype=np.uint8)


# ------------------------------------------------------------------------------------- animations
def _images(frames: Sequence[np.ndarray]) -> list[Image.Image]:
    if len(frames) == 0:
        raise ValueError("frames must hold at least one frame")
    return [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]


def gif_bytes(frames: Sequence[np.ndarray], fps: float = 25.0) -> bytes:
    """Encodes ``frames`` (``uint8 [H, W, 3]`` each) as an animated GIF that loops forever.

    GIF delays are whole hundredths of a second, so the real rate is ``100 / round(100 / fps)``.
    """
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    images = _images(frames)
    buffer = io.BytesIO()
    duration = max(10, int(round(100.0 / fps)) * 10)  # ms, a multiple of 10
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=duration, loop=0)
    return buffer.getvalue()


def frames_to_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float = 25.0) -> Path:
    """Writes ``frames`` to ``path`` as an animated GIF (PIL); returns the path."""
    path = Path(path)
    path.write_bytes(gif_bytes(frames, fps))
    return path


def mp4_available() -> bool:
    """Whether ``frames_to_mp4`` can run (it needs the optional package imageio-ffmpeg)."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def frames_to_mp4(frames: Sequence[np.ndarray], path: str | Path, fps: float = 25.0) -> Path:
    """Writes ``frames`` to ``path`` as an H.264 MP4 with imageio-ffmpeg (optional; raises without it).

    Odd widths or heights are padded by one background pixel, as yuv420p needs even sizes.
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        raise RuntimeError("MP4 output needs the package imageio-ffmpeg (pip install imageio-ffmpeg)") from None
    path = Path(path)
    first = np.asarray(frames[0])
    h, w = first.shape[:2]
    hh, ww = h + h % 2, w + w % 2
    writer = imageio_ffmpeg.write_frames(str(path), (ww, hh), fps=fps, macro_block_size=1, pix_fmt_out="yuv420p")
    writer.send(None)
    for f in frames:
        padded = np.empty((hh, ww, 3), dtype=np.uint8)
        padded[:] = BACKGROUND
        padded[:h, :w] = np.asarray(f, dtype=np.uint8)
        writer.send(np.ascontiguousarray(padded))
    writer.close()
    return path
