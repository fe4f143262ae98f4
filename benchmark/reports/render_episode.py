"""Render one episode of a skill under a controller: a strobe image from start to end, and an
animation in real time, both zoomed on where the episode happened and titled with its outcome."""

from __future__ import annotations

from pathlib import Path

from baselines.registry import declared_name, is_outside, make_controller
from benchmark.core.errors import BadInput
from benchmark.sim.render import (
    RenderParams,
    Scene,
    draw_scenes,
    gif_durations_ms,
    save_gif,
    save_png,
    scene_of,
    zoomed_view,
)
from benchmark.skills import skill_class

STROBE_EVERY_S = 0.25  # ours: a ghost of the robot every quarter second in the strobe image
# a play's stages in the strobe image, in the order they first act: blue, magenta, red
STAGE_RGBS = ((30, 80, 230), (220, 40, 220), (230, 30, 30))


def render_episode(
    skill: str,
    controller: str,
    profile: str = "default",
    seed: int = 0,
    png: str | Path | None = None,
    gif: str | Path | None = None,
    frame_every: int = 2,
    policy: str | None = None,
    training_seed: int | None = None,
    params: RenderParams | None = None,
) -> str:
    """Play one episode, write the requested images, and say how it ended."""
    params = params or RenderParams()
    if frame_every < 1:
        raise BadInput(f"--frame-every must be >= 1, got {frame_every}")
    if seed < 0:
        raise BadInput(f"--seed must be >= 0, got {seed}")
    ctrl = make_controller(controller, skill, policy=policy, training_seed=training_seed)
    env = skill_class(skill)(profile=profile)
    obs, _ = env.reset(seed=seed)
    ctrl.reset(seed)
    dt = env.sim_params.timing.control_dt_s
    scenes: list[Scene] = [scene_of(env.world)]
    # a play names the stage that chose each action: the strobe colours its ghosts by it
    stages: list[str | None] = [getattr(ctrl, "stage", None)]

    def record() -> None:
        scenes.append(scene_of(env.world))
        stages.append(getattr(ctrl, "stage", None))

    env.on_world_step = record
    while True:
        obs, reward, terminated, truncated, info = env.step(ctrl.act(obs))
        if terminated or truncated:
            break
    outcome = "success" if info["success"] else f"failed ({info['end_reason']})"
    shown = (declared_name(ctrl, controller) if is_outside(controller) else None) or controller
    name = shown if training_seed is None else f"{shown} seed {training_seed}"  # as its files
    title = f"{skill} | {name} | {profile} | seed {seed}: {outcome} at {info['time_s']:.2f} s"
    view = zoomed_view(scenes, env.sim_params, params, goal=env.shoots)
    if png is not None:
        every = max(1, round(STROBE_EVERY_S / dt))
        marked = stages[0] is not None
        named = list(dict.fromkeys(s for s in stages if s is not None))
        colours = {s: STAGE_RGBS[i % len(STAGE_RGBS)] for i, s in enumerate(named)}
        save_png(
            draw_scenes(
                env.sim_params,
                scenes[-1],
                view,
                params,
                title=title,
                ghosts=scenes[:-1:every],
                trail=[s.ball for s in scenes],
                ghost_rgbs=[colours[s] for s in stages[:-1:every]] if marked else None,
                legend=list(colours.items()) if marked else (),
            ),
            png,
        )
    if gif is not None:
        kept = list(range(0, len(scenes), frame_every))
        if kept[-1] != len(scenes) - 1:
            kept.append(len(scenes) - 1)
        frames = [draw_scenes(env.sim_params, scenes[i], view, params, title) for i in kept]
        save_gif(frames, gif, gif_durations_ms([i * dt for i in kept], params.last_frame_pause_ms))
    return f"{skill} / {name} / {profile} / seed {seed}: {outcome} at {info['time_s']:.2f} s"
