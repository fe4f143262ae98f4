"""The fair race's record of its snapshots (issue 51): a shipped run's validation counts are
what today's code measures. Each run retrained since ships its final actor (``actor.npz``)
and, where another snapshot validated better, that one (``best.npz``); both are played again on
the 200 validation episodes and must win what ``validation.json`` says they won."""

import json

import pytest
from conftest import REPO

from baselines.registry import learned_families, make_controller
from benchmark.skills.rollout import Worlds
from benchmark.training.snapshots import snapshot_successes

POLICIES = REPO / "results" / "policies"


def _retrained_runs() -> list:
    """The shipped runs whose validation.json names its final snapshot: the actor-critic runs
    trained since the fair race (older ones shipped their chosen snapshot only, validated with
    float32 actors; CMA-ES validates its mean, not snapshots)."""
    runs = []
    for name in (f.name for f in learned_families() if f.trains):
        for path in sorted((POLICIES / name).glob("*/seed*/validation.json")):
            if "final" in json.loads(path.read_text()):
                runs.append(
                    pytest.param(name, path.parent, id=path.parent.relative_to(POLICIES).as_posix())
                )
    return runs


@pytest.mark.slow
@pytest.mark.timeout(300)
@pytest.mark.parametrize(("name", "run"), _retrained_runs())
def test_a_shipped_runs_validation_counts_are_todays(name, run):
    validation = json.loads((run / "validation.json").read_text())
    config = json.loads((run / "config.json").read_text())
    skill, profile, n = config["skill"], config["profile"], validation["episodes"]
    played = {validation["final"]: run / "actor.npz"}
    if validation["chosen"] != validation["final"]:
        played[validation["chosen"]] = run / "best.npz"
    worlds = Worlds()

    def load(path):
        return make_controller(name, skill, policy=str(path))

    for snapshot, path in played.items():
        won = snapshot_successes(path, skill, profile, load, n, worlds)
        assert won == validation["successes"][snapshot], (snapshot, path.name)


def test_the_retrained_runs_are_found():
    """At least DDPG's five go-to-ball runs are of the fair race, so the test above plays."""
    found = {p.values[1].relative_to(POLICIES).as_posix() for p in _retrained_runs()}
    assert {f"ddpg/go-to-ball/seed{k}" for k in range(1, 6)} <= found
