"""The commands that write tables, figures and renderings from results/ (and the demonstrations a
trainer starts from).

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from benchmark.cli.common import (
    CONTROLLER_HELP,
    UsageError,
    add_policy_args,
    add_profile,
    add_skill,
    check_writable_file,
)
from benchmark.core.paths import results_dir
from benchmark.core.progress import plural

if TYPE_CHECKING:
    from benchmark.protocol.record import Record

TABLE_FILES = ("table2_success.md", "table3_time.md", "table_reality_gap.md")


def write_tables(record: Record) -> None:
    """Every study's tables from the record (and, for the record's own, the docs' quotes)."""
    from benchmark.studies.steps import write_tables

    own = record.root.resolve() == results_dir().resolve()
    for path in write_tables(record, results_dir().parent if own else None):
        print(f"wrote {path}")


def write_figures(record: Record, renders: bool) -> None:
    from benchmark.studies.steps import paper_figures

    for path in paper_figures(record, renders):
        print(f"wrote {path}")


def _cmd_tables(args: argparse.Namespace) -> None:
    from benchmark.protocol.record import Record

    write_tables(Record.load(results_dir()))
    for name in TABLE_FILES:
        print(Path(results_dir(), name).read_text())


def _cmd_figures(args: argparse.Namespace) -> None:
    from benchmark.protocol.record import Record

    write_figures(Record.load(results_dir()), renders=not args.no_renders)


def _cmd_curves(args: argparse.Namespace) -> None:
    from benchmark.protocol.record import Record
    from benchmark.reports.curves import write_curves

    for path in write_curves(Record.load(results_dir())):
        print(f"wrote {path}")


def _cmd_table1(args: argparse.Namespace) -> None:
    from benchmark.reports.report import write_table1

    for path in write_table1(results_dir()):
        print(f"wrote {path}")
        if path.suffix == ".md":
            print(path.read_text())


def _cmd_render(args: argparse.Namespace) -> None:
    from benchmark.reports.render_episode import render_episode

    if args.png is None and args.gif is None:
        raise UsageError("give --png and/or --gif")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    if args.frame_every < 1:
        raise UsageError(f"--frame-every must be >= 1, got {args.frame_every}")
    check_writable_file(args.png, "--png")
    check_writable_file(args.gif, "--gif")
    print(
        render_episode(
            skill=args.skill,
            controller=args.controller,
            profile=args.profile,
            seed=args.seed,
            png=args.png,
            gif=args.gif,
            frame_every=args.frame_every,
            policy=args.policy,
            training_seed=args.training_seed,
        )
    )


def _cmd_demos(args: argparse.Namespace) -> None:
    from benchmark.skills.demonstrations import generate_demonstrations, save_demonstrations

    check_writable_file(args.out, "--out")
    demos = generate_demonstrations(args.skill, args.transitions, args.profile)
    save_demonstrations(demos, args.out)
    cut = ", and one cut at the budget" if demos.cut else ""
    print(
        f"{plural(len(demos), 'transition')}: {plural(demos.episodes, 'complete episode')} "
        f"({demos.successes} successful){cut} -> {args.out}"
    )


def _cmd_thresholds(args: argparse.Namespace) -> None:
    from benchmark.core.atomic import write_text_atomic
    from benchmark.protocol.record import Record
    from benchmark.reports.thresholds import thresholds_text

    path = results_dir() / "thresholds.toml"
    write_text_atomic(path, thresholds_text(Record.load(results_dir())))
    print(f"wrote {path}")


def _cmd_budget_study(args: argparse.Namespace) -> None:
    from benchmark.core.paths import repository_root
    from benchmark.reports.budget_study import write_study

    for path in write_study(results_dir(), repository_root() if args.collect else None):
        print(f"wrote {path}")


# The commands that take no flag of their own: (command, help, description, handler).
_PLAIN = (
    (
        "thresholds",
        "the check's floors, from the committed per-episode files under one rule",
        "Writes results/thresholds.toml: a floor for every default cell whose first 200 "
        "episodes succeed at least 0.10 of the time (reports/thresholds.py states the rule).",
        _cmd_thresholds,
    ),
    (
        "tables",
        "every table (Tables II and III, the reality gap, every study's) from the record",
        "Writes every study's tables (results/table2_success.{csv,md}, "
        "results/table3_time.{csv,md}, results/table_reality_gap.{csv,md} and the rest) from "
        "the committed per-episode files and shipped runs only, then the docs' quoted blocks.",
        _cmd_tables,
    ),
    (
        "curves",
        "Fig. 4 from the shipped runs' validation curves (each snapshot, 200 episodes)",
        "Writes results/fig4_training_curves.{csv,png} from each shipped run's "
        "validation.json (every snapshot on the 200 validation episodes, as it trained).",
        _cmd_curves,
    ),
    (
        "table1",
        "the DDPG hyperparameters as the paper's Table I",
        "Prints the per-skill DDPG configs and writes results/table1_hyperparameters.{csv,md}.",
        _cmd_table1,
    ),
)


def add(sub: argparse._SubParsersAction) -> None:
    """The reports commands."""
    p = sub.add_parser(
        "budget-study",
        help="the budget study's table and figure, and the budget it sets per skill",
        description="Writes results/budget_study.{md,png} from results/budget_study.csv; "
        "--collect first adds the study's finished runs under runs/ to the CSV (the plan: "
        "benchmark/protocol/plans/budget-study.toml).",
    )
    p.add_argument(
        "--collect", action="store_true", help="add the finished runs under runs/ to the CSV"
    )
    p.set_defaults(func=_cmd_budget_study)
    for name, help_text, description, handler in _PLAIN:
        sub.add_parser(name, help=help_text, description=description).set_defaults(func=handler)

    p = sub.add_parser("figures", help="Fig. 5, the CMA-ES training curves and the renderings")
    p.add_argument("--no-renders", action="store_true", help="skip the episode renderings")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("render", help="images and an animation of one episode")
    add_skill(p)
    p.add_argument("--controller", default="handcoded", help=CONTROLLER_HELP)
    add_policy_args(p)
    add_profile(p)
    p.add_argument("--seed", type=int, default=0, help="the episode's seed (>= 0)")
    p.add_argument("--png", default=None, help="where to write the start-and-end image")
    p.add_argument("--gif", default=None, help="where to write the animation")
    p.add_argument("--frame-every", type=int, default=2, help="keep every n-th control step")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("demos", help="generate the demonstration transitions (npz)")
    add_skill(p, choices=("go-to-ball", "turn-and-shoot"))
    p.add_argument("--transitions", type=int, default=10_000, help="transitions to record")
    add_profile(p)
    p.add_argument("--out", required=True, help="the .npz file to write")
    p.set_defaults(func=_cmd_demos)
