"""CMA-ES linear policies (paper §III-C): the controller (``policy``, NumPy only) and its
trainer (``train``)."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from pathlib import Path

from baselines.cmaes.config import CMAES_SEARCH, CmaesConfig, CmaesDrConfig
from baselines.cmaes.policy import LinearPolicy, load_policy
from baselines.family import Family, RunRecord, robust_variant
from benchmark.core.errors import BadInput
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import LOG, POLICY, read_log_text


def make_cmaes(
    skill: str, policy: str | None = None, training_seed: int | None = None, *, root: Path, **_
):
    """A shipped policy by training seed (under ``root``), or a policy file."""
    path = learned_policy_file("cmaes", skill, POLICY, policy, training_seed, root)
    return load_policy(path, skill)


def describe_run(run: Path) -> RunRecord:
    """A CMA-ES run's record of itself: its policy's metadata (family, skill, seed, the training
    config) and the generations its log holds."""
    try:
        meta = json.loads((run / POLICY).read_text())["metadata"]
        generations = sum(1 for _ in csv.DictReader(io.StringIO(read_log_text(run))))
        config = meta["training_config"]
        return RunRecord(
            meta["family"], config["skill"], config["seed"], config, generations, "generations"
        )
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
        raise BadInput(f"{run}: not a finished CMA-ES run ({type(err).__name__}: {err})") from None


def generation_cost(config) -> float:
    """The episodes one generation plays: its candidates, each on its episodes."""
    return float(config["population"] * config["episodes_per_candidate"])


FAMILY = Family(
    name="cmaes",
    make=make_cmaes,
    about="CMA-ES linear policies (16 candidates x 1000 generations)",
    learned=True,
    takes_policy=True,
    config=CmaesConfig,
    trainer="baselines.cmaes.train:train_run",
    cores_per_run=2,
    shipped_files=(POLICY, LOG),
    policy_file=POLICY,
    describe_run=describe_run,
    budget_field="generations",
    unit_cost=generation_cost,
    search_space=CMAES_SEARCH,
)


def make_cmaes_dr(
    skill: str, policy: str | None = None, training_seed: int | None = None, *, root: Path, **_
):
    """A shipped robust policy by training seed (under ``root``), or a policy file."""
    path = learned_policy_file("cmaes-dr", skill, POLICY, policy, training_seed, root)
    return load_policy(path, skill)


DR_FAMILY = robust_variant(
    FAMILY,
    "cmaes-dr",
    make_cmaes_dr,
    "CMA-ES over randomised worlds (ours: domain randomisation, not in the paper)",
    CmaesDrConfig,
)
DR_FAMILY = dataclasses.replace(DR_FAMILY, search_space=None)  # it takes CMA-ES's tuned values

__all__ = ["DR_FAMILY", "FAMILY", "LinearPolicy", "load_policy", "make_cmaes", "make_cmaes_dr"]
