"""Renderings in the style of the paper's Fig. 2: a green field, the blue robot with its flat
front, the yellow goalie, the orange ball and both goals. Frames, strobe images and GIFs.

A ``Scene`` is what one frame shows (poses only), so an episode can be recorded cheaply and
drawn afterwards in a view zoomed on where it happened.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from benchmark.core.atomic import write_atomic
from benchmark.sim.field import robot_vertices
from benchmark.sim.params import SimParams
from benchmark.sim.world import World

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class RenderParams:
    pixels_per_m: float = 60.0  # the whole field: 756 x 576 px
    zoom_max_width_px: int = 720  # a zoomed view is at most this wide ...
    zoom_max_pixels_per_m: float = 240.0  # ... and at most this magnified
    zoom_min_width_px: int = 480  # room for the title
    zoom_margin_m: float = 0.4  # around everything that moved
    title_px: int = 22
    field_rgb: tuple[int, int, int] = (34, 139, 34)
    line_rgb: tuple[int, int, int] = (255, 255, 255)
    wall_rgb: tuple[int, int, int] = (40, 40, 40)
    robot_rgb: tuple[int, int, int] = (30, 80, 230)
    goalie_rgb: tuple[int, int, int] = (240, 210, 20)
    ball_rgb: tuple[int, int, int] = (255, 140, 0)
    trail_rgb: tuple[int, int, int] = (255, 200, 120)
    line_width_px: int = 2
    last_frame_pause_ms: int = 1500


@dataclass(frozen=True)
class Scene:
    robot: Pose
    ball: tuple[float, float]
    goalie: Pose | None


@dataclass(frozen=True)
class View:
    """The rectangle of the world shown, in m, and its scale."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    pixels_per_m: float

    def size_px(self) -> tuple[int, int]:
        s = self.pixels_per_m
        return round((self.x_max - self.x_min) * s), round((self.y_max - self.y_min) * s)

    def px(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x_min) * self.pixels_per_m, (self.y_max - y) * self.pixels_per_m


def scene_of(world: World) -> Scene:
    goalie = None
    if world.goalie is not None:
        goalie = (world.goalie.position.x, world.goalie.position.y, world.goalie.angle)
    return Scene(world.robot_pose(), world.ball_position(), goalie)


def field_view(sim: SimParams, params: RenderParams = RenderParams()) -> View:
    f = sim.field
    hx, hy = f.half_length_m + f.runoff_m, f.half_width_m + f.runoff_m
    return View(-hx, hx, -hy, hy, params.pixels_per_m)


def zoomed_view(
    scenes: Sequence[Scene], sim: SimParams, params: RenderParams = RenderParams(), goal=False
) -> View:
    """The smallest view around every robot and ball position (and the goal, if asked)."""
    xs = [c for s in scenes for c in (s.robot[0], s.ball[0])]
    ys = [c for s in scenes for c in (s.robot[1], s.ball[1])]
    if goal:
        f = sim.field
        xs += [f.half_length_m + f.goal_depth_m]
        ys += [f.goal_half_width_m, -f.goal_half_width_m]
    full = field_view(sim, params)
    m = params.zoom_margin_m
    x0, x1 = max(full.x_min, min(xs) - m), min(full.x_max, max(xs) + m)
    y0, y1 = max(full.y_min, min(ys) - m), min(full.y_max, max(ys) + m)
    scale = min(params.zoom_max_pixels_per_m, params.zoom_max_width_px / (x1 - x0))
    missing_m = params.zoom_min_width_px / scale - (x1 - x0)
    if missing_m > 0:  # widen about the centre, within the walls
        x0 = max(full.x_min, x0 - missing_m / 2)
        x1 = min(full.x_max, x0 + params.zoom_min_width_px / scale)
    return View(x0, x1, y0, y1, scale)


def _font(size: int):
    return ImageFont.load_default(size=size)


def draw_scenes(
    sim: SimParams,
    scene: Scene,
    view: View,
    params: RenderParams = RenderParams(),
    title: str | None = None,
    ghosts: Sequence[Scene] = (),
    trail: Sequence[tuple[float, float]] = (),
    ghost_rgbs: Sequence[tuple[int, int, int]] | None = None,
    legend: Sequence[tuple[str, tuple[int, int, int]]] = (),
) -> np.ndarray:
    """An RGB image (H, W, 3, uint8) of one scene, +x to the right, +y up.

    ``ghosts`` are earlier robot poses drawn as outlines (a strobe), each in its colour of
    ``ghost_rgbs`` if given (a play's stage), ``trail`` the ball's path; ``legend`` names
    colours in the bottom-left corner.

    One function on purpose: the layers are painted in the order they stack (field, goals,
    trail, ghosts, robots, ball, title, legend), and read in that order."""
    f, s = sim.field, view.pixels_per_m
    width, height = view.size_px()
    top = params.title_px if title else 0
    img = Image.new("RGB", (width, height + top), params.field_rgb)
    d = ImageDraw.Draw(img)

    def px(x: float, y: float) -> tuple[float, float]:
        u, v = view.px(x, y)
        return u, v + top

    hx, hy, lw = f.half_length_m, f.half_width_m, params.line_width_px
    wall_x, wall_y = hx + f.runoff_m, hy + f.runoff_m
    d.rectangle([px(-wall_x, wall_y), px(wall_x, -wall_y)], outline=params.wall_rgb, width=3)
    d.rectangle([px(-hx, hy), px(hx, -hy)], outline=params.line_rgb, width=lw)
    d.line([px(0, hy), px(0, -hy)], fill=params.line_rgb, width=lw)
    cx, cy = px(0, 0)
    r = 0.5 * s
    d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=params.line_rgb, width=lw)
    for side in (1.0, -1.0):
        dx = side * (hx - f.defense_length_m)
        d.rectangle(
            [
                px(min(side * hx, dx), f.defense_width_m / 2),
                px(max(side * hx, dx), -f.defense_width_m / 2),
            ],
            outline=params.line_rgb,
            width=lw,
        )
        gy, depth = f.goal_half_width_m, side * (hx + f.goal_depth_m)
        d.line(
            [px(side * hx, gy), px(depth, gy), px(depth, -gy), px(side * hx, -gy)],
            fill=params.wall_rgb,
            width=max(1, round(f.goal_wall_m * s)),
        )

    rp = sim.robot
    shape = robot_vertices(rp.radius_m, rp.front_m, rp.arc_vertices)

    def robot(pose: Pose, rgb, filled: bool = True) -> None:
        x, y, heading = pose
        c, sn = math.cos(heading), math.sin(heading)
        points = [px(x + c * vx - sn * vy, y + sn * vx + c * vy) for vx, vy in shape]
        if filled:
            d.polygon(points, fill=rgb, outline=(0, 0, 0))
        else:
            d.polygon(points, outline=rgb)

    for i, ghost in enumerate(ghosts):
        robot(ghost.robot, params.robot_rgb if ghost_rgbs is None else ghost_rgbs[i], False)
    if len(trail) > 1:
        d.line([px(*p) for p in trail], fill=params.trail_rgb, width=max(1, round(0.01 * s)))
    if scene.goalie is not None:
        robot(scene.goalie, params.goalie_rgb)
    robot(scene.robot, params.robot_rgb)
    bx, by = px(*scene.ball)
    br = max(2.0, sim.ball.radius_m * s)
    d.ellipse([bx - br, by - br, bx + br, by + br], fill=params.ball_rgb, outline=(0, 0, 0))
    size = params.title_px - 8
    for i, (label, rgb) in enumerate(legend):
        y = height + top - (len(legend) - i) * (size + 4) - 4
        d.rectangle([6, y, 6 + size, y + size], fill=rgb, outline=(0, 0, 0))
        d.text((12 + size, y - 1), label, fill=(255, 255, 255), font=_font(size))
    if title:
        d.rectangle([0, 0, width, top - 1], fill=(20, 20, 20))
        d.text((6, 3), title, fill=(255, 255, 255), font=_font(top - 8))
    return np.asarray(img)


def draw_world(world: World, params: RenderParams = RenderParams()) -> np.ndarray:
    """The whole field as it is now (the environments' ``render()``)."""
    return draw_scenes(world.params, scene_of(world), field_view(world.params, params), params)


def save_png(frame: np.ndarray, path: str | Path) -> None:
    write_atomic(path, lambda p: Image.fromarray(frame).save(p, format="PNG"))


def gif_durations_ms(times_s: Sequence[float], pause_ms: int) -> list[int]:
    """Per-frame durations that keep real time: GIF counts in 10 ms, so each frame lasts
    until the next frame's time rounded to 10 ms; the last frame holds ``pause_ms``."""
    ticks = [round(t * 100) for t in times_s]
    return [10 * max(1, b - a) for a, b in zip(ticks, ticks[1:], strict=False)] + [pause_ms]


def save_gif(frames: Sequence[np.ndarray], path: str | Path, durations_ms: Sequence[int]) -> None:
    if not frames or len(durations_ms) != len(frames):
        raise ValueError("an animation needs one duration per frame, and at least one frame")
    # One palette for the whole animation, the first frame's: the frames share their colours,
    # and mapping onto a fixed palette costs ~3 ms a frame where quantising each on its own
    # (what saving RGB frames does) costs ~40 ms.
    first = Image.fromarray(frames[0]).quantize(
        colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    images = [first] + [
        Image.fromarray(f).quantize(palette=first, dither=Image.Dither.NONE) for f in frames[1:]
    ]
    write_atomic(
        path,
        lambda p: images[0].save(
            p,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=list(durations_ms),
            loop=0,
        ),
    )
