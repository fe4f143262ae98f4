"""The commands that play episodes: one cell, every cell, the perturbations, the ablation's runs
and the CI threshold check.

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
import shutil
import time
from functools import partial
from pathlib import Path

from benchmark.cli.common import (
    CONTROLLER_HELP,
    UsageError,
    add_address,
    add_policy_args,
    add_profile,
    add_protocol_episodes,
    add_skill,
    add_workers,
    add_world,
    check_counts,
    check_writable_file,
    output_root,
    plural,
    run_available,
    run_cell,
    run_cells,
)
from benchmark.cli.reports import write_figures, write_tables
from benchmark.core.paths import THRESHOLDS, results_dir, scratch_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.sim.params import TABLE_PROFILES
from benchmark.skills import SKILLS


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from baselines.registry import is_outside
    from benchmark.protocol.harness import Cell, named_cell
    from benchmark.skills import skill_class
    from benchmark.skills.rollout import plays_batched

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
    print(run_cell(cell, args.episodes, args.workers, out, args.world, controller))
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


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from benchmark.protocol.provenance import git_state, write_metadata
    from benchmark.protocol.record import Record
    from benchmark.protocol.reproduce import planned_cells
    from benchmark.reports.notebook import run_notebook

    check_counts(args)
    git = git_state()  # before this run rewrites anything
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol, plural(args.episodes, "episode"))
    if not protocol:  # a folder of its own, made anew: a user's other scratch files stay out
        root = root / f"reproduce-{plural(args.episodes, 'episode').replace(' ', '-')}"
        shutil.rmtree(root / "episodes", ignore_errors=True)
    cells, skipped = planned_cells(results_dir(), root)  # refused before anything plays
    for line in skipped:
        print(line)
    start = time.perf_counter()
    run_cells(cells, args.episodes, args.workers, root, args.world, args.address)
    record = Record.load(root)
    write_tables(record)
    write_figures(record, renders=not args.no_renders)
    if root == results_dir() and (notebook := run_notebook(results_dir().parent)) is not None:
        print(f"wrote {notebook}")  # what the notebook shows is the record's
    wall = time.perf_counter() - start
    print(f"wrote {write_metadata(root, {'reproduce-tables': wall}, git)}")
    print(f"reproduce-tables took {wall:.1f} s")


def _cmd_perturbations(args: argparse.Namespace) -> None:
    from benchmark.protocol.record import Record
    from benchmark.protocol.reproduce import perturbation_cells
    from benchmark.reports.transfer import perturbation_figure

    check_counts(args)
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol, plural(args.episodes, "episode"))
    start = time.perf_counter()
    cells = perturbation_cells(results_dir())
    if args.family:
        known = {c.controller for c, _ in cells}
        unknown = sorted(set(args.family) - known)
        if unknown:
            raise UsageError(f"--family {', '.join(unknown)}: no such controller has cells")
        cells = [(c, why) for c, why in cells if c.controller in args.family]
    run_available(cells, args.episodes, args.workers, root, args.address, args.missing)
    if protocol:
        record = Record.load(root)
        write_tables(record)
        print(f"wrote {perturbation_figure(record, root / 'fig_perturbations.png')}")
    print(f"perturbations took {time.perf_counter() - start:.1f} s")


def _cmd_check(args: argparse.Namespace) -> int:
    from benchmark.reports.check import run_check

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

    p = sub.add_parser(
        "reproduce-tables",
        help="evaluate every available cell, then write the tables and figures",
    )
    add_protocol_episodes(p, "episodes per cell", "")
    add_workers(p)
    add_world(p)
    add_address(p)
    p.add_argument("--no-renders", action="store_true", help="skip the episode renderings")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser(
        "perturbations",
        help="every cell with one reality-gap perturbation at a time (what breaks each one)",
        description="Evaluates every available cell on gap-vision, gap-latency, gap-ball, "
        "gap-accel, gap-dribbler, gap-kick and gap-loss (each `default` with one reality-gap "
        "change), then writes results/perturbations.{csv,md} and fig_perturbations.png.",
    )
    add_protocol_episodes(p, "episodes per cell", " and no table")
    add_workers(p)
    add_address(p)
    p.add_argument(
        "--family",
        action="append",
        metavar="NAME",
        help="only this controller's cells (repeatable; e.g. a newly shipped family); the "
        "tables are still written from every cell's file",
    )
    p.add_argument(
        "--missing",
        action="store_true",
        help="only the cells without a per-episode file yet (newly shipped runs; a cell's "
        "file depends on its policy and seeds alone, so the others would come out the same)",
    )
    p.set_defaults(func=_cmd_perturbations)

    p = sub.add_parser("check", help="fresh evaluations against results/thresholds.toml")
    p.add_argument("--thresholds", default=str(results_dir() / THRESHOLDS), help="thresholds file")
    p.add_argument("--episodes", type=int, default=200, help="evaluation episodes per cell")
    add_workers(p)
    add_address(p)
    p.set_defaults(func=_cmd_check)
