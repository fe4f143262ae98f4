"""Cells on a local Ray cluster write the fork pool's bytes, and a task's bad input stays one
line (``benchmark.core.cluster``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmark.core.cluster import LOCAL, init_options, run_on_ray
from benchmark.core.errors import BadInput
from benchmark.protocol.harness import Cell, play_cell
from benchmark.studies.cells import play_cells

RESULTS = Path(__file__).resolve().parents[1] / "results"
EPISODES = 100  # the committed files' first rows: an episode depends on its seed alone

CELLS = [
    Cell("go-to-ball", "handcoded"),
    Cell("go-to-ball", "ddpg", training_seed=1),
    Cell("turn-and-shoot", "handcoded", "reality-gap"),
    Cell("shoot-goalie", "cmaes", training_seed=2),
]


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance for the module's tests, started as ``--address local`` starts
    it (``run_on_ray`` leaves an instance it did not start running)."""
    ray = pytest.importorskip("ray")
    ray.init(**init_options(LOCAL))
    yield
    ray.shutdown()


@pytest.mark.slow
def test_cells_on_a_local_ray_write_the_committed_bytes(tmp_path, capsys, local_ray):
    play_cells(CELLS, EPISODES, 1, tmp_path, "auto", LOCAL)
    lines = capsys.readouterr().out.splitlines()
    assert len([line for line in lines if "a Ray task" in line]) == len(CELLS)
    for cell in CELLS:
        committed = cell.episodes_path(RESULTS).read_bytes().splitlines(keepends=True)
        assert cell.episodes_path(tmp_path).read_bytes() == b"".join(committed[: EPISODES + 1])


@pytest.mark.slow
def test_a_task_given_bad_input_raises_it_in_one_line(local_ray):
    calls = [(Cell("go-to-ball", "no-such-family"), 2)]
    with pytest.raises(BadInput) as err:
        list(run_on_ray(play_cell, calls, LOCAL))
    assert "\n" not in str(err.value) and "no-such-family" in str(err.value)
