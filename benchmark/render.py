"""Renderings in the style of the paper's Fig. 2: a green field, the blue robot with its flat
front, the yellow goalie, the orange ball and both goals. PNG frames and GIF episodes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from benchmark.io import write_atomic
from benchmark.sim.world import World, robot_vertices


@dataclass(frozen=True)
class RenderParams:
    pixels_per_m: float = 60.0
    field_rgb: tuple[int, int, int] = (34, 139, 34)
    line_rgb: tuple[int, int, int] = (255, 255, 255)
    wall_rgb: tuple[int, int, int] = (40, 40, 40)
    robot_rgb: tuple[int, int, int] = (30, 80, 230)
    goalie_rgb: tuple[int, int, int] = (240, 210, 20)
    ball_rgb: tuple[int, int, int] = (255, 140, 0)
    line_width_px: int = 2


def draw_world(world: World, params: RenderParams = RenderParams()) -> np.ndarray:
    """An RGB image (H, W, 3, uint8) of the world, +x to the right, +y up."""
    f = world.params.field
    s = params.pixels_per_m
    half_x = f.half_length_m + f.runoff_m
    half_y = f.half_width_m + f.runoff_m
    width, height = round(2 * half_x * s), round(2 * half_y * s)

    def px(x: float, y: float) -> tuple[float, float]:
        return (x + half_x) * s, (half_y - y) * s

    img = Image.new("RGB", (width, height), params.field_rgb)
    d = ImageDraw.Draw(img)
    hx, hy, lw = f.half_length_m, f.half_width_m, params.line_width_px
    d.rectangle([0, 0, width - 1, height - 1], outline=params.wall_rgb, width=3)
    d.rectangle([px(-hx, hy), px(hx, -hy)], outline=params.line_rgb, width=lw)
    d.line([px(0, hy), px(0, -hy)], fill=params.line_rgb, width=lw)
    r = 0.5 * s
    cx, cy = px(0, 0)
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

    rp = world.params.robot
    shape = robot_vertices(rp.radius_m, rp.front_m, rp.arc_vertices)

    def robot(x: float, y: float, heading: float, rgb: tuple[int, int, int]) -> None:
        c, sn = math.cos(heading), math.sin(heading)
        d.polygon(
            [px(x + c * vx - sn * vy, y + sn * vx + c * vy) for vx, vy in shape],
            fill=rgb,
            outline=(0, 0, 0),
        )

    if world.goalie is not None:
        robot(
            world.goalie.position.x, world.goalie.position.y, world.goalie.angle, params.goalie_rgb
        )
    robot(*world.robot_pose(), params.robot_rgb)
    bx, by = px(*world.ball_position())
    br = max(2.0, world.params.ball.radius_m * s)
    d.ellipse([bx - br, by - br, bx + br, by + br], fill=params.ball_rgb)
    return np.asarray(img)


def save_png(frame: np.ndarray, path: str | Path) -> None:
    write_atomic(path, lambda p: Image.fromarray(frame).save(p, format="PNG"))


def save_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float = 30.0) -> None:
    if not frames:
        raise ValueError("an animation needs at least one frame")
    images = [Image.fromarray(f) for f in frames]
    write_atomic(
        path,
        lambda p: images[0].save(
            p,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=round(1000 / fps),
            loop=0,
        ),
    )
