"""What every command group shares: the parser that reports a usage error as one line, the
flags several commands take, the checks of a file or folder a command will write, and the one
rule for where a run's files go (``output_root``: results/ for the protocol, scratch/ else)."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.core.errors import BadInput
from benchmark.core.paths import results_dir, scratch_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS
from benchmark.studies import WORLD_FLAG

UsageError = BadInput  # the command line's own input checks


def output_root(protocol: bool, what: str | None = None) -> Path:
    """results/ for a run of the full protocol, scratch/ for anything else (saying so when
    ``what`` names the run: "40 episodes", "a policy file")."""
    if protocol:
        return results_dir()
    if what is not None:
        print(f"{what} is not the protocol: everything goes to {scratch_dir()}/")
    return scratch_dir()


def check_writable_file(path: str | None, flag: str) -> None:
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
            _check_can_create_in(parent, f"{flag} {path}")
            break


def _check_can_create_in(folder: Path, what: str) -> None:
    """Before any work: a file can be made in ``folder`` (tried, then removed at once), so that
    a run never ends in a write that fails and loses what it computed."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-check-"):
            pass
    except OSError as err:
        raise UsageError(f"{what}: cannot write in {folder} ({err.strerror})") from None


def check_writable_folder(path: Path, flag: str) -> None:
    """A folder the command will create or fill: not a file, and no file above it."""
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise UsageError(f"{flag} {path}: {p} is not a folder")
            _check_can_create_in(p, f"{flag} {path}")
            break


def check_counts(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in the help, but only where there is one to show: not for a required option,
    a flag, a None default, or a help text that already says its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (
            action.required
            or action.default in (None, False, argparse.SUPPRESS)
            or "default" in text
        ):
            return text
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage dump) and exit status 2; run with no
    command at all, it prints its usage and the commands instead."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message}\n")


CONTROLLER_HELP = (
    "a registered family (python -m benchmark families), an installed entry point "
    "(group ssl_benchmark.controllers), or package.module:factory"
)


def add_skill(p: argparse.ArgumentParser, choices=tuple(SKILLS)) -> None:
    p.add_argument("--skill", choices=list(choices), required=True, help="the skill")


def add_profile(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", choices=PROFILES, default="default", help="fidelity profile")


def add_protocol_episodes(p: argparse.ArgumentParser, what: str, also: str = "") -> None:
    """``--episodes``, the protocol's 500 by default; any other count writes to scratch/."""
    p.add_argument(
        "--episodes",
        type=int,
        default=PROTOCOL_EPISODES,
        help=f"{what}; anything but {PROTOCOL_EPISODES} writes to scratch/{also}",
    )


def add_workers(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, default=2, help="worker processes")


def add_world(p: argparse.ArgumentParser) -> None:
    flag, keywords = WORLD_FLAG
    p.add_argument(flag, **keywords)


def add_policy_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default=None, help="policy file (handcoded-tuned, learned families)")
    p.add_argument(
        "--training-seed",
        type=int,
        default=None,
        help="a learned family's training seed: its shipped run in results/policies/",
    )


def add_address(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--address",
        default=None,
        help="play each cell as a task on a Ray cluster (local: one started on this machine; "
        "auto or ray://HOST:PORT: a running one; see docs/cli.md) instead of --workers forks",
    )
