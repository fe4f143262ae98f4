"""``python -m benchmark`` / ``ssl-bench``: the benchmark's command line.

Every command reports bad input as one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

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
        default="scripted",
        help="random, scripted (the demonstration action), or a controller name",
    )
    p.add_argument("--policy", default=None, help="policy file of a learned controller")
    p.add_argument("--profile", choices=PROFILES, default="default")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--png", default=None, help="where to write the first frame")
    p.add_argument("--gif", default=None, help="where to write the episode")
    p.add_argument("--frame-every", type=int, default=2, help="keep every n-th control step")
    p.set_defaults(func=_cmd_render)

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
        args.func(args)
    except (UsageError, ValueError, FileNotFoundError, KeyError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else err
        print(f"error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
