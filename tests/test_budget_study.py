"""The budget study's rule and record (benchmark/reports/budget_study.py), on known values."""

import numpy as np
import pytest

from benchmark.core.errors import BadInput
from benchmark.reports.budget_study import (
    HEADER,
    converged_step,
    curves_of,
    merged,
    skill_budget,
    study_markdown,
    write_study,
)


def test_a_curve_converges_where_its_best_so_far_comes_within_the_tolerance_of_its_best():
    steps = [10, 20, 30, 40]
    assert converged_step(steps, [0.5, 0.9, 0.895, 0.91]) == 20  # 0.90 is 0.91 - 0.01: inclusive
    assert converged_step(steps, [0.5, 0.89, 0.895, 0.91]) == 40  # still climbing at the cap
    assert converged_step(steps, [0.2, 0.1, 0.0, 0.0]) == 10  # a falling curve: its first
    assert converged_step(steps, [0.5, 0.9, 0.2, 0.91], tolerance=0.0) == 40
    with pytest.raises(ValueError):
        converged_step([10, 20], [0.5])


def _rows(family, skill, successes, seed=1, step=10_000, cap=None):
    cap = cap or step * len(successes)
    return [
        dict(zip(HEADER, map(str, (family, skill, seed, step * (i + 1), k, 200, cap)), strict=True))
        for i, k in enumerate(successes)
    ]


def test_a_skills_budget_is_its_slowest_familys_and_waits_for_every_family():
    rows = [
        *_rows("ddpg", "go-to-ball", [100, 190, 198, 199]),  # 30,000: 198 >= 199 - 2
        *_rows("td3", "go-to-ball", [150, 160, 170, 196]),  # 40,000, the cap: still climbing
        *_rows("sac", "go-to-ball", [196, 190, 197, 180]),  # 10,000
    ]
    curves = curves_of(rows)
    assert skill_budget(curves, ("ddpg", "td3", "sac")) == (40_000, "td3")
    assert skill_budget(curves[:2], ("ddpg", "td3", "sac")) is None
    text = study_markdown(curves)
    assert "| go-to-ball | td3 | 40,000 | 0.980 (40,000) | 0.980 | 40,000 (the cap" in text
    assert "**40,000**" in text
    assert "| turn-and-shoot | ddpg | | not trained yet |" in text


def test_a_run_collected_again_replaces_its_own_rows_and_keeps_the_others():
    old = _rows("ddpg", "go-to-ball", [1, 2]) + _rows("td3", "go-to-ball", [3])
    new = _rows("ddpg", "go-to-ball", [5, 6, 7])
    rows = merged(old, new)
    assert [(r["family"], r["successes"]) for r in rows] == [
        ("ddpg", "5"), ("ddpg", "6"), ("ddpg", "7"), ("td3", "3")
    ]  # fmt: skip


def test_the_table_and_figure_come_from_the_csv_alone_and_nothing_is_a_one_line_error(tmp_path):
    with pytest.raises(BadInput, match="no finished run"):
        write_study(tmp_path, None)
    assert not list(tmp_path.iterdir())
    rows = _rows("sac", "shoot-goalie", [50, 100, 120])
    text = ",".join(HEADER) + "\n" + "".join(",".join(r[h] for h in HEADER) + "\n" for r in rows)
    (tmp_path / "budget_study.csv").write_text(text)
    paths = write_study(tmp_path, None)
    assert [p.name for p in paths] == ["budget_study.md", "budget_study.png"]
    assert (tmp_path / "budget_study.csv").read_text() == text  # only read
    assert "| shoot-goalie | sac | 30,000 | 0.600 (30,000) |" in paths[0].read_text()
    first = paths[1].read_bytes()
    write_study(tmp_path, None)
    assert paths[1].read_bytes() == first and np.frombuffer(first[:8], np.uint8)[1] == ord("P")
