"""Shared test helpers."""

import importlib
import os
import subprocess
import sys
import tempfile
import traceback
import warnings
from pathlib import Path

import pytest
from threadpoolctl import threadpool_limits  # imports no BLAS: the pools start on first use

# pytest-xdist runs one test process per core: a thread pool of two inside each (torch's,
# the BLAS's) only fights the other process for the cores, and a small network's training
# steps run several times slower so. Set before torch or a BLAS starts its pool; the command
# lines the tests run inherit it.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

threadpool_limits(1)


class OneAtATime:
    """A controller without lanes: the harness plays it one episode at a time, on the
    reference worlds."""

    batchable = False

    def __init__(self, controller):
        self.reset, self.act = controller.reset, controller.act
        self.episode_notes = getattr(controller, "episode_notes", lambda: {})


def rooted(root: Path) -> dict[str, str]:
    """The environment of a command-line run whose results/, runs/ and scratch/ are
    ``root``'s (``benchmark.core.paths`` reads ``SSL_BENCH_ROOT``), so that a test never
    writes the repository's."""
    return {**os.environ, "SSL_BENCH_ROOT": str(root)}


OURS = ("benchmark", "baselines", "examples")


def benchmark_cli(argv, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    """``python -m benchmark *argv`` in ``cwd`` with ``env``, as ``main(argv)`` in a fork of this
    test process: its imports are done, and nothing of ours is fixed at import (the root, from
    ``env``'s ``SSL_BENCH_ROOT``, is resolved when the command asks), so the command runs as
    a fresh process would. The fork keeps what the command changes (a plug-in's families and
    skills registered, modules imported, the environment) out of the tests. A
    ``CompletedProcess`` with text stdout and stderr; a few tests keep a true
    ``subprocess.run`` as smoke tests."""
    with tempfile.TemporaryDirectory() as folder:
        out, err = Path(folder, "out"), Path(folder, "err")
        pid = os.fork()
        if pid == 0:
            _run_in_child([str(a) for a in argv], Path(cwd), env, out, err)
        _, status = os.waitpid(pid, 0)
        code = os.waitstatus_to_exitcode(status)
        stdout, stderr = out.read_text(), err.read_text()
    args = [sys.executable, "-m", "benchmark", *map(str, argv)]
    return subprocess.CompletedProcess(args, code, stdout, stderr)


def _run_in_child(argv: list[str], cwd: Path, env: dict[str, str], out: Path, err: Path) -> None:
    code = 1
    try:
        os.environ.clear()
        os.environ.update(env)
        os.chdir(cwd)
        extra = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
        sys.path[:] = [str(cwd), *extra, *sys.path]  # as ``python -m`` has it
        importlib.invalidate_caches()
        # ours afresh, as a new process imports them (a test may have registered a family in
        # this one), and nothing of the tests' or of a folder a test made (a plug-in, mine.py)
        installed = tuple(str(Path(p).resolve()) for p in {sys.prefix, sys.base_prefix})
        for name, module in list(sys.modules.items()):
            where = getattr(module, "__file__", None)
            ours = name.split(".")[0] in OURS
            if ours or (where and not str(Path(where).resolve()).startswith(installed)):
                del sys.modules[name]
        os.dup2(os.open(os.devnull, os.O_RDONLY), 0)  # as CI runs: no standard input
        for fd, path in ((1, out), (2, err)):
            os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
        sys.stdin = open(0, closefd=False)  # noqa: SIM115
        sys.stdout = open(1, "w", buffering=1, closefd=False)  # noqa: SIM115
        sys.stderr = open(2, "w", buffering=1, closefd=False)  # noqa: SIM115
        sys.argv = ["benchmark", *argv]
        # warnings print to stderr as in a fresh process, not into pytest's record of them
        warnings.resetwarnings()
        warnings.simplefilter("default")
        for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning):
            warnings.simplefilter("ignore", category)
        warnings.showwarning = _print_warning
        from benchmark.cli.main import main

        try:
            code = main(argv)
        except SystemExit as stop:  # argparse's usage errors
            code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
            if not isinstance(stop.code, int | None):
                print(stop.code, file=sys.stderr)
    except BaseException:
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def _print_warning(message, category, filename, lineno, file=None, line=None) -> None:
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


# The longest tests of each tier, measured on a 2-core machine (the 10,000-step training
# 180-240 s, the rest of the slow tier 15-80 s, of the fast one 10-20 s), run first:
# pytest-xdist (make test: -n 2 --dist loadgroup) hands them out in this order, so the longest
# one starts at once on one worker while the other works through the rest, instead of starting
# last and running alone.
LONGEST_FIRST = (
    "test_a_short_go_to_ball_training_clearly_beats_the_random_controller",  # slow tier
    "test_gif_durations_keep_real_time",  # instant: the longest one's partner in its chunk
    "test_a_killed_sweep_resumes_to_the_same_policy",  # slow tier
    "test_the_same_plan_runs_on_a_local_ray",  # slow tier
    "test_the_ci_check_finds_the_committed_record_whole",  # slow tier
    "test_no_tunnelling_through_posts_walls_or_goalie",
    "test_shooting_episodes_on_the_batched_world_are_their_environments_episodes",
    "test_a_bad_checkpoint_is_an_error_and_stays_as_it_was",
)


# The short turn-and-shoot run every actor-critic trainer's tests start from (a few seconds):
# each family's module adds its seed and its own fields.
SMALL_RUN = {
    "skill": "turn-and-shoot",
    "total_steps": 400,
    "buffer_size": 2_000,
    "demonstrations": 200,
    "learning_starts": 50,
    "snapshot_every": 200,
    "checkpoint_every": 200,
}


# Two tiers (``make test`` runs the fast one within 3 minutes on 2 cores; ``make test-slow``
# the rest; CI runs both), declared where each test is: ``@pytest.mark.slow`` for the trainings
# run end to end, the Ray and sweep runs and the whole record rebuilt; and
# ``@pytest.mark.spot_check(key=key)`` for a sweep over every committed file, shipped actor or
# threshold cell, of which the fast tier keeps the first instance of each ``f(item)`` (a key
# of None: the slow tier's only). A test of a trainer fixture (``trainer_fixture``: a short
# training, 15-25 s) must be slow: collection fails otherwise.
TRAINER_FIXTURES: set[str] = set()


def trainer_fixture(func):
    """A module fixture that trains a short run: every test that uses it is in the slow tier."""
    TRAINER_FIXTURES.add(func.__name__)
    return pytest.fixture(scope="module")(func)


REPO = Path(__file__).resolve().parents[1]
# What the suite may leave in the working tree: the environment, caches and the trainings'
# folders a developer keeps (runs/ is theirs); anything else a test writes is a test's leak.
LEFT_ALONE = {".venv", ".git", "runs", "logs", ".ruff_cache", ".pytest_cache", "__pycache__"}


def _tree(root: Path) -> set[str]:
    out = set()
    for path in root.rglob("*"):
        parts = path.relative_to(root).parts
        if not LEFT_ALONE & set(parts) and not parts[0].endswith(".egg-info") and path.is_file():
            out.add(path.relative_to(root).as_posix())
    return out


def pytest_sessionstart(session):
    if not hasattr(session.config, "workerinput"):  # the controller, not an xdist worker
        session.config._tree_before = _tree(REPO)


def pytest_sessionfinish(session, exitstatus):
    before = getattr(session.config, "_tree_before", None)
    if before is None:
        return
    left = sorted(_tree(REPO) - before)
    if left:
        print(f"\nthe tests left files in the working tree: {', '.join(left[:10])}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: the slow tier (make test-slow; CI runs both)")
    config.addinivalue_line(
        "markers", "spot_check(key=f): the fast tier keeps the first instance of each key(item)"
    )


def pytest_collection_modifyitems(config, items):
    seen: set[tuple] = set()
    fast_trainers = []
    for item in items:
        spot = item.get_closest_marker("spot_check")
        if spot is not None and hasattr(item, "callspec") and not item.get_closest_marker("slow"):
            key = (item.originalname, spot.kwargs["key"](item))
            if key[1] is None or key in seen:
                item.add_marker(pytest.mark.slow)
            seen.add(key)
        trains = TRAINER_FIXTURES.intersection(getattr(item, "fixturenames", ()))
        if trains and not item.get_closest_marker("slow"):
            fast_trainers.append(f"{item.nodeid} ({', '.join(sorted(trains))})")
    if fast_trainers:
        raise pytest.UsageError(
            "tests of a trainer fixture must be @pytest.mark.slow: " + "; ".join(fast_trainers)
        )
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.originalname, len(rank)))


def killed_and_resumed(train, config, family: str, run: Path, monkeypatch, **options) -> Path:
    """Train ``config`` into ``run``, killed right after its first checkpoint (between 200 and
    400 of its 400 steps), then resumed to the end: the actor-critic families' kill-and-resume
    test (as Stable-Baselines3 runs one test over its algorithms). The run, for the caller to
    compare with the same config's uninterrupted run."""
    import dataclasses  # here: the trainer imports torch, which most tests never need

    import baselines.actor_critic.train as trainer
    from benchmark.training.runs import load_checkpoint

    save = trainer.save_checkpoint

    def save_then_die(folder, name, resolved, state):
        save(folder, name, resolved, state)
        raise KeyboardInterrupt

    monkeypatch.setattr(trainer, "save_checkpoint", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        train(config, run, show=False, **options)
    monkeypatch.setattr(trainer, "save_checkpoint", save)
    state = load_checkpoint(run, family, dataclasses.asdict(config.resolved()))
    assert 200 <= state["counters"]["step"] < 400
    train(config, run, resume=True, show=False, **options)
    return run
