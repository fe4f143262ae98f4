"""The speed benchmarks: each prints ratios against a reference measured in the same run.

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse

from benchmark.cli.common import (
    UsageError,
)
from benchmark.core.paths import results_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS

TABLE_FILES = ("table2_success.md", "table3_time.md", "table_reality_gap.md")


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


def _cmd_bench_cluster(args: argparse.Namespace) -> int:
    from benchmark.bench.cluster import run_bench_cluster
    from benchmark.protocol.reproduce import available_cells

    if args.cells < 1 or args.episodes < 1:
        raise UsageError("--cells and --episodes must be >= 1")
    cells = [c for c, why_not in available_cells(results_dir()) if why_not is None]
    line = run_bench_cluster(cells[: args.cells], args.episodes)
    print(line)
    return 1 if "DIFFERENT" in line else 0


def _cmd_bench_world(args: argparse.Namespace) -> None:
    from benchmark.bench.world import batchable_skills, run_bench_world
    from benchmark.protocol.reproduce import available_cells

    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    skills = batchable_skills()
    cells = [
        c
        for c, why_not in available_cells(results_dir())
        if why_not is None
        and c.skill in skills
        and (not args.skill or c.skill in args.skill)
        and c.profile == args.profile
        and (not args.controller or {c.controller, c.name} & set(args.controller))
    ]
    if not cells:
        raise UsageError("no available cell of a skill a BatchedWorld runs matches")
    print(run_bench_world(cells, args.episodes))


def add(sub: argparse._SubParsersAction) -> None:
    """The benchmarks commands."""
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
        "bench-cluster",
        help="the record's first cells on the fork pool vs a local Ray cluster, same records",
    )
    p.add_argument("--cells", type=int, default=8, help="cells (the record's first)")
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes per cell")
    p.set_defaults(func=_cmd_bench_cluster)

    p = sub.add_parser(
        "bench-world",
        help="every batched-world cell's episodes against the reference worlds', seed by seed",
        description="Plays each available cell of a skill a BatchedWorld runs on the "
        "evaluation seeds in both worlds and prints the agreement; writes nothing.",
    )
    p.add_argument("--episodes", type=int, default=PROTOCOL_EPISODES, help="episodes per cell")
    p.add_argument("--profile", choices=PROFILES, default="default", help="fidelity profile")
    p.add_argument(
        "--controller",
        action="append",
        metavar="NAME",
        help="only these controllers or cells, e.g. td3 or td3-seed1 (repeatable)",
    )
    p.add_argument(
        "--skill", action="append", choices=list(SKILLS), help="only these skills (repeatable)"
    )
    p.set_defaults(func=_cmd_bench_world)
