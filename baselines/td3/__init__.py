"""TD3 from demonstrations (ours, not in the paper): the DDPG trainer with clipped double-Q,
target policy smoothing and a declared actor delay (``config``); its controller is the DDPG
family's NumPy actor."""

from __future__ import annotations

from baselines.ddpg import SHIPPED_FILES, describe_run
from baselines.ddpg.policy import load_actor
from baselines.family import Family, robust_variant
from baselines.td3.config import Td3Config, Td3DrConfig
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import ACTOR

LABEL = "TD3 (not in the paper)"


def make_td3(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("td3", skill, ACTOR, policy, training_seed), skill)


FAMILY = Family(
    name="td3",
    make=make_td3,
    about="TD3 from demonstrations (ours, not in the paper)",
    learned=True,
    takes_policy=True,
    config=Td3Config,
    trainer="baselines.ddpg.train:train_run",
    shipped_files=SHIPPED_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
    column=LABEL,
    time_column=True,
    note_label="TD3 (ours: clipped double-Q, target smoothing, full-speed kicks; see "
    "ablation_turn_and_shoot.md)",
    # Past the paper on turn-and-shoot, on every training seed (its issue's).
    targets={"go-to-ball": 0.99, "turn-and-shoot": 0.90, "shoot-goalie": 0.97},
    table1=(
        "table1_td3_hyperparameters",
        "Table I for TD3 (ours, not in the paper)",
        "Our per-skill TD3 training configs (`baselines/td3/config.py`): DDPG's trainer and "
        "Table I values, with TD3's options on (the reason for each in the last column).",
    ),
    curve_label="TD3 (ours, not in the paper)",
)


def make_td3_dr(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped robust actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("td3-dr", skill, ACTOR, policy, training_seed), skill)


# Its own family, so that TD3's shipped runs stay as they are.
DR_FAMILY = robust_variant(
    FAMILY,
    "td3-dr",
    make_td3_dr,
    "TD3 over randomised worlds (ours: domain randomisation, not in the paper)",
    Td3DrConfig,
)

__all__ = ["DR_FAMILY", "FAMILY", "LABEL", "make_td3", "make_td3_dr"]
