"""The commands that train and ship: one run, a sweep of runs, the hand-coded threshold sweep, and
the list of families.

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from benchmark.cli.common import (
    Parser,
    UsageError,
    add_skill,
    add_workers,
    check_counts,
    check_writable_folder,
    output_root,
)
from benchmark.core.locks import SHIP_LOCK, record_lock
from benchmark.core.paths import results_dir, runs_dir
from benchmark.core.progress import plural

TABLE_FILES = ("table2_success.md", "table3_time.md", "table_reality_gap.md")


def _cmd_tune(args: argparse.Namespace) -> None:
    from baselines.handcoded.tune import SweepConfig, candidates, threshold_sweep
    from benchmark.core.paths import ROBUST_PARAMS, ROBUST_SWEEP, TUNED_PARAMS, TUNING_SWEEP
    from benchmark.core.progress import Progress

    check_counts(args)
    config = SweepConfig(episodes=args.episodes, randomise=args.robust)
    record, params = (ROBUST_SWEEP, ROBUST_PARAMS) if args.robust else (TUNING_SWEEP, TUNED_PARAMS)
    root = output_root(args.episodes == SweepConfig().episodes)
    sweep_path, params_path = root / record, root / params
    if args.out:  # a sweep's run folder: shipped into results/ as its own step
        check_writable_folder(Path(args.out), "--out")
        sweep_path, params_path = (
            Path(args.out) / TUNING_SWEEP.name,
            Path(args.out) / TUNED_PARAMS.name,
        )
    total = len(list(candidates(config)))
    progress = Progress(total, "tune-handcoded", unit="candidates", piped_lines=True)
    choice, rows = threshold_sweep(
        config, args.workers, sweep_path=sweep_path, params_path=params_path, progress=progress
    )
    progress.close()
    print(
        f"{len(rows)} candidates x {config.episodes} tuning episodes; "
        f"chosen #{choice['candidate']}: {choice['tuning_successes']}/{config.episodes}, "
        f"{choice['tuning_mean_time_s']} s"
    )
    print(choice["params"])
    print(f"wrote {sweep_path}\nwrote {params_path}")


def _cmd_train(args: argparse.Namespace) -> None:
    from baselines.registry import family
    from benchmark.core.config import config_overrides
    from benchmark.core.paths import run_dir
    from benchmark.core.workers import exit_with_parent

    if args.parent is not None:  # a sweep's run: killing the sweep must not leave it training
        exit_with_parent(args.parent)
    fam = family(args.family)
    config = fam.config(**config_overrides(args, fam.config)).resolved()  # bad flags fail fast
    run = Path(args.out) if args.out else run_dir(fam.name, config.skill, config.seed, runs_dir())
    check_writable_folder(run, "--out")
    workers = getattr(args, "workers", 1)
    if workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    tensorboard = getattr(args, "tensorboard", None)
    tensorboard = Path(tensorboard) if tensorboard else None
    if tensorboard is not None:
        check_writable_folder(tensorboard, "--tensorboard")
    print(fam.train(config, run, resume=args.resume, workers=workers, tensorboard=tensorboard))
    extra = f" --run {run}" if args.out else ""
    if _differs_from_protocol(fam, config):
        extra += " --allow-short"  # not the protocol's config: ship refuses it without
    print(
        f"ship it with: python -m benchmark ship {fam.name} --skill {config.skill} "
        f"--seed {config.seed}{extra}"
    )


def _differs_from_protocol(fam, config) -> bool:
    import dataclasses

    from benchmark.protocol.shipping import protocol_differences

    return bool(protocol_differences(fam, config.skill, config.seed, dataclasses.asdict(config)))


def _cmd_ship(args: argparse.Namespace) -> None:
    from baselines.registry import family
    from benchmark.core.paths import policy_dir, run_dir
    from benchmark.protocol.shipping import policies_budget, ship_run
    from benchmark.training.runs import SHIPPED

    fam = family(args.family)
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    run = Path(args.run) if args.run else run_dir(fam.name, args.skill, args.seed, runs_dir())
    dest = policy_dir(fam.name, args.skill, args.seed, results_dir())
    allow_short = args.allow_short
    with record_lock(runs_dir() / SHIP_LOCK):  # one ship of the record at a time
        budget = policies_budget(results_dir())
        written = ship_run(
            fam, run, dest, args.skill, args.seed, args.force, allow_short, budget=budget
        )
        for path in written:
            print(f"wrote {path}")
        if args.no_cells:
            return
        if not json.loads((dest / SHIPPED).read_text()).get("protocol", True):
            print("not played: a run that is not the protocol's has no cells of the record")
            return
        publish_shipped([(fam.name, args.skill, args.seed)], args.workers)


def publish_shipped(runs: list[tuple[str, str, int]], workers: int) -> None:
    """Play each newly shipped run's own cells on the protocol (``run_cells``), record it in
    metadata.json, then write the tables, figures and the check's floors once."""
    from benchmark.cli.reports import write_figures, write_tables
    from benchmark.core.atomic import write_text_atomic
    from benchmark.protocol.provenance import METADATA
    from benchmark.protocol.record import Record
    from benchmark.protocol.run_cells import play_run_cells, record_shipped_run
    from benchmark.reports.curves import write_curves
    from benchmark.reports.figures import learned_rendering
    from benchmark.reports.notebook import run_notebook
    from benchmark.reports.thresholds import thresholds_text
    from benchmark.reports.transfer import perturbation_figure

    if not runs:
        return
    if not (results_dir() / METADATA).is_file():
        print(
            f"not played: {results_dir()} holds no {METADATA} (the record reproduce-tables "
            "writes); the shipped runs' cells wait for make reproduce-tables"
        )
        return
    start = time.perf_counter()
    played = 0
    for name, skill, seed in runs:
        play_run_cells(name, skill, seed, results_dir(), workers)
        print(f"wrote {record_shipped_run(name, skill, seed, results_dir())}")
        if seed == 1:  # the record's rendering of this family and skill is its seed 1 run's
            print(f"wrote {learned_rendering(results_dir(), name, skill)}")
        played += 1
    if played:
        record = Record.load(results_dir())  # after the cells it plays: the record they make
        write_tables(record)
        write_figures(record, renders=False)
        for path in write_curves(record):  # Fig. 4 gathers the shipped runs' curves
            print(f"wrote {path}")
        floors = results_dir() / "thresholds.toml"  # the check's floors follow the new cells
        write_text_atomic(floors, thresholds_text(record))
        print(f"wrote {floors}")
        notebook = run_notebook(results_dir().parent)
        print(
            f"wrote {notebook}" if notebook else "notebook not run (pip install -e '.[notebook]')"
        )
        print(f"wrote {perturbation_figure(record, results_dir() / 'fig_perturbations.png')}")
    wall = time.perf_counter() - start
    print(f"played the cells of {plural(played, 'shipped run')} in {wall:.0f} s")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from benchmark.core.paths import repository_root
    from benchmark.protocol.plans import Plan, load_plan
    from benchmark.protocol.sweep import dry_run, ship_finished, sweep

    plan = load_plan(Path(args.plan)) if args.plan else Plan()
    if args.family:
        if args.plan:
            raise UsageError("give --plan or --family, not both")
        plan = Plan(name=f"protocol-{args.family}", families=(args.family,), tuning=False)
    if args.slots is not None and args.slots < 1:
        raise UsageError(f"--slots must be >= 1, got {args.slots}")
    if args.ship and args.ship_only:
        raise UsageError("give --ship (train, then ship) or --ship-only, not both")
    if args.address is not None and args.backend != "ray":
        raise UsageError("--address is a Ray cluster's: it needs --backend ray")
    if args.ship_only and (args.slots is not None or args.backend != "local"):
        raise UsageError("--ship-only trains nothing: --slots and --backend do not apply")
    if args.dry_run:
        if args.ship or args.ship_only:
            raise UsageError("--dry-run trains and ships nothing: drop --ship / --ship-only")
        print("\n".join(dry_run(plan, repository_root(), args.slots)))
        return 0
    failed = []
    if not args.ship_only:
        start = time.perf_counter()
        results = sweep(plan, repository_root(), args.backend, args.address, args.slots)
        failed = [f"{run.label} ({r['error']})" for run, r in results if r["status"] == "failed"]
        print(f"sweep {plan.name} took {time.perf_counter() - start:.0f} s")
    if args.ship or args.ship_only:
        shipped: list[tuple[str, str, int]] = []
        with record_lock(runs_dir() / SHIP_LOCK):  # one ship of the record at a time
            failed += ship_finished(plan, repository_root(), shipped=shipped)
            publish_shipped(shipped, workers=2)
    for line in failed:
        print(f"error: {line}", file=sys.stderr)
    return 1 if failed else 0


def _cmd_families(args: argparse.Namespace) -> None:
    from baselines.registry import families

    for fam in families():
        if not args.learned or fam.trains:  # --learned: the families make train trains
            print(fam.name)


def _cmd_tune_family(args: argparse.Namespace) -> None:
    from benchmark.core.paths import repository_root
    from benchmark.protocol.tuning import tune
    from benchmark.protocol.tuning_ledger import ledger_path
    from benchmark.reports.tuning import write_tuning_table

    if args.trials < 1 or (args.steps is not None and args.steps < 1):
        raise UsageError("--trials and --steps must be >= 1")
    (csv_path,) = tune(args.family, args.skill, repository_root(), args.trials, args.steps)
    print(f"wrote {ledger_path(csv_path)}\nwrote {csv_path}\nwrote {write_tuning_table(csv_path)}")


def add(sub: argparse._SubParsersAction) -> None:
    """The training commands: one function on purpose, long as a list is (one parser and its
    flags after another)."""
    p = sub.add_parser(
        "tune",
        help="tune a learned family's open values on a skill (Optuna; equal effort per family)",
        description="Trials of the family's declared search space (TPE, median pruning on the "
        "validation curve; a space of a few choices, CMA-ES's, as a grid), stored in SQLite "
        "under runs/tuning/ (resumed after a kill, shareable by two processes), then "
        "results/tuning/FAMILY/SKILL.{csv,md}; other trials or steps than the protocol's (12, "
        "a quarter of the budget) write to scratch/.",
    )
    p.add_argument("family", help="a learned family with a search space (ddpg, td3, sac, cmaes)")
    add_skill(p)
    p.add_argument("--trials", type=int, default=12, help="finished trials (default 12)")
    p.add_argument(
        "--steps",
        type=int,
        default=None,
        help="a trial's budget, in steps (CMA-ES: generations; default: a quarter of the budget)",
    )
    p.set_defaults(func=_cmd_tune_family)

    p = sub.add_parser("tune-handcoded", help="the threshold sweep behind handcoded-tuned")
    p.add_argument(
        "--episodes",
        type=int,
        default=200,
        help="tuning episodes per candidate; anything but 200 writes to scratch/",
    )
    add_workers(p)
    p.add_argument("--out", default=None, help="write both files into this folder instead")
    p.add_argument(
        "--robust",
        action="store_true",
        help="score over randomised worlds: handcoded-robust (results/policies/handcoded-robust/)",
    )
    p.set_defaults(func=_cmd_tune)

    p = sub.add_parser("train", help="train a learned family into a run folder (runs/...)")
    sub_families = p.add_subparsers(dest="family", required=True, parser_class=Parser)
    from baselines.registry import learned_families
    from benchmark.core.config import add_config_args

    for fam in learned_families():
        q = sub_families.add_parser(
            fam.name,
            help=fam.about,
            description=f"{fam.about}; every flag defaults to the paper's setting or ours.",
        )
        add_skill(q)
        add_config_args(q, fam.config, skip=("skill",))
        q.add_argument("--resume", action="store_true", help="continue from the checkpoint")
        q.add_argument(
            "--parent",
            type=int,
            default=None,
            metavar="PID",
            help="end the run within a second of process PID's end (a sweep passes its own)",
        )
        q.add_argument(
            "--out", default=None, help=f"run folder (default: runs/{fam.name}/SKILL/seedK)"
        )
        if fam.cores_per_run > 1:
            q.add_argument(
                "--workers", type=int, default=fam.cores_per_run, help="worker processes"
            )
        if fam.tracks:
            q.add_argument(
                "--tensorboard",
                default=None,
                metavar="DIR",
                help="log the run to TensorBoard in DIR (pip install -e '.[tensorboard]')",
            )
        q.set_defaults(func=_cmd_train)

    learned = [f.name for f in learned_families()]

    p = sub.add_parser("ship", help="copy a finished training run into results/policies/")
    p.add_argument("family", choices=learned, help="the learned family")
    add_skill(p)
    p.add_argument("--seed", type=int, required=True, help="the run's training seed")
    p.add_argument("--run", default=None, help="run folder (default: runs/FAMILY/SKILL/seedK)")
    p.add_argument("--force", action="store_true", help="replace an already shipped run")
    p.add_argument(
        "--allow-short",
        action="store_true",
        help="ship a run whose config is not the protocol's (every table marks its cells)",
    )
    p.add_argument(
        "--no-cells",
        action="store_true",
        help="copy the run only; its cells wait for reproduce-tables (check fails until then)",
    )
    add_workers(p)
    p.set_defaults(func=_cmd_ship)

    p = sub.add_parser(
        "sweep",
        help="train a plan of runs (default: the protocol) on a local pool or a Ray cluster",
        description="Trains every run of the plan not yet finished (resuming interrupted ones) "
        "into runs/; default plan: every registered learned family x its skills x seeds 1-5 "
        "(cmaes-dr and TD3's attack runs 1-3). "
        "Nothing is shipped unless --ship.",
    )
    p.add_argument("--plan", default=None, help="a plan file (TOML); default: the protocol")
    p.add_argument("--family", default=None, help="the protocol of one family only")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="where runs go")
    p.add_argument("--address", default=None, help="a Ray cluster's address (--backend ray)")
    p.add_argument("--slots", type=int, default=None, help="runs at once (local; default: cores)")
    p.add_argument("--ship", action="store_true", help="then ship the finished protocol runs")
    p.add_argument("--ship-only", action="store_true", help="ship the finished runs, train none")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the runs, their folders and what each would do, and the slots; train nothing",
    )
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("families", help="the registered controller families, one per line")
    p.add_argument(
        "--learned", action="store_true", help="the learned families that train runs of their own"
    )
    p.set_defaults(func=_cmd_families)
