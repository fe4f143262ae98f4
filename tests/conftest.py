"""Shared test helpers."""

import os
from pathlib import Path

# pytest-xdist runs one test process per core: a thread pool of two inside each (torch's,
# the BLAS's) only fights the other process for the cores, and a small network's training
# steps run several times slower so. Set before torch or a BLAS starts its pool; the command
# lines the tests run inherit it.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

threadpool_limits(1)


def rooted(root: Path) -> dict[str, str]:
    """The environment of a command-line run whose results/, runs/ and scratch/ are
    ``root``'s (``benchmark.core.paths`` reads ``SSL_BENCH_ROOT``), so that a test never
    writes the repository's."""
    return {**os.environ, "SSL_BENCH_ROOT": str(root)}


from cli_runner import Zygote  # noqa: E402

_ZYGOTE = Zygote()


def benchmark_cli(argv, cwd: Path, env: dict[str, str]):
    """``python -m benchmark *argv`` in ``cwd`` with ``env``, as a forked process of a zygote
    that has the heavy imports done (``tests/cli_runner.py``): a ``CompletedProcess`` with
    text stdout and stderr. A few tests keep a true ``subprocess.run`` as smoke tests."""
    return _ZYGOTE.run(list(argv), env, cwd)


def pytest_sessionfinish(session, exitstatus):
    _ZYGOTE.close()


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


# Two tiers (``make test`` runs the fast one within 3 minutes on 2 cores; ``make test-slow``
# the rest; CI runs both): the slow tier holds the trainings run end to end, the Ray and
# sweep runs, and most instances of the sweeps over every committed file, shipped actor and
# threshold cell, of which the fast tier keeps a spot check (``SPOT_CHECKED``).
SLOW = {
    # trainings end to end: every test of a finished short run (the module fixtures of
    # test_ddpg, test_td3 and test_sac train one, 15-25 s each); the learners' own pieces
    # (n-step targets, truncation, noise, the NumPy actor) stay fast
    "test_a_short_go_to_ball_training_clearly_beats_the_random_controller",
    "test_td3_same_seed_same_weights_and_kill_resume_ends_the_same",
    "test_the_numpy_controller_equals_the_torch_actor",
    "test_a_bad_checkpoint_is_an_error_and_stays_as_it_was",
    "test_a_run_measures_its_curve_and_fig4_gathers_the_shipped_ones",
    "test_the_run_ships_the_snapshot_that_succeeds_most_on_validation_seeds",
    "test_sac_same_seed_same_weights_and_kill_resume_ends_the_same",
    "test_same_seed_same_weights_and_another_seed_differs",
    "test_kill_and_resume_ends_with_the_same_weights",
    "test_critic_diagnostics_are_logged_and_never_change_the_training",
    "test_the_shipped_actor_kicks_as_its_run_trained",
    "test_a_short_run_improves_fitness_on_go_to_ball",
    "test_a_batched_world_run_equals_the_reference_run",
    "test_the_two_modes_are_the_mean_and_draws_seeded_per_episode",  # SAC's, unshipped
    # a trainer's bad input, end to end through its command line (each one a short training or
    # a torch start), and a short shipped run through every aggregate
    "test_a_kick_option_the_skill_cannot_take_is_a_one_line_error",
    "test_cli_rejects_zero_steps_and_an_unknown_skill",
    "test_physical_input_scaling_reaches_the_shipped_controller",
    "test_a_short_shipped_run_stays_out_of_every_aggregate",
    # sweeps of several runs, and Ray
    "test_a_killed_sweep_resumes_to_the_same_policy",
    "test_the_same_plan_runs_on_a_local_ray",
    "test_a_failing_run_is_named_and_the_others_go_on",
    "test_a_sweep_trains_each_run_once_then_skips_it",
    # the whole record rebuilt and checked (make check runs it too), 500-episode comparisons
    "test_the_ci_check_finds_the_committed_record_whole",
    "test_the_hand_coded_go_to_ball_plays_the_same_500_episodes_on_both_worlds",
    "test_the_stable_baselines3_example_evaluates_through_the_command_line",
}


def _family_of(item) -> str:
    """What a parametrized file instance is of: its controller family, from its id."""
    ident = item.callspec.id
    stem = ident.rsplit("/", 1)[-1].removesuffix(".csv")
    return stem.rsplit("-seed", 1)[0] if "-seed" in stem else stem


def _committed_key(item) -> tuple:
    """One per controller family on default (the learned plays counting as one: theirs are
    the primitives' policies, spot-checked on their own skills), one per skill on every other
    profile."""
    parts = item.callspec.id.split("/")  # results/episodes/<profile>/<skill>/<cell>.csv
    profile, skill, family = parts[-3], parts[-2], _family_of(item)
    if family.startswith("play-") and "-seed" in parts[-1]:
        family = "play-learned"
    return ("default", family) if profile == "default" else (profile, skill)


SPOT_CHECKED = {
    "test_committed_episodes_match_the_code": _committed_key,
    "test_the_ci_threshold_check_holds_for_a_shipped_cell": lambda item: 0,
    "test_a_shipped_actor_is_its_reference_bit_for_bit": lambda item: item.callspec.id.split("/")[
        0
    ],
    "test_a_shipped_linear_policy_is_its_reference_bit_for_bit": lambda item: 0,
    "test_hand_coded_shots_are_the_references_record_for_record": lambda item: 0,
    "test_shooting_episodes_on_the_batched_world_are_their_environments_episodes": lambda item: (
        0 if item.callspec.id == "turn-and-shoot-reality-gap" else None
    ),
    "test_a_batchable_torch_controller_never_hangs_the_forked_workers": lambda item: (
        0 if "python" in item.callspec.id else None
    ),
    "test_the_hand_coded_skills_do_not_turn_on_a_last_bit": lambda item: 0,
    "test_bad_input_is_one_line_exit_2_and_writes_nothing": lambda item: (
        int(item.callspec.id.removeprefix("argv")) % 3
    ),
}
"""Parametrized tests whose first instance of each key stays in the fast tier (a key of None:
the slow tier's only)."""


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: the slow tier (make test-slow; CI runs both)")


def pytest_collection_modifyitems(config, items):
    seen: set[tuple] = set()
    for item in items:
        key_of = SPOT_CHECKED.get(item.originalname)
        if item.originalname in SLOW:
            item.add_marker(pytest.mark.slow)
        elif key_of is not None and hasattr(item, "callspec"):
            key = (item.originalname, key_of(item))
            if key[1] is None or key in seen:
                item.add_marker(pytest.mark.slow)
            seen.add(key)
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.originalname, len(rank)))
