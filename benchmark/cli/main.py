"""python -m benchmark / ssl-bench: the SSL primitive-skills benchmark's command line.

Bad input (a flag, a file, a name) is reported as one line on stderr with exit status 2 and
writes no file; any other error is a bug and shows its traceback. Per-episode files of the
full protocol (500 episodes on the evaluation seeds) go to results/; any other run goes to
scratch/ and says so.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

# The heavier modules (the harness, matplotlib, torch in a trainer) are imported by the command
# that needs them, so that `--help` and quick commands start fast.
from benchmark.core.errors import BadInput
from benchmark.core.paths import RESULTS_DIR, SCRATCH_DIR, THRESHOLDS_PATH
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS

UsageError = BadInput  # the command line's own input checks
TABLE_FILES = ("table2_success.md", "table3_time.md", "table_reality_gap.md")


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _check_writable_file(path: str | None, flag: str) -> None:
    """A file the command will write: not a folder, and its parent not a file."""
    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{flag} {path} is a folder; give a file name")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{flag} {path}: {parent} is not a folder")
            break


def _check_writable_folder(path: Path, flag: str) -> None:
    """A folder the command will create or fill: not a file, and no file above it."""
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise UsageError(f"{flag} {path}: {p} is not a folder")
            break


def _check_counts(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")


# -- evaluation --------------------------------------------------------------------------------


def _run_cell(cell, episodes: int, workers: int, out: Path, world: str = "auto") -> str:
    """Evaluate one cell, write its per-episode file, and say how it went."""
    from benchmark.protocol.harness import evaluate, write_records
    from benchmark.skills.rollout import summary

    start = time.perf_counter()
    records = evaluate(cell, episodes, workers, world=world)
    wall = time.perf_counter() - start
    write_records(records, out)
    n, k, mean_time = summary(records)
    timing = "no success" if k == 0 else f"mean time to success {mean_time:.2f} s"
    return (
        f"{cell.profile}/{cell.skill}/{cell.name}: success {k}/{n} = {k / n:.3f}, {timing}; "
        f"{_plural(n, 'episode')} in {wall:.1f} s ({n / wall:.0f} episodes/s, "
        f"{_plural(workers, 'worker')}) -> {out}"
    )


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from benchmark.protocol.harness import Cell, make_cell_controller

    _check_counts(args)
    _check_writable_file(args.out, "--out")
    cell = Cell(args.skill, args.controller, args.profile, args.training_seed, args.policy)
    make_cell_controller(cell)  # a bad controller, option or policy fails before any work
    protocol = args.episodes == PROTOCOL_EPISODES and args.policy is None
    if args.out:
        out = Path(args.out)
    elif protocol:
        out = cell.episodes_path(RESULTS_DIR)
    else:
        out = cell.episodes_path(SCRATCH_DIR)
    print(_run_cell(cell, args.episodes, args.workers, out, args.world))
    if not args.out and not protocol:
        why = "a policy file" if args.policy else _plural(args.episodes, "episode")
        print(
            f"({why}: not the {PROTOCOL_EPISODES}-episode protocol of a named cell, so written "
            f"to {SCRATCH_DIR}/, not {RESULTS_DIR}/)"
        )


def _write_tables(root: Path) -> None:
    from benchmark.reports.report import write_tables

    for path in write_tables(root):
        print(f"wrote {path}")


def _write_figures(root: Path, renders: bool) -> None:
    from benchmark.reports.figures import fig5_goal_line, renderings, training_figures

    print(f"wrote {fig5_goal_line(root)}")
    for path in training_figures(root):
        print(f"wrote {path}")
    if renders:
        for path in renderings(root):
            print(f"wrote {path}")


def _cmd_tables(args: argparse.Namespace) -> None:
    _write_tables(RESULTS_DIR)
    for name in TABLE_FILES:
        print(Path(RESULTS_DIR, name).read_text())


def _cmd_figures(args: argparse.Namespace) -> None:
    _write_figures(RESULTS_DIR, renders=not args.no_renders)


def _cmd_check(args: argparse.Namespace) -> int:
    from benchmark.reports.check import run_check

    _check_counts(args)
    ok, lines = run_check(Path(args.thresholds), args.episodes, args.workers)
    print("\n".join(lines))
    print("threshold check passed" if ok else "threshold check FAILED")
    return 0 if ok else 1


def _cmd_tune(args: argparse.Namespace) -> None:
    from baselines.handcoded.tune import SweepConfig, candidates, sweep
    from benchmark.core.paths import (
        ROBUST_PARAMS_PATH,
        ROBUST_SWEEP_PATH,
        SWEEP_PATH,
        TUNED_PARAMS_PATH,
    )
    from benchmark.core.progress import Progress

    _check_counts(args)
    config = SweepConfig(episodes=args.episodes, randomise=args.robust)
    record, params = (
        (ROBUST_SWEEP_PATH, ROBUST_PARAMS_PATH) if args.robust else (SWEEP_PATH, TUNED_PARAMS_PATH)
    )
    protocol = args.episodes == SweepConfig().episodes
    root = RESULTS_DIR if protocol else SCRATCH_DIR
    sweep_path = root / record.relative_to(RESULTS_DIR)
    params_path = root / params.relative_to(RESULTS_DIR)
    if args.out:  # a sweep's run folder: shipped into results/ as its own step
        _check_writable_folder(Path(args.out), "--out")
        sweep_path, params_path = (
            Path(args.out) / SWEEP_PATH.name,
            Path(args.out) / TUNED_PARAMS_PATH.name,
        )
    total = len(list(candidates(config)))
    progress = Progress(total, "tune-handcoded", unit="candidates", piped_lines=True)
    choice, rows = sweep(config, args.workers, sweep_path, params_path, progress=progress)
    progress.close()
    print(
        f"{len(rows)} candidates x {config.episodes} tuning episodes; "
        f"chosen #{choice['candidate']}: {choice['tuning_successes']}/{config.episodes}, "
        f"{choice['tuning_mean_time_s']} s"
    )
    print(choice["params"])
    print(f"wrote {sweep_path}\nwrote {params_path}")


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from benchmark.protocol.provenance import git_state, write_metadata
    from benchmark.protocol.reproduce import available_cells, stale_episode_files

    _check_counts(args)
    git = git_state()  # before this run rewrites anything
    protocol = args.episodes == PROTOCOL_EPISODES
    root = RESULTS_DIR if protocol else SCRATCH_DIR
    if not protocol:
        print(f"{args.episodes} episodes is not the protocol: everything goes to {root}/")
    start = time.perf_counter()
    written = []
    for cell, why_not in available_cells(RESULTS_DIR):
        if why_not:
            print(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
            continue
        out = cell.episodes_path(root)
        print(_run_cell(cell, args.episodes, args.workers, out, args.world))
        written.append(out)
    stale = stale_episode_files(root, written)
    if stale:
        raise UsageError(
            f"tables not written: {', '.join(map(str, stale))} "
            "were not rebuilt by this run (their controller or policy is gone); "
            "delete them or restore what they came from"
        )
    _write_tables(root)
    _write_figures(root, renders=not args.no_renders)
    wall = time.perf_counter() - start
    print(f"wrote {write_metadata(root, {'reproduce-tables': wall}, git)}")
    print(f"reproduce-tables took {wall:.1f} s")


# -- rendering and demonstrations --------------------------------------------------------------


def _cmd_render(args: argparse.Namespace) -> None:
    from benchmark.reports.render_episode import render_episode

    if args.png is None and args.gif is None:
        raise UsageError("give --png and/or --gif")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    if args.frame_every < 1:
        raise UsageError(f"--frame-every must be >= 1, got {args.frame_every}")
    _check_writable_file(args.png, "--png")
    _check_writable_file(args.gif, "--gif")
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

    _check_writable_file(args.out, "--out")
    demos = generate_demonstrations(args.skill, args.transitions, args.profile)
    save_demonstrations(demos, args.out)
    cut = ", and one cut at the budget" if demos.cut else ""
    print(
        f"{_plural(len(demos), 'transition')}: {_plural(demos.episodes, 'complete episode')} "
        f"({demos.successes} successful){cut} -> {args.out}"
    )


def _cmd_bench_sim(args: argparse.Namespace) -> None:
    from benchmark.bench.simulator import run_bench

    if args.steps < 1 or args.envs < 1:
        raise UsageError("--steps and --envs must be >= 1")
    print(run_bench(n_steps=args.steps, n_envs=args.envs))


def _cmd_bench_train(args: argparse.Namespace) -> None:
    if args.steps < 100:
        raise UsageError(f"--steps must be >= 100, got {args.steps}")
    from benchmark.bench.training import run_bench_train

    print(run_bench_train(args.steps))


def _cmd_bench_sweep(args: argparse.Namespace) -> None:
    if args.runs < 1 or args.steps < 100:
        raise UsageError("--runs must be >= 1 and --steps >= 100")
    from benchmark.bench.sweep import run_bench_sweep

    print(run_bench_sweep(args.runs, args.steps))


def _cmd_bench_world(args: argparse.Namespace) -> None:
    from benchmark.bench.world import batchable_skills, run_bench_world
    from benchmark.protocol.reproduce import available_cells

    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    skills = batchable_skills()
    cells = [
        c
        for c, why_not in available_cells(RESULTS_DIR)
        if why_not is None
        and c.skill in skills
        and c.profile == args.profile
        and (not args.controller or c.controller in args.controller)
    ]
    if not cells:
        raise UsageError("no available cell of a skill a BatchedWorld runs matches")
    print(run_bench_world(cells, args.episodes))


# -- training ----------------------------------------------------------------------------------


def _cmd_train(args: argparse.Namespace) -> None:
    from baselines.registry import family
    from benchmark.core.config import config_overrides
    from benchmark.core.paths import run_dir

    fam = family(args.family)
    config = fam.config(**config_overrides(args, fam.config)).resolved()  # bad flags fail fast
    run = Path(args.out) if args.out else run_dir(fam.name, config.skill, config.seed)
    _check_writable_folder(run, "--out")
    workers = getattr(args, "workers", 1)
    if workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    print(fam.train(config, run, resume=args.resume, workers=workers))
    extra = f" --run {run}" if args.out else ""
    print(
        f"ship it with: python -m benchmark ship {fam.name} --skill {config.skill} "
        f"--seed {config.seed}{extra}"
    )


def _cmd_ship(args: argparse.Namespace) -> None:
    from baselines.registry import family
    from benchmark.core.paths import policy_dir, run_dir
    from benchmark.protocol.shipping import ship_run
    from benchmark.training.runs import CONFIG

    fam = family(args.family)
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    run = Path(args.run) if args.run else run_dir(fam.name, args.skill, args.seed)
    dest = policy_dir(fam.name, args.skill, args.seed)
    allow_short = args.allow_short
    if args.ablation:
        from benchmark.reports.ablation import ABLATION_DIR, SKILL, VARIANTS, variant_name

        config = run / CONFIG
        kick = json.loads(config.read_text()).get("kick") if config.is_file() else None
        if args.skill != SKILL or (fam.name, kick) not in VARIANTS:
            raise UsageError(f"--ablation: the ablation holds {SKILL} ddpg/td3 runs only")
        dest = RESULTS_DIR / ABLATION_DIR / variant_name(fam.name, kick) / f"seed{args.seed}"
        allow_short = True  # the ablation's budget is its own, not the protocol's
    written = ship_run(fam, run, dest, args.skill, args.seed, args.force, allow_short)
    for path in written:
        print(f"wrote {path}")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from benchmark.core.paths import ROOT
    from benchmark.protocol.sweep import Plan, load_plan, ship_finished, sweep

    plan = load_plan(Path(args.plan)) if args.plan else Plan()
    if args.family:
        if args.plan:
            raise UsageError("give --plan or --family, not both")
        plan = Plan(name=f"protocol-{args.family}", families=(args.family,), tuning=False)
    if args.slots is not None and args.slots < 1:
        raise UsageError(f"--slots must be >= 1, got {args.slots}")
    failed = []
    if not args.ship_only:
        start = time.perf_counter()
        results = sweep(plan, ROOT, args.backend, args.address, args.slots)
        failed = [f"{run.label} ({r['error']})" for run, r in results if r["status"] == "failed"]
        print(f"sweep {plan.name} took {time.perf_counter() - start:.0f} s")
    if args.ship or args.ship_only:
        failed += ship_finished(plan, ROOT)
    for line in failed:
        print(f"error: {line}", file=sys.stderr)
    return 1 if failed else 0


def _cmd_families(args: argparse.Namespace) -> None:
    from baselines.registry import families

    for fam in families():
        if not args.learned or fam.learned:
            print(fam.name)


def _cmd_ablation(args: argparse.Namespace) -> None:
    from benchmark.reports.ablation import (
        evaluate_ablation,
        shipped_runs,
        write_ablation_episodes,
        write_ablation_tables,
    )

    _check_counts(args)
    if not shipped_runs(RESULTS_DIR):
        raise UsageError("no ablation run is shipped (make train-ablation ship-ablation)")
    protocol = args.episodes == PROTOCOL_EPISODES
    root = RESULTS_DIR if protocol else SCRATCH_DIR
    results = evaluate_ablation(RESULTS_DIR, args.episodes, args.workers)
    if not protocol:
        results = [(root / path.relative_to(RESULTS_DIR), records) for path, records in results]
        print(f"{args.episodes} episodes is not the protocol: episode files go to {root}/")
    for path in write_ablation_episodes(results):
        print(f"wrote {path}")
    if protocol:
        for path in write_ablation_tables(RESULTS_DIR):
            print(f"wrote {path}")


def _cmd_perturbations(args: argparse.Namespace) -> None:
    from benchmark.protocol.reproduce import perturbation_cells
    from benchmark.reports.transfer import perturbation_figure

    _check_counts(args)
    protocol = args.episodes == PROTOCOL_EPISODES
    root = RESULTS_DIR if protocol else SCRATCH_DIR
    if not protocol:
        print(f"{args.episodes} episodes is not the protocol: everything goes to {root}/")
    start = time.perf_counter()
    cells = perturbation_cells(RESULTS_DIR)
    if args.family:
        known = {c.controller for c, _ in cells}
        unknown = sorted(set(args.family) - known)
        if unknown:
            raise UsageError(f"--family {', '.join(unknown)}: no such controller has cells")
        cells = [(c, why) for c, why in cells if c.controller in args.family]
    if args.missing:
        cells = [(c, why) for c, why in cells if not c.episodes_path(root).is_file()]
    for cell, why_not in cells:
        if why_not:
            print(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
            continue
        print(_run_cell(cell, args.episodes, args.workers, cell.episodes_path(root)))
    if protocol:
        _write_tables(root)
        print(f"wrote {perturbation_figure(root, root / 'fig_perturbations.png')}")
    print(f"perturbations took {time.perf_counter() - start:.1f} s")


def _cmd_curves(args: argparse.Namespace) -> None:
    from benchmark.reports.curves import write_curves

    for path in write_curves(RESULTS_DIR):
        print(f"wrote {path}")


def _cmd_table1(args: argparse.Namespace) -> None:
    from benchmark.reports.report import write_table1

    for path in write_table1(RESULTS_DIR):
        print(f"wrote {path}")
        if path.suffix == ".md":
            print(path.read_text())


# -- the parser --------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage dump) and exit status 2."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message}\n")


CONTROLLER_HELP = (
    "a registered family (python -m benchmark families), an installed entry point "
    "(group ssl_benchmark.controllers), or package.module:factory"
)


def _add_skill(p: argparse.ArgumentParser, choices=tuple(SKILLS)) -> None:
    p.add_argument("--skill", choices=list(choices), required=True, help="the skill")


def _add_profile(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", choices=PROFILES, default="default", help="fidelity profile")


def _add_protocol_episodes(p: argparse.ArgumentParser, what: str, also: str = "") -> None:
    """``--episodes``, the protocol's 500 by default; any other count writes to scratch/."""
    p.add_argument(
        "--episodes",
        type=int,
        default=PROTOCOL_EPISODES,
        help=f"{what}; anything but {PROTOCOL_EPISODES} writes to scratch/{also}",
    )


def _add_workers(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, default=2, help="worker processes")


def _add_world(p: argparse.ArgumentParser) -> None:
    from benchmark.protocol.harness import WORLD_CHOICES

    p.add_argument(
        "--world",
        choices=WORLD_CHOICES,
        default="auto",
        help="the worlds a memoryless controller's episodes play on; the records are the same "
        "on each (auto: each skill's harness_world)",
    )


def _add_policy_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default=None, help="policy file (handcoded-tuned, learned families)")
    p.add_argument(
        "--training-seed",
        type=int,
        default=None,
        help="a learned family's training seed: its shipped run in results/policies/",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m benchmark", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser(
        "evaluate",
        help="run a (skill, controller) cell on the evaluation seeds",
        description="One cell on the evaluation seeds. 500 episodes of a named cell write "
        "results/episodes/PROFILE/SKILL/CONTROLLER.csv; other runs write to scratch/.",
    )
    _add_skill(p)
    p.add_argument("--controller", required=True, help=CONTROLLER_HELP)
    _add_profile(p)
    _add_policy_args(p)
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes to run")
    _add_workers(p)
    _add_world(p)
    p.add_argument(
        "--out", default=None, help="CSV path (default: results/episodes/... or scratch/...)"
    )
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser(
        "reproduce-tables",
        help="evaluate every available cell, then write the tables and figures",
    )
    _add_protocol_episodes(p, "episodes per cell", "")
    _add_workers(p)
    _add_world(p)
    p.add_argument("--no-renders", action="store_true", help="skip the episode renderings")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser(
        "tables",
        help="Tables II and III and the reality-gap table from the per-episode files",
        description="Writes results/table2_success.{csv,md}, results/table3_time.{csv,md} and "
        "results/table_reality_gap.{csv,md} from results/episodes/ only.",
    )
    p.set_defaults(func=_cmd_tables)

    p = sub.add_parser("figures", help="Fig. 5, the CMA-ES training curves and the renderings")
    p.add_argument("--no-renders", action="store_true", help="skip the episode renderings")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("check", help="fresh evaluations against results/thresholds.toml")
    p.add_argument("--thresholds", default=str(THRESHOLDS_PATH), help="thresholds file")
    p.add_argument("--episodes", type=int, default=200, help="evaluation episodes per cell")
    _add_workers(p)
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("tune-handcoded", help="the threshold sweep behind handcoded-tuned")
    p.add_argument(
        "--episodes",
        type=int,
        default=200,
        help="tuning episodes per candidate; anything but 200 writes to scratch/",
    )
    _add_workers(p)
    p.add_argument("--out", default=None, help="write both files into this folder instead")
    p.add_argument(
        "--robust",
        action="store_true",
        help="score over randomised worlds: handcoded-robust (results/policies/handcoded-robust/)",
    )
    p.set_defaults(func=_cmd_tune)

    p = sub.add_parser("train", help="train a learned family into a run folder (runs/...)")
    sub_families = p.add_subparsers(dest="family", required=True, parser_class=_Parser)
    from baselines.registry import learned_families
    from benchmark.core.config import add_config_args

    for fam in learned_families():
        q = sub_families.add_parser(
            fam.name,
            help=fam.about,
            description=f"{fam.about}; every flag defaults to the paper's setting or ours.",
        )
        _add_skill(q)
        add_config_args(q, fam.config, skip=("skill",))
        q.add_argument("--resume", action="store_true", help="continue from the checkpoint")
        q.add_argument(
            "--out", default=None, help=f"run folder (default: runs/{fam.name}/SKILL/seedK)"
        )
        if fam.cores_per_run > 1:
            q.add_argument(
                "--workers", type=int, default=fam.cores_per_run, help="worker processes"
            )
        q.set_defaults(func=_cmd_train)

    learned = [f.name for f in learned_families()]
    p = sub.add_parser("ship", help="copy a finished training run into results/policies/")
    p.add_argument("family", choices=learned, help="the learned family")
    _add_skill(p)
    p.add_argument("--seed", type=int, required=True, help="the run's training seed")
    p.add_argument("--run", default=None, help="run folder (default: runs/FAMILY/SKILL/seedK)")
    p.add_argument("--force", action="store_true", help="replace an already shipped run")
    p.add_argument(
        "--allow-short",
        action="store_true",
        help="ship a run whose config is not the protocol's (every table marks its cells)",
    )
    p.add_argument(
        "--ablation",
        action="store_true",
        help="ship into results/ablation/ (a turn-and-shoot ablation run; no snapshots)",
    )
    p.set_defaults(func=_cmd_ship)

    p = sub.add_parser(
        "sweep",
        help="train a plan of runs (default: the protocol) on a local pool or a Ray cluster",
        description="Trains every run of the plan not yet finished (resuming interrupted ones) "
        "into runs/; default plan: every registered learned family x its skills x seeds 1-3. "
        "Nothing is shipped unless --ship.",
    )
    p.add_argument("--plan", default=None, help="a plan file (TOML); default: the protocol")
    p.add_argument("--family", default=None, help="the protocol of one family only")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="where runs go")
    p.add_argument("--address", default=None, help="a Ray cluster's address (--backend ray)")
    p.add_argument("--slots", type=int, default=None, help="runs at once (local; default: cores)")
    p.add_argument("--ship", action="store_true", help="then ship the finished protocol runs")
    p.add_argument("--ship-only", action="store_true", help="ship the finished runs, train none")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("families", help="the registered controller families, one per line")
    p.add_argument("--learned", action="store_true", help="the learned families only")
    p.set_defaults(func=_cmd_families)

    p = sub.add_parser(
        "ablation",
        help="the turn-and-shoot ablation: every shipped ablation run on the evaluation seeds",
        description="Writes results/ablation/turn-and-shoot/episodes/*.csv and "
        "results/ablation_turn_and_shoot.{csv,md}.",
    )
    _add_protocol_episodes(p, "episodes per run", " and no table")
    _add_workers(p)
    p.set_defaults(func=_cmd_ablation)

    p = sub.add_parser(
        "perturbations",
        help="every cell with one reality-gap perturbation at a time (what breaks each one)",
        description="Evaluates every available cell on gap-vision, gap-latency, gap-ball, "
        "gap-accel, gap-dribbler, gap-kick and gap-loss (each `default` with one reality-gap "
        "change), then writes results/perturbations.{csv,md} and fig_perturbations.png.",
    )
    _add_protocol_episodes(p, "episodes per cell", " and no table")
    _add_workers(p)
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

    p = sub.add_parser(
        "curves",
        help="Fig. 4 from the shipped runs' curves (each snapshot on 100 evaluation episodes)",
        description="Writes results/fig4_training_curves.{csv,png} from each shipped DDPG and "
        "TD3 run's curve.csv (measured when the run finished).",
    )
    p.set_defaults(func=_cmd_curves)

    p = sub.add_parser(
        "table1",
        help="the DDPG hyperparameters as the paper's Table I",
        description="Prints the per-skill DDPG configs and writes "
        "results/table1_hyperparameters.{csv,md}.",
    )
    p.set_defaults(func=_cmd_table1)

    p = sub.add_parser("render", help="images and an animation of one episode")
    _add_skill(p)
    p.add_argument("--controller", default="handcoded", help=CONTROLLER_HELP)
    _add_policy_args(p)
    _add_profile(p)
    p.add_argument("--seed", type=int, default=0, help="the episode's seed (>= 0)")
    p.add_argument("--png", default=None, help="where to write the start-and-end image")
    p.add_argument("--gif", default=None, help="where to write the animation")
    p.add_argument("--frame-every", type=int, default=2, help="keep every n-th control step")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("demos", help="generate the demonstration transitions (npz)")
    _add_skill(p, choices=("go-to-ball", "turn-and-shoot"))
    p.add_argument("--transitions", type=int, default=10_000, help="transitions to record")
    _add_profile(p)
    p.add_argument("--out", required=True, help="the .npz file to write")
    p.set_defaults(func=_cmd_demos)

    p = sub.add_parser("bench-sim", help="environment throughput vs. the bare pymunk engine")
    p.add_argument("--steps", type=int, default=20_000, help="env steps per measurement")
    p.add_argument("--envs", type=int, default=64, help="environments in the batched runs")
    p.set_defaults(func=_cmd_bench_sim)

    p = sub.add_parser(
        "bench-train", help="DDPG training env-steps/s, ours vs Stable-Baselines3, one thread"
    )
    p.add_argument("--steps", type=int, default=2000, help="training steps per measurement")
    p.set_defaults(func=_cmd_bench_train)

    p = sub.add_parser(
        "bench-sweep", help="the sweep's local pool vs one run at a time, on short DDPG runs"
    )
    p.add_argument("--runs", type=int, default=4, help="runs in the plan")
    p.add_argument("--steps", type=int, default=3000, help="training steps per run")
    p.set_defaults(func=_cmd_bench_sweep)

    p = sub.add_parser(
        "bench-world",
        help="every batched-world cell's episodes against the reference worlds', seed by seed",
        description="Plays each available cell of a skill a BatchedWorld runs on the "
        "evaluation seeds in both worlds and prints the agreement; writes nothing.",
    )
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes per cell")
    p.add_argument("--profile", choices=PROFILES, default="default", help="fidelity profile")
    p.add_argument("--controller", action="append", metavar="NAME", help="only these (repeatable)")
    p.set_defaults(func=_cmd_bench_world)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        status = args.func(args)
    except BadInput as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
