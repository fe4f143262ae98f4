"""The commands that play episodes outside the studies: one cell, an outside controller's
scorecard and the CI threshold check (the studies: ``benchmark/cli/studies.py``).

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from benchmark.cli.common import (
    CONTROLLER_HELP,
    UsageError,
    add_address,
    add_policy_args,
    add_profile,
    add_skill,
    add_workers,
    add_world,
    check_counts,
    check_writable_file,
    output_root,
)
from benchmark.core.paths import THRESHOLDS, results_dir, scratch_dir
from benchmark.core.progress import plural
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.sim.params import TABLE_PROFILES
from benchmark.skills import SKILLS


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from baselines.registry import is_outside
    from benchmark.protocol.harness import Cell, named_cell
    from benchmark.skills import skill_class
    from benchmark.skills.rollout import plays_batched
    from benchmark.studies.cells import play_into

    check_counts(args)
    check_writable_file(args.out, "--out")
    cell = Cell(args.skill, args.controller, args.profile, args.training_seed, args.policy)
    # a bad controller, option or policy fails here; an outside one's declared row names its file
    cell, controller = named_cell(cell)
    batches = plays_batched(controller) and getattr(
        skill_class(args.skill), "plays_on_batched_world", False
    )
    if args.world == "batched" and not batches:
        raise UsageError(
            f"--world batched: {args.controller} on {args.skill} plays on the reference worlds "
            "only (a controller with memory, or a skill without a BatchedWorld); use --world auto"
        )
    protocol = args.episodes == PROTOCOL_EPISODES and args.policy is None
    outside = is_outside(args.controller)
    if args.into_results and not (protocol and outside):
        raise UsageError(
            "--into-results contributes an outside controller's 500-episode run to results/; "
            "a registered controller's protocol run goes there already"
        )
    if protocol and outside and not args.into_results:
        root = scratch_dir() / "record"  # yours: the committed record is only read
    else:
        root = output_root(protocol)
    out = Path(args.out) if args.out else cell.episodes_path(root)
    print(play_into(cell, args.episodes, args.workers, out, args.world, controller))
    if not args.out and protocol and outside and not args.into_results:
        print(
            f"(an outside controller: written to your record, {root}/, which compare reads; "
            "--into-results contributes it to results/)"
        )
    if not args.out and not protocol:
        why = "a policy file" if args.policy else plural(args.episodes, "episode")
        print(
            f"({why}: not the {PROTOCOL_EPISODES}-episode protocol of a named cell, so written "
            f"to {scratch_dir()}/, not {results_dir()}/)"
        )


def _cmd_compare(args: argparse.Namespace) -> None:
    from benchmark.reports.scorecard import compare

    check_counts(args)
    path = compare(
        args.controller,
        args.skill,
        Path(args.record),
        name=args.name,
        episodes=args.episodes,
        workers=args.workers,
        profiles=tuple(dict.fromkeys(args.profile)),
        root=results_dir(),
        address=args.address,
    )
    print(path.read_text(), end="")  # the scorecard itself, then where it is
    print(f"wrote {path} and {path.with_suffix('.png')} (results/ was only read)")


def _cmd_check(args: argparse.Namespace) -> int:
    from benchmark.studies.check import run_check

    check_counts(args)
    out = partial(print, flush=True)  # each cell's line as it finishes, then the rest
    ok, rest = run_check(
        Path(args.thresholds),
        args.episodes,
        args.workers,
        root=results_dir(),
        out=out,
        address=args.address,
    )
    print("\n".join([*rest, "threshold check passed" if ok else "threshold check FAILED"]))
    return 0 if ok else 1


def add(sub: argparse._SubParsersAction) -> None:
    """The evaluation commands (long as a list is: one parser and its flags after another)."""
    p = sub.add_parser(
        "evaluate",
        help="run a (skill, controller) cell on the evaluation seeds",
        description="One cell on the evaluation seeds. 500 episodes of a registered cell write "
        "results/episodes/PROFILE/SKILL/CONTROLLER.csv; an outside controller's go to your "
        "record, scratch/record/ (--into-results: to results/); other runs to scratch/.",
    )
    add_skill(p)
    p.add_argument("--controller", required=True, help=CONTROLLER_HELP)
    add_profile(p)
    add_policy_args(p)
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes to run")
    add_workers(p)
    add_world(p)
    p.add_argument(
        "--out", default=None, help="CSV path (default: results/episodes/... or scratch/...)"
    )
    p.add_argument(
        "--into-results",
        action="store_true",
        help="an outside controller's 500-episode run into the committed results/ (a "
        "contribution to the record); by default it goes to your record, scratch/record/",
    )
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser(
        "compare",
        help="your controller against every shipped family, into a record of your own",
        description="Plays the controller on the evaluation episodes (default and reality-gap, "
        "or --profile's) into --record (default scratch/record/), then writes scorecard.{md,png} "
        "there and prints it: per run of every shipped family, the paired difference and "
        "McNemar; across runs, the mean difference with its interval over runs, the difference "
        "in time to success, and your rank. The committed results/ is only read.",
    )
    p.add_argument("--controller", required=True, help=CONTROLLER_HELP)
    p.add_argument(
        "--skill", nargs="+", required=True, choices=list(SKILLS), help="the skills to compare on"
    )
    p.add_argument("--record", default=str(scratch_dir() / "record"), help="your record's folder")
    p.add_argument("--name", default=None, help="its name in the scorecard (default: its own)")
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes per cell")
    p.add_argument(
        "--profile",
        nargs="+",
        choices=PROFILES,
        default=list(TABLE_PROFILES),
        help="the fidelity profiles to compare on (a family is compared where the record has "
        "its files)",
    )
    add_workers(p)
    add_address(p)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("check", help="fresh evaluations against results/thresholds.toml")
    p.add_argument("--thresholds", default=str(results_dir() / THRESHOLDS), help="thresholds file")
    p.add_argument("--episodes", type=int, default=200, help="evaluation episodes per cell")
    add_workers(p)
    add_address(p)
    p.set_defaults(func=_cmd_check)
