"""The CMA-ES trainer's config (paper §IV-A), apart from the trainer so that the command line
lists its flags without importing pycma."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

from benchmark.core.config import Searched, bounded, check_ranges
from benchmark.core.errors import BadInput
from benchmark.core.paper import CMAES_SIGMA0
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS
from benchmark.skills.rollout import WORLDS

# What the paper leaves open (issue 51, equal tuning effort): it fixes the step size, the 16
# candidates and the 1,000 generations (§IV-A), and the state, action and reward (§III-C).
# The episodes that score a candidate are ours. The observation scaling is not searched: it
# is what makes one initial step size mean the same for every weight (``policy``), so scaling
# it would change the paper's step size by another name. The initial mean stays zero, a
# linear policy's origin: any other needs a policy to start from, a demonstrations question
# rather than a value to tune.
CMAES_SEARCH = {"episodes_per_candidate": Searched(choices=(1, 2, 4, 8))}

EPISODES = 4  # episodes per candidate per generation (ours) where no tuning chose one

# What its tuning chose (issue 51), per skill; a skill without a tuning record keeps ours.
# cmaes-dr takes them too: it is CMA-ES on randomised worlds. Go-to-ball: 8 episodes a
# candidate (0.410 on validation at 250 generations, against 0.005 for ours, 4, and 0.150
# for 1 and 2; results/tuning/cmaes/go-to-ball.md). Turn-and-shoot: every point scored 0,
# so the study chose nothing.
CMAES_TUNED: dict[str, dict[str, Any]] = {"go-to-ball": {"episodes_per_candidate": 8}}


@dataclass(frozen=True)
class CmaesConfig:
    """CMA-ES as the paper runs it; every field below is also a ``train cmaes`` flag."""

    family: ClassVar[str] = "cmaes"
    tuned: ClassVar[dict[str, dict[str, Any]]] = CMAES_TUNED
    """the values CMA-ES's tuning chose per skill (``results/tuning/cmaes/<skill>.md``);
    ``tests/test_tuning.py`` holds them to the tuning's record"""

    skill: str = "go-to-ball"
    """the skill to learn"""
    seed: int = bounded(0, ge=0)
    """training seed: the strategy's random generator and the episode seeds derive from it"""
    generations: int = bounded(1000, ge=1)
    """generations to run (paper §IV-A: 1000); never cut short by pycma's stopping tests"""
    population: int = bounded(16, ge=2)
    """candidates per generation (paper §IV-A: 16)"""
    sigma0: float | None = bounded(None, gt=0)
    """initial step size; None takes the paper's per skill: 1, 0.1, 0.1"""
    episodes_per_candidate: int | None = bounded(None, ge=1)
    """episodes per candidate per generation, shared by all candidates of the generation; None
    takes the skill's tuned value (``CMAES_TUNED``), else ours, 4"""
    validation_episodes: int = bounded(200, ge=1, le=100_000)
    """held-out training-seed episodes that decide whether the final mean or the best-so-far
    candidate is shipped"""
    validate_every: int | None = bounded(None, ge=1)
    """generations between validations of the strategy's mean on the validation episodes, a
    curve in ``validation.json`` for tuning's pruner (``benchmark.protocol.tuning``); None:
    validation only at the end, where it decides what ships"""
    checkpoint_every: int = bounded(10, ge=1)
    """generations between checkpoints (a kill loses at most this many)"""
    profile: str = bounded("default", choices=PROFILES)
    """fidelity profile trained on (Tables II/III are on default)"""
    randomise: bool = bounded(False, choices=(True, False))
    """train over randomised worlds (domain randomisation: each generation's episodes draw
    their physics and sensing from ``benchmark.sim.randomisation.Randomisation``, the same
    worlds for every candidate; validation stays on the profile); off for the paper's CMA-ES"""
    world: str = bounded("reference", choices=WORLDS)
    """where episodes play (``benchmark.skills.rollout.WORLDS``): ``reference`` (one ``World`` per
    episode, the shipped runs') or ``batched`` (a generation's episodes as the scenes of a
    ``BatchedWorld``, one scene per space: the same episodes bit for bit, so the same run, see
    docs/performance.md); not with ``randomise``, since a BatchedWorld has one
    parameter set"""

    def resolved(self) -> CmaesConfig:
        """This config with the per-skill step size filled in and every field checked."""
        check_ranges(self)
        if self.skill not in SKILLS:
            raise BadInput(f"unknown skill {self.skill!r}; choose one of {', '.join(SKILLS)}")
        if self.sigma0 is None and self.skill not in CMAES_SIGMA0:
            raise BadInput(f"the paper gives no step size for {self.skill}; pass --sigma0")
        if self.randomise and self.world != "reference":
            raise BadInput("--randomise needs --world reference: a BatchedWorld cannot randomise")
        sigma0 = CMAES_SIGMA0[self.skill] if self.sigma0 is None else self.sigma0
        episodes = self.episodes_per_candidate
        if episodes is None:
            episodes = self.tuned.get(self.skill, {}).get("episodes_per_candidate", EPISODES)
        return dataclasses.replace(self, sigma0=float(sigma0), episodes_per_candidate=episodes)


@dataclass(frozen=True)
class CmaesDrConfig(CmaesConfig):
    """CMA-ES over randomised worlds (``cmaes-dr``, ours): every field is a ``train cmaes-dr``
    flag."""

    family: ClassVar[str] = "cmaes-dr"

    randomise: bool = bounded(True, choices=(True, False))
    """train over randomised worlds: the robust variant's one change from CMA-ES"""
