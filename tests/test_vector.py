"""Batched stepping gives the same episodes as single environments with the same seeds, bit
for bit (on a BatchedWorld, as long as no fast ball nears a goal in a shared space:
benchmark.sim.batched; the shooting skills' worlds have one scene per space)."""

import numpy as np
import pytest

from benchmark.skills import SKILLS, skill_class, skill_spec
from benchmark.skills.vector import SSLVectorEnv


def scripted_actions(skill: str, n_envs: int, n_steps: int) -> np.ndarray:
    rng = np.random.default_rng(42)
    dim = len(skill_spec(skill).actions)
    a = rng.uniform(-1, 1, (n_steps, n_envs, dim)).astype(np.float32)
    if skill != "go-to-ball":
        a[..., 0] *= 0.3
        a[..., -1] = np.where(rng.random((n_steps, n_envs)) < 0.05, 1.0, -1.0)
    return a


@pytest.mark.parametrize("profile", ["default", "reality-gap"])
@pytest.mark.parametrize("skill", list(SKILLS))
def test_batched_equals_single(skill, profile):
    # reality-gap: commands in flight and lost, which a scene paused for the others' shots
    # must keep as they are
    n_envs, n_steps, seed = 4, 150, 100
    actions = scripted_actions(skill, n_envs, n_steps)
    # every skill plays on a BatchedWorld (shoot-moving-goalie's with a goalie of each scene's)
    assert skill_class(skill).plays_on_batched_world
    venv = SSLVectorEnv(skill, n_envs, profile=profile, batched=True)
    assert venv.world is not None
    assert (SSLVectorEnv(skill, 1).world is not None) == (skill == "go-to-ball")  # the default
    obs, _ = venv.reset(seed=seed)
    batched = [obs]
    for a in actions:
        obs, rew, term, trunc, infos = venv.step(a)
        # the infos the single env gives: success, is_success at the end, crossing_y (NaN: None)
        extra = [infos[k].astype(float) for k in ("success", "is_success", "crossing_y")]
        batched.append(np.column_stack([obs, rew, term, trunc, infos["time_s"], *extra]))

    for i in range(n_envs):
        env = skill_class(skill)(profile=profile)
        obs, _ = env.reset(seed=seed + i)
        rows, done = [obs], False
        for a in actions[:, i]:
            if done:  # the vector env resets on the step after an episode ends
                obs, info = env.reset()
                rew, term, trunc = 0.0, False, False
            else:
                obs, rew, term, trunc, info = env.step(a)
            done = term or trunc
            y = info.get("crossing_y")
            extra = [info["success"], info.get("is_success", False), np.nan if y is None else y]
            rows.append(np.concatenate([obs, [rew, term, trunc, info["time_s"], *extra]]))
        np.testing.assert_array_equal(np.stack([b[i] for b in batched[1:]]), np.stack(rows[1:]))
        np.testing.assert_array_equal(batched[0][i], rows[0])


@pytest.mark.parametrize("batched", [True, False])
def test_batched_episodes_end_and_report_reasons(batched):
    venv = SSLVectorEnv("turn-and-shoot", 8, profile="default", batched=batched)
    venv.reset(seed=0)
    actions = np.tile(np.array([0.0, -1.0, 1.0], np.float32), (8, 1))
    _, rewards, terminated, _, infos = venv.step(actions)
    assert terminated.all()
    assert set(infos["end_reason"]) <= {"success", "missed", "out_of_field", "ball_stopped"}
    assert np.isfinite(rewards).all()


def test_bad_vector_input():
    with pytest.raises(ValueError, match="unknown skill"):
        SSLVectorEnv("dribble", 2)
    venv = SSLVectorEnv("go-to-ball", 2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 3), np.float32))
