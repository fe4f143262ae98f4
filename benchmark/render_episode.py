"""Render one episode of a skill under a controller: a PNG of the start, a GIF of the play."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmark.render import save_gif, save_png
from benchmark.skills.vector import skill_class


def render_episode(
    skill: str,
    controller: str,
    profile: str = "default",
    seed: int = 0,
    png: str | Path | None = None,
    gif: str | Path | None = None,
    frame_every: int = 2,
    policy: str | None = None,
) -> str:
    """Play one episode, write the requested images, and say how it ended."""
    from baselines.registry import make_controller

    if frame_every < 1:
        raise ValueError(f"--frame-every must be >= 1, got {frame_every}")
    ctrl = make_controller(controller, skill, policy=policy)
    env = skill_class(skill)(profile=profile, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    ctrl.reset(seed)
    frames: list[np.ndarray] = [env.render()]
    count = 0

    def keep_frame() -> None:
        nonlocal count
        count += 1
        if gif is not None and count % frame_every == 0:
            frames.append(env.render())

    env.on_world_step = keep_frame
    while True:
        obs, reward, terminated, truncated, info = env.step(ctrl.act(obs))
        if terminated or truncated:
            break
    frames.append(env.render())
    if png is not None:
        save_png(frames[0], png)
    if gif is not None:
        fps = env.metadata["render_fps"] / frame_every
        save_gif(frames, gif, fps=fps)
    return (
        f"{skill} / {controller} / {profile} / seed {seed}: {info['end_reason']}, "
        f"success={info['success']}, time_s={info['time_s']:.2f}"
    )
