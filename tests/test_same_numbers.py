"""Every shipped policy answers the same actions on every CPU.

What a CPU changes in a computation is its order of summation (a BLAS kernel is chosen by the
CPU) and the last bit of a transcendental function (NumPy's AVX-512 kernels, its AVX2 ones and
the C library's differ by an ulp). Each test below computes a policy's actions a second way,
with another summation order or another last bit, and asserts the float32 actions bit-equal on
10,000 observations: half recorded in episodes of the skill, half drawn at random.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from baselines.actor_critic.actor_file import is_packed, read_actor_file
from baselines.actor_critic.policy import ActorPolicy, load_actor, sent_action
from baselines.base import RandomController
from baselines.cmaes.policy import load_policy
from baselines.handcoded import make_handcoded
from baselines.registry import family, make_controller
from baselines.sac.policy import load_sac_actor
from benchmark.skills import SKILLS, skill_class, skill_spec

REPO = Path(__file__).resolve().parents[1]
OBSERVATIONS = 10_000
ACTORS = sorted(
    [*(REPO / "results" / "policies").glob("*/*/seed*/actor.npz")]
    + [*(REPO / "results" / "ablation").glob("*/*/seed*/actor.npz")]
)
LINEAR = sorted((REPO / "results" / "policies").glob("cmaes*/*/seed*/policy.json"))
SAC_ACTORS = sorted((REPO / "results" / "policies").glob("sac/*/seed*/actor.npz"))


def _skill_of(path: Path) -> str:
    return next(part for part in path.parts if part in SKILLS)


@cache
def observations(skill: str) -> np.ndarray:
    """5,000 observations met in episodes (the hand-coded skill, and random actions for the
    states it never visits), then 5,000 random ones of the observations' physical ranges."""
    env = skill_class(skill)()
    # the skill's hand-coded row (the hand-coded play for attack)
    handcoded = make_controller(skill_spec(skill).rows[0].handcoded, skill)
    controllers = [handcoded, RandomController(skill)]
    seen, episode = [], 0
    while len(seen) < OBSERVATIONS // 2:
        controller = controllers[episode % 2]
        obs, _ = env.reset(seed=7_000_000 + episode)
        controller.reset(7_000_000 + episode)
        done = False
        while not done and len(seen) < OBSERVATIONS // 2:
            seen.append(obs)
            obs, _, terminated, truncated, _ = env.step(controller.act(obs))
            done = terminated or truncated
        episode += 1
    scales = np.asarray(skill_spec(skill).obs_scales, np.float32)
    rng = np.random.default_rng(0)
    drawn = rng.uniform(-1.5, 1.5, (OBSERVATIONS - len(seen), len(scales))) * scales
    return np.concatenate([np.asarray(seen, np.float32), drawn.astype(np.float32)])


def split_sum(a: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``a @ m.T`` with the sum over the inner index split in two halves: another order."""
    k = a.shape[1] // 2
    return a[:, :k] @ m[:, :k].T + a[:, k:] @ m[:, k:].T


def einsum(a: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``a @ m.T`` by NumPy's own loops (no BLAS)."""
    return np.einsum("bj,ij->bi", a, m)


def reference_actor(policy: ActorPolicy, obs: np.ndarray, product) -> np.ndarray:
    """The actor written out again in float64 with ``product`` for the matrix products, in no
    block of rows; layer normalisation from its definition, tanh from the C library."""
    w = {k: v.astype(np.float64) for k, v in policy.w.items()}
    x = np.asarray(obs, np.float32)
    if policy.obs_scale is not None:
        x = (x / policy.obs_scale).astype(np.float32)
    x = x.astype(np.float64)

    def norm(h, gain, bias):
        n = h.shape[-1]
        mean = np.einsum("bi->b", h)[:, None] / n
        var = np.einsum("bi,bi->b", h - mean, h - mean)[:, None] / n
        return (h - mean) / np.sqrt(var + 1e-5) * gain + bias

    h = np.maximum(product(x, w["fc1.weight"]) + w["fc1.bias"], 0.0)
    h = norm(h, w["ln1.weight"], w["ln1.bias"])
    h = np.maximum(product(h, w["fc2.weight"]) + w["fc2.bias"], 0.0)
    h = norm(h, w["ln2.weight"], w["ln2.bias"])
    z = product(h, w["out.weight"]) + w["out.bias"]
    # tanh from the C library, not NumPy's SIMD kernel: another last bit
    y = np.vectorize(math.tanh)(z).astype(np.float32)
    return sent_action(y, policy._kick_index, policy.kick)


def test_every_shipped_policy_is_found():
    """Every learned family's shipped run holds a policy these tests check, and at least the
    paper's protocol is there (ddpg, td3, td3-dr x 3 skills x 3 seeds and the ablation's 9;
    cmaes, cmaes-dr x 3 skills x 3 seeds)."""
    from baselines.registry import learned_families

    runs = [
        run
        for fam in learned_families()
        for run in (REPO / "results" / "policies" / fam.name).glob("*/seed*")
    ]
    assert runs and {r / "actor.npz" for r in runs} | {r / "policy.json" for r in runs} >= set(
        ACTORS
    ) - set((REPO / "results" / "ablation").glob("*/*/seed*/actor.npz"))
    assert all((r / "actor.npz").is_file() or (r / "policy.json").is_file() for r in runs)
    assert set(ACTORS) | set(LINEAR) >= {
        r / name for r in runs for name in ("actor.npz", "policy.json") if (r / name).is_file()
    }
    assert len(ACTORS) >= 36 and len(LINEAR) >= 18


def test_every_shipped_actor_is_stored_as_byte_planes():
    """The repository's format (``baselines/actor_critic/actor_file.py``): an actor of a run trained
    before it is repacked (``repack_actor_file``) before it ships, or the budget is spent."""
    assert [p for p in ACTORS if not is_packed(p)] == []


@pytest.mark.parametrize("path", ACTORS, ids=lambda p: "/".join(p.parts[-4:-1]))
@pytest.mark.spot_check(key=lambda item: item.callspec.id.split("/")[0])
def test_a_shipped_actor_is_its_reference_bit_for_bit(path):
    """On all 10,000 observations against split sums; on the first 1,000 against einsum too
    (NumPy's loops are slow: 1.5 s for 10,000)."""
    policy = load_actor(path, _skill_of(path))
    obs = observations(_skill_of(path))
    ours = policy.act(obs)
    assert ours.dtype == np.float32
    np.testing.assert_array_equal(ours, reference_actor(policy, obs, split_sum))
    np.testing.assert_array_equal(ours[:1000], reference_actor(policy, obs[:1000], einsum))
    # one observation at a time (a play's decisions) is another kernel, the same actions
    np.testing.assert_array_equal(np.stack([policy.act(o) for o in obs[:300]]), ours[:300])
    # so is a batch's last block, cut short (a play's stage of a few scenes)
    for rows in (3, 8, 13, 31, 45):
        np.testing.assert_array_equal(policy.act(obs[:rows]), ours[:rows])


def test_float32_arithmetic_would_not_be():
    """The hazard is real: the same actor in float32 through BLAS, against the same in float32
    with each layer's sum split in two (another order), differs on many outputs."""
    path = next(p for p in ACTORS if "td3/go-to-ball/seed1" in str(p))
    policy = load_actor(path, "go-to-ball")
    assert policy.obs_scale is None
    w = {k: v.astype(np.float32) for k, v in policy.w.items()}
    x = observations("go-to-ball")

    def layers(x, product):
        def norm(h, g, b):
            mean = h.mean(-1, keepdims=True)
            return (h - mean) / np.sqrt(h.var(-1, keepdims=True) + 1e-5) * g + b

        h = norm(np.maximum(product(x, w["fc1.weight"]) + w["fc1.bias"], 0), *_ln(w, 1))
        h = norm(np.maximum(product(h, w["fc2.weight"]) + w["fc2.bias"], 0), *_ln(w, 2))
        return np.tanh(product(h, w["out.weight"]) + w["out.bias"])

    differ = np.sum(layers(x, lambda a, m: a @ m.T) != layers(x, split_sum))
    assert differ > 100


def _ln(w, i):
    return w[f"ln{i}.weight"], w[f"ln{i}.bias"]


@pytest.mark.parametrize("path", LINEAR, ids=lambda p: "/".join(p.parts[-4:-1]))
@pytest.mark.spot_check(key=lambda item: 0)
def test_a_shipped_linear_policy_is_its_reference_bit_for_bit(path):
    """CMA-ES's einsum and NumPy tanh in float64, against the products summed in reverse
    order by NumPy's pairwise sum (another order) and the C library's tanh per action."""
    skill = _skill_of(path)
    policy = load_policy(path, skill)
    obs = observations(skill)
    products = policy.w[None] * (obs.astype(np.float64) / policy.scales)[:, None, :]
    z = products[..., ::-1].sum(axis=-1) + policy.b
    reference = np.vectorize(math.tanh)(z).astype(np.float32)
    np.testing.assert_array_equal(policy.act(obs), reference)


def _one_ulp_off(f):
    """``f`` with every result moved one ulp away from zero: another CPU's last bit."""

    def g(*args, **kwargs):
        out = np.asarray(f(*args, **kwargs))
        return np.nextafter(out, np.copysign(np.inf, out))

    return g


@pytest.mark.parametrize("skill", [s for s in SKILLS if family("handcoded").has_skill(s)])
@pytest.mark.spot_check(key=lambda item: 0)
def test_the_hand_coded_skills_do_not_turn_on_a_last_bit(skill, monkeypatch):
    """The hand-coded skills are float64 elementwise arithmetic (no matrix product) rounded to
    float32 actions; their one transcendental function, arctan2, one ulp off changes nothing."""
    obs = observations(skill)
    ours = make_handcoded(skill).act(obs)
    monkeypatch.setattr(np, "arctan2", _one_ulp_off(np.arctan2))
    np.testing.assert_array_equal(make_handcoded(skill).act(obs), ours)


@pytest.mark.parametrize("path", SAC_ACTORS, ids=lambda p: "/".join(p.parts[-3:-1]))
@pytest.mark.spot_check(key=lambda item: 0)  # 5-7 s each: one in the fast tier, the rest slow
def test_a_shipped_sac_actors_draws_are_their_reference_bit_for_bit(path):
    """sac-sampled: tanh(mean + exp(log_std) eps) with split sums, and exp and tanh from the C
    library, on the same draws, bit-equal to the controller's on 2,000 observations."""
    skill = _skill_of(path)
    policy = load_sac_actor(path, skill, mode="sampled")
    obs = observations(skill)[::5]
    policy.reset(1_000_000)
    got = np.stack([policy.act(o) for o in obs])
    policy.reset(1_000_000)
    eps = np.stack([policy._rng.standard_normal(len(got[0])) for _ in obs])
    w = {k: v.astype(np.float64) for k, v in policy.w.items()}
    x = np.asarray(obs, np.float32)
    if policy.obs_scale is not None:
        x = (x / policy.obs_scale).astype(np.float32)

    def layer(h, n):
        h = np.maximum(split_sum(h, w[f"fc{n}.weight"]) + w[f"fc{n}.bias"], 0.0)
        mean = np.einsum("bi->b", h)[:, None] / h.shape[1]
        var = np.einsum("bi,bi->b", h - mean, h - mean)[:, None] / h.shape[1]
        return (h - mean) / np.sqrt(var + 1e-5) * w[f"ln{n}.weight"] + w[f"ln{n}.bias"]

    h = layer(layer(x.astype(np.float64), 1), 2)
    data = read_actor_file(path)
    head = {k: data[k].astype(np.float64) for k in ("log_std.weight", "log_std.bias")}
    bounds = data["log_std_bounds"].astype(np.float64)
    mean = split_sum(h, w["out.weight"]) + w["out.bias"]
    log_std = np.clip(split_sum(h, head["log_std.weight"]) + head["log_std.bias"], *bounds)
    u = mean + np.vectorize(math.exp)(log_std) * eps
    want = np.vectorize(math.tanh)(u).astype(np.float32)
    assert np.array_equal(got, sent_action(want, policy._kick_index, policy.kick))


def test_the_actors_layer_norm_is_numpys_mean_and_var_bit_for_bit():
    # _layer_norm reuses its mean and deviations: the same operations, in the same order, as
    # x.mean and x.var (what the shipped actors' episodes were recorded with)
    from baselines.actor_critic.policy import LAYER_NORM_EPS, _layer_norm

    rng = np.random.default_rng(0)
    for rows, width in [(32, 300), (32, 400), (1, 400)]:
        for _ in range(50):
            x = np.maximum(rng.normal(size=(rows, width)) * rng.uniform(0.01, 100.0), 0.0)
            weight, bias = rng.normal(size=width), rng.normal(size=width)
            mean, var = x.mean(axis=-1, keepdims=True), x.var(axis=-1, keepdims=True)
            expected = (x - mean) / np.sqrt(var + LAYER_NORM_EPS) * weight + bias
            assert np.array_equal(_layer_norm(x, weight, bias), expected)
