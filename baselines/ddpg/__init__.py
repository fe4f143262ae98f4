"""DDPG from demonstrations (paper §III-B): a config (``config``) of the actor-critic trainer
in ``baselines/td3`` (TD3 with one critic, no target smoothing and no delay); its controller
is that package's NumPy actor (``baselines.td3.policy``)."""

from __future__ import annotations

from baselines.ddpg.config import DdpgConfig
from baselines.family import Family, Shown
from baselines.td3 import SHIPPED_FILES, describe_run
from baselines.td3.policy import ActorPolicy, load_actor
from benchmark.core.paper import TRAINED
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import ACTOR


def make_ddpg(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("ddpg", skill, ACTOR, policy, training_seed), skill)


FAMILY = Family(
    name="ddpg",
    make=make_ddpg,
    about="DDPG from demonstrations (paper Table I)",
    learned=True,
    takes_policy=True,
    config=DdpgConfig,
    trainer="baselines.td3.train:train_run",
    shipped_files=SHIPPED_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
    shown=Shown(
        column="trained",
        time_column=True,
        paper_column=TRAINED,
        note_label="DDPG (the paper's: {paper})",
        # The paper's 0.999 / 0.878 / 0.99 within noise, on every training seed (its issue's).
        targets={"go-to-ball": 0.99, "turn-and-shoot": 0.85, "shoot-goalie": 0.97},
        table1=(
            "table1_hyperparameters",
            "Table I: DDPG hyperparameters",
            "Our per-skill DDPG training configs (`baselines/ddpg/config.py`); the paper's Table I "
            "value where it gives one, else the value is ours (its reason in the last column).",
        ),
        curve_label="DDPG (the paper's)",
    ),
)

__all__ = [
    "FAMILY",
    "SHIPPED_FILES",
    "ActorPolicy",
    "DdpgConfig",
    "describe_run",
    "load_actor",
    "make_ddpg",
]
