"""``python -m benchmark`` / ``ssl-bench``: the benchmark's command line.

Every command reports bad input as one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from benchmark.runs import RunError
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS


class UsageError(Exception):
    """Bad input from the command line: reported in one line, exit status 2."""


def _cmd_bench_sim(args: argparse.Namespace) -> None:
    from benchmark.bench import run_bench

    if args.steps < 1 or args.envs < 1:
        raise UsageError("--steps and --envs must be >= 1")
    print(run_bench(n_steps=args.steps, n_envs=args.envs))


def _cmd_render(args: argparse.Namespace) -> None:
    from benchmark.render_episode import render_episode

    if args.png is None and args.gif is None:
        raise UsageError("give --png and/or --gif")
    summary = render_episode(
        skill=args.skill,
        controller=args.controller,
        profile=args.profile,
        seed=args.seed,
        png=args.png,
        gif=args.gif,
        frame_every=args.frame_every,
        policy=args.policy,
    )
    print(summary)


def _cmd_demos(args: argparse.Namespace) -> None:
    from benchmark.skills.demonstrations import generate_demonstrations, save_demonstrations

    demos = generate_demonstrations(args.skill, args.transitions, args.profile)
    save_demonstrations(demos, args.out)
    print(
        f"{len(demos)} transitions from {demos.episodes} episodes "
        f"({demos.successes} successful) -> {args.out}"
    )


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage dump) and exit status 2."""

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message}\n")


def _cell(args: argparse.Namespace):
    from benchmark.evaluate import Cell

    return Cell(args.skill, args.controller, args.profile, args.training_seed, args.policy)


def _check_counts(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")


def _run_cell(cell, episodes: int, workers: int, out: Path | None = None) -> str:
    """Evaluate one cell, write its per-episode file, and say how it went."""
    import time

    from benchmark.evaluate import evaluate, summary, write_records

    start = time.perf_counter()
    records = evaluate(cell, episodes, workers)
    wall = time.perf_counter() - start
    out = out or cell.episodes_path()
    write_records(records, out)
    n, k, mean_time = summary(records)
    return (
        f"{cell.profile}/{cell.skill}/{cell.name}: success {k}/{n} = {k / n:.3f}, "
        f"mean time to success {mean_time:.2f} s; {n} episodes in {wall:.1f} s "
        f"({n / wall:.0f} episodes/s, {workers} workers) -> {out}"
    )


def _write_tables() -> None:
    from benchmark.report import write_tables

    for path in write_tables():
        print(f"wrote {path}")


def _write_figures(renders: bool) -> None:
    from benchmark.figures import fig5_goal_line, fig_cmaes_training, renderings

    print(f"wrote {fig5_goal_line()}")
    print(f"wrote {fig_cmaes_training()}")
    if renders:
        for path in renderings():
            print(f"wrote {path}")


def _cmd_evaluate(args: argparse.Namespace) -> None:
    _check_counts(args)
    print(_run_cell(_cell(args), args.episodes, args.workers, Path(args.out) if args.out else None))


def _cmd_tables(args: argparse.Namespace) -> None:
    _write_tables()
    for name in ("table2_success.md", "table3_time.md", "table_reality_gap.md"):
        print(Path("results", name).read_text())


def _cmd_figures(args: argparse.Namespace) -> None:
    _write_figures(renders=not args.no_renders)


def _cmd_check(args: argparse.Namespace) -> int:
    from benchmark.check import run_check

    ok, lines = run_check(Path(args.thresholds), args.episodes, args.workers)
    print("\n".join(lines))
    print("threshold check passed" if ok else "threshold check FAILED")
    return 0 if ok else 1


def _cmd_tune(args: argparse.Namespace) -> None:
    from baselines.handcoded.tune import SweepConfig, candidates, sweep
    from benchmark.evaluate import Progress

    _check_counts(args)
    config = SweepConfig(episodes=args.episodes)
    progress = Progress(len(list(candidates(config))), "tune-handcoded")
    choice, rows = sweep(config, args.workers, progress=progress)
    progress.close()
    print(
        f"{len(rows)} candidates x {config.episodes} tuning episodes; "
        f"chosen #{choice['candidate']}: {choice['tuning_successes']}/{config.episodes}, "
        f"{choice['tuning_mean_time_s']} s"
    )
    print(choice["params"])


def _cmd_reproduce(args: argparse.Namespace) -> None:
    import time

    from benchmark.reproduce import available_cells

    _check_counts(args)
    start = time.perf_counter()
    for cell, why_not in available_cells():
        if why_not:
            print(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
        else:
            print(_run_cell(cell, args.episodes, args.workers))
    _write_tables()
    _write_figures(renders=not args.no_renders)
    print(f"reproduce-tables took {time.perf_counter() - start:.1f} s")


def _cmd_train(args: argparse.Namespace) -> None:
    from baselines.cmaes.train import CmaesConfig, train
    from benchmark.config import config_overrides
    from benchmark.paths import run_dir

    try:
        config = CmaesConfig(**config_overrides(args, CmaesConfig)).resolved()
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    run = Path(args.out) if args.out else run_dir(args.family, config.skill, config.seed)
    result = train(config, run, resume=args.resume, workers=args.workers)
    val = result["validation"]
    print(
        f"cmaes {config.skill} seed {config.seed}: {config.generations} generations -> {run}; "
        f"validation ({config.validation_episodes} training-seed episodes): mean policy "
        f"{val['mean']['success_rate']:.3f}, best-so-far {val['best']['success_rate']:.3f}; "
        f"ships the {result['chosen']}"
    )
    print(
        f"ship it with: python -m benchmark ship {args.family} --skill {config.skill} "
        f"--seed {config.seed}" + (f" --run {run}" if args.out else "")
    )


def _cmd_ship(args: argparse.Namespace) -> None:
    from benchmark.paths import policy_dir, run_dir
    from benchmark.runs import LOG, POLICY, ship

    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    run = Path(args.run) if args.run else run_dir(args.family, args.skill, args.seed)
    dest = policy_dir(args.family, args.skill, args.seed)
    for path in ship(run, dest, [POLICY, LOG], force=args.force):
        print(f"wrote {path}")


def _add_cell_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--skill", choices=list(SKILLS), required=True)
    p.add_argument(
        "--controller", required=True, help="handcoded, handcoded-tuned, random, scripted, ..."
    )
    p.add_argument("--profile", choices=PROFILES, default="default")
    p.add_argument("--policy", default=None, help="policy file of a learned controller")
    p.add_argument(
        "--training-seed",
        type=int,
        default=None,
        help="a learned family's training seed (finds its shipped policy)",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m benchmark", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("bench-sim", help="environment throughput vs. the bare pymunk engine")
    p.add_argument("--steps", type=int, default=20_000, help="env steps per measurement")
    p.add_argument("--envs", type=int, default=64, help="environments in the batched runs")
    p.set_defaults(func=_cmd_bench_sim)

    p = sub.add_parser("render", help="a PNG of the start state and/or a GIF of an episode")
    p.add_argument("--skill", choices=list(SKILLS), required=True)
    p.add_argument(
        "--controller",
        default="handcoded",
        help="handcoded, random, scripted (the demonstration action), or another controller",
    )
    p.add_argument("--policy", default=None, help="policy file of a learned controller")
    p.add_argument("--profile", choices=PROFILES, default="default")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--png", default=None, help="where to write the first frame")
    p.add_argument("--gif", default=None, help="where to write the episode")
    p.add_argument("--frame-every", type=int, default=2, help="keep every n-th control step")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("evaluate", help="run a (skill, controller) trial on the evaluation seeds")
    _add_cell_args(p)
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default=None, help="CSV path (default: results/episodes/...)")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("tables", help="Tables II and III from the per-episode files")
    p.set_defaults(func=_cmd_tables)

    p = sub.add_parser("figures", help="Fig. 5 and the renderings")
    p.add_argument("--no-renders", action="store_true")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("check", help="fresh evaluations against results/thresholds.toml")
    p.add_argument("--thresholds", default="results/thresholds.toml")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("tune-handcoded", help="the threshold sweep of handcoded-tuned")
    p.add_argument("--episodes", type=int, default=200, help="tuning episodes per candidate")
    p.add_argument("--workers", type=int, default=2)
    p.set_defaults(func=_cmd_tune)

    p = sub.add_parser("reproduce-tables", help="evaluate every available cell, then report")
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--no-renders", action="store_true")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("train", help="train a learned family into a run folder (runs/...)")
    families = p.add_subparsers(dest="family", required=True, parser_class=_Parser)
    q = families.add_parser(
        "cmaes",
        help="CMA-ES linear policies (16 candidates x 1000 generations)",
        description="CMA-ES over linear policies; flags default to the paper's settings.",
    )
    from baselines.cmaes.train import CmaesConfig
    from benchmark.config import add_config_args

    q.add_argument("--skill", choices=list(SKILLS), required=True, help="the skill to learn")
    add_config_args(q, CmaesConfig, skip=("skill",))
    q.add_argument("--resume", action="store_true", help="continue from the run's checkpoint")
    q.add_argument("--out", default=None, help="run folder (default: runs/cmaes/SKILL/seedK)")
    q.add_argument("--workers", type=int, default=2, help="processes (default: 2)")
    q.set_defaults(func=_cmd_train)

    p = sub.add_parser("ship", help="copy a finished training run into results/policies/")
    p.add_argument("family", choices=["cmaes"], help="the learned family")
    p.add_argument("--skill", choices=list(SKILLS), required=True)
    p.add_argument("--seed", type=int, required=True, help="the run's training seed")
    p.add_argument("--run", default=None, help="run folder (default: runs/FAMILY/SKILL/seedK)")
    p.add_argument("--force", action="store_true", help="replace an already shipped run")
    p.set_defaults(func=_cmd_ship)

    p = sub.add_parser("demos", help="generate the demonstration transitions (npz)")
    p.add_argument("--skill", choices=["go-to-ball", "turn-and-shoot"], required=True)
    p.add_argument("--transitions", type=int, default=10_000)
    p.add_argument("--profile", choices=PROFILES, default="default")
    p.add_argument("--out", required=True)
    p.set_defaults(func=_cmd_demos)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        status = args.func(args)
    except (UsageError, RunError, ValueError, FileNotFoundError, KeyError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else err
        print(f"error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
