"""The actor-critic trainer's config (``baselines/actor_critic/train.py``), shared by DDPG, TD3,
td3-dr and SAC: the paper's Table I values per skill, ours where it is silent (with reasons),
and every field's range. Each family's own config (``baselines/{ddpg,td3,sac}/config.py``)
names the family and its values per skill; why each value: the field docstrings below and
the families' sections of docs/families.md, from the turn-and-shoot ablation
(``results/ablation_turn_and_shoot.md``).

Kept apart from the trainer so that the command line can list the flags without torch.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

from benchmark.core.config import bounded, check_ranges
from benchmark.core.errors import BadInput
from benchmark.core.paper import table1_number
from benchmark.sim import PROFILES
from benchmark.skills import skill_class, skill_spec

KICKS = ("continuous", "full")
OBS_SCALINGS = ("raw", "physical")
DEMO_SOURCES = ("paper", "handcoded")
SHOTS_IN_FLIGHT = ("bootstrap", "terminal")
PER_SKILL_TABLE1 = ("buffer_size", "ou_sigma", "demonstrations")
TABLE1_RATES = {name: table1_number(name, "go-to-ball") for name in ("critic_lr", "actor_lr")}

# Table I of the paper (``benchmark.core.paper``); demonstrations from §III-C / §IV-A.
PAPER = {
    skill: {name: table1_number(name, skill) for name in PER_SKILL_TABLE1}
    for skill in ("go-to-ball", "turn-and-shoot", "shoot-goalie")
}
# The protocol's budget per skill, the same for every actor-critic family (issue 51): the
# budget study's rule (results/budget_study.md), the first step from which every family's
# validation rate stays within 0.01 of its best, or the study's cap where one still climbs
# (go-to-ball's last family to settle is SAC, at 390,000; TD3's turn-and-shoot still climbs at
# the 200,000 cap; shoot-goalie's last family to settle is TD3, at 250,000).
BUDGETS = {"go-to-ball": 390_000, "turn-and-shoot": 200_000, "shoot-goalie": 250_000}

# The DDPG paper's soft target rate and minibatch (Lillicrap et al. 2016), which the SSL paper
# does not restate: ours for every skill, where a family's tuning may choose others.
_TARGET_AND_BATCH = {"tau": 0.001, "batch_size": 64}

# Ours per skill, where the paper is silent (the reasons are in the field docstrings and the
# docs/modelling.md).
OURS = {
    "go-to-ball": {
        "total_steps": BUDGETS["go-to-ball"],
        "n_step": 1,
        "demo_fraction": None,
        "random_steps": 0,
        "learning_starts": 1_000,
        **_TARGET_AND_BATCH,
    },
    "turn-and-shoot": {
        "total_steps": BUDGETS["turn-and-shoot"],
        "n_step": 10,
        "demo_fraction": 0.5,
        "random_steps": 0,
        "learning_starts": 1_000,
        **_TARGET_AND_BATCH,
    },
    "shoot-goalie": {
        "total_steps": BUDGETS["shoot-goalie"],
        "n_step": 10,
        "demo_fraction": 0.0,
        "random_steps": 5_000,
        "learning_starts": 5_000,
        **_TARGET_AND_BATCH,
    },
}
# shoot-moving-goalie (ours, not in the paper) is shoot-goalie's task against a goalie that
# moves: the same observation, action and reward, so it trains with shoot-goalie's Table I
# values and ours.
PAPER["shoot-moving-goalie"] = PAPER["shoot-goalie"]
OURS["shoot-moving-goalie"] = OURS["shoot-goalie"]


@dataclass(frozen=True)
class ActorCriticConfig:
    """The actor-critic trainer's config, every field a ``train`` flag of the families that use
    it. Its defaults are TD3's (``baselines/td3/config.py``); DDPG (``baselines/ddpg/config.py``)
    is its case of one critic, no target smoothing and no delay, as Stable-Baselines3 defines
    it, and SAC (``baselines/sac/config.py``) its case with a stochastic actor. A family's
    config names the family and its values per skill.
    """

    family: ClassVar[str]
    per_skill: ClassVar[dict[str, dict[str, Any]]]
    tuned: ClassVar[dict[str, dict[str, Any]]] = {}
    """the values the family's tuning chose per skill (``results/tuning/<family>/<skill>.md``),
    part of ``per_skill``; ``tests/test_tuning.py`` holds them to the tuning's record"""

    skill: str = "go-to-ball"
    """the skill to learn"""
    seed: int = bounded(0, ge=0)
    """training seed: network initialisation, noise, sampling and episode seeds derive from it"""
    total_steps: int | None = bounded(None, ge=1)
    """environment steps to train for; None takes the protocol's budget per skill (``BUDGETS``,
    set by the budget study: 390,000 for go-to-ball, 200,000 for turn-and-shoot, 250,000 for
    shoot-goalie, the same for every family). Runs shipped before the study record their own
    budget in ``shipped.json``"""
    critic_lr: float | None = bounded(None, gt=0)
    """critic Adam learning rate; None takes a family's tuned value on the skill, else the
    paper's (Table I: 1e-3)"""
    actor_lr: float | None = bounded(None, gt=0)
    """actor Adam learning rate; None takes a family's tuned value on the skill, else the
    paper's (Table I: 1e-4)"""
    gamma: float = bounded(0.99, ge=0, le=1)
    """discount (DDPG paper; ours)"""
    tau: float | None = bounded(None, gt=0, le=1)
    """soft target update rate; None takes ours per skill (0.001, the DDPG paper's), or what
    the family's tuning chose there"""
    batch_size: int | None = bounded(None, ge=1)
    """minibatch size, one update per environment step; None takes ours per skill (64, the
    DDPG paper's), or what the family's tuning chose there"""
    buffer_size: int | None = bounded(None, ge=1)
    """replay memory, demonstrations included; None takes Table I's per skill"""
    ou_theta: float = bounded(0.15, ge=0)
    """Ornstein-Uhlenbeck mean reversion (paper Table I)"""
    ou_mu: float = bounded(0.0)
    """Ornstein-Uhlenbeck mean (paper Table I)"""
    ou_sigma: float | None = bounded(None, ge=0)
    """Ornstein-Uhlenbeck scale; None takes Table I's per skill: 0.3, 0.1, 0.1"""
    ou_dt: float = bounded(1.0, gt=0)
    """Ornstein-Uhlenbeck time step per environment step (ours: one step, the process's unit)"""
    demonstrations: int | None = bounded(None, ge=0)
    """demonstration transitions put in the buffer first; None takes the paper's 10,000 for
    go-to-ball and turn-and-shoot, none for shoot-goalie"""
    random_steps: int | None = bounded(None, ge=0)
    """first steps acted uniformly at random instead of by the noisy actor; None takes ours per
    skill (as TD3 and Stable-Baselines3 start: the critic sees the whole action range, strong
    kicks included, which OU noise around an untrained actor's output of 0 never reaches)"""
    learning_starts: int | None = bounded(None, ge=0)
    """steps before the first update; None takes ours per skill: the end of the random steps,
    or 1,000 (a varied first batch of transitions)"""
    n_step: int | None = bounded(None, ge=1)
    """steps summed in each return before bootstrapping; None takes ours per skill (DDPG from
    demonstrations, Vecerik et al. 2017: a kick's reward reaches the turn that set it up ten
    times sooner than with one-step targets and tau = 0.001; go-to-ball learned slower with 10)"""
    demo_fraction: float | None = bounded(None, ge=0, le=1)
    """share of each batch drawn from the demonstrations (the rest from the agent's own
    transitions); None takes ours per skill, where go-to-ball's None samples the whole buffer
    uniformly (DDPG from demonstrations keeps them in play by prioritised replay; uniform
    sampling dilutes 10,000 of them below 7 % by 150,000 steps)"""
    snapshot_every: int = bounded(10_000, ge=1)
    """steps between actor snapshots (Fig. 4's points, and the candidates for the shipped actor)"""
    validation_episodes: int = bounded(200, ge=1)
    """training-side validation episodes (seeds from 900,000 on, never evaluation seeds) each
    snapshot plays as it is saved: the run's curve (Fig. 4) and the choice of its best
    snapshot (``best.npz``, beside the final ``actor.npz``; the curves swing by tens of points
    between snapshots)"""
    curve_episodes: int = bounded(0, ge=0)
    """evaluation episodes each snapshot plays when the run ends, for ``curve.csv``; 0, none:
    Fig. 4 plots the validation counts (issue 51), and the evaluation episodes are kept for
    the evaluation alone (the paper tested its snapshots on 100 of them, §IV-A; the runs
    shipped before the fair race played them too). Never used to choose an actor"""
    checkpoint_every: int = bounded(10_000, ge=1)
    """steps between checkpoints, each taken at the next episode end (ours: a kill loses about a
    minute)"""
    profile: str = bounded("default", choices=PROFILES)
    """fidelity profile trained on"""
    kick: str | None = bounded(None, choices=KICKS)
    """continuous or full (any kick output > 0 sent as a full-speed kick); None takes ours per
    skill: full for the two shooting skills, chosen on the ablation's validation counts (never
    evaluation); go-to-ball has no kick (continuous: its actions go out as they are)"""
    demo_source: str | None = bounded(None, choices=(*DEMO_SOURCES, None))
    """what the demonstrations are: paper (§III-C: the robot starts facing the goal, or the
    ball straight ahead, and plays the fixed demonstration action) or handcoded (ours: the
    skill's hand-coded controller's transitions from ordinary starting states, turns
    included); None takes the skill's: handcoded for attack (the hand-coded play; the paper
    has no attack), paper elsewhere"""
    obs_scale: str = bounded("raw", choices=OBS_SCALINGS)
    """what the networks read: raw (the observation as the environment gives it, as the paper's
    DDPG) or physical (each dimension divided by the physical range it spans,
    the skill's ``SkillSpec.obs_scales``, as the CMA-ES policies read it: raw, the turn
    rate (up to 10 rad/s) and the goal distance (up to 7 m) outweigh the held ball (0.09 m) and
    the post angles' sines and cosines (up to 1))"""
    critics: int = bounded(2, ge=1)
    """TD3's clipped double-Q: two critics, the target takes their minimum (the part that made
    turn-and-shoot learn in the diagnosis)"""
    target_noise: float = bounded(0.2, ge=0)
    """TD3's target policy smoothing: Gaussian noise of this std on the target action"""
    target_noise_clip: float = bounded(0.5, ge=0)
    """TD3's clip of the target noise"""
    policy_delay: int = bounded(1, ge=1)
    """critic updates per actor update; 1, not TD3's 2 (ours: the diagnosis runs that reached
    0.91 on turn-and-shoot updated the actor every step, and a delay halves the actor's steps
    in a budget this short)"""
    shot_in_flight: str = bounded("terminal", choices=SHOTS_IN_FLIGHT)
    """a kick cut by the time limit with the ball still rolling ends the return (ours: the
    kick's reward is already the shot's whole outcome; bootstrapping there would value a state
    with no decision left)"""
    randomise: bool = bounded(False, choices=(True, False))
    """train over randomised worlds (domain randomisation: each training episode draws its
    physics and sensing from ``benchmark.sim.randomisation.Randomisation``; validation,
    diagnostics and evaluation stay on the profile); off for the paper's DDPG"""
    diagnostics_every: int = bounded(2_000, ge=1)
    """steps between critic diagnostics (diagnostics.csv: critic loss, Q at the actor's action,
    Q with the kick off and at full speed, on fixed probe states); they never touch training"""

    def resolved(self) -> ActorCriticConfig:
        """This config with the per-skill values filled in and every field checked."""
        if self.skill not in self.per_skill:
            raise BadInput(
                f"unknown skill {self.skill!r}; choose one of {', '.join(self.per_skill)}"
            )
        # Table I's rates are every skill's, so they fill in last: a per-skill table (a
        # tuning's choice) sets them for its skill, as it sets anything else
        values = {**TABLE1_RATES, **self.per_skill[self.skill]}
        filled = dataclasses.replace(
            self,
            **{
                name: value if getattr(self, name) is None else getattr(self, name)
                for name, value in values.items()
            },
        )
        if filled.demo_source is None:
            filled = dataclasses.replace(filled, demo_source="paper")
        return filled._checked()

    def _checked(self) -> ActorCriticConfig:
        """The declared ranges, then the checks across fields."""
        check_ranges(self)
        if self.kick == "full" and skill_class(self.skill).kick_index is None:
            raise BadInput(f"--kick full: {self.skill} has no kick")
        no_demo = skill_spec(self.skill).demo_action is None
        if self.demonstrations and no_demo and self.demo_source == "paper":
            raise BadInput(f"{self.skill} has no demonstrations (paper §III-C)")
        if not 0 <= self.demonstrations < self.buffer_size:
            raise BadInput("--demonstrations must be >= 0 and below --buffer-size")
        return self
