"""python -m benchmark / ssl-bench: the SSL primitive-skills benchmark's command line.

Bad input (a flag, a file, a name) is reported as one line on stderr with exit status 2 and
writes no file; any other error is a bug and shows its traceback. Per-episode files of the
full protocol (500 episodes on the evaluation seeds) go to results/; any other run goes to
scratch/ and says so.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

# Each group's commands import their heavy modules (the harness, matplotlib, torch in a trainer)
# when they run, so that `--help` and quick commands start fast.
from benchmark.cli import benchmarks, evaluation, reports, studies, training
from benchmark.cli.common import Parser
from benchmark.core.errors import BadInput

# The command groups, in the order --help lists them: each adds its commands to the parser.
GROUPS = (evaluation, studies, reports, training, benchmarks)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="python -m benchmark", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in GROUPS:
        group.add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    if not (sys.argv[1:] if argv is None else list(argv)):
        parser.print_help(sys.stderr)  # no command: what there is to run, not a bare error
        return 2
    args = parser.parse_args(argv)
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
