"""The tables' notes say what each family's shipped runs trained for, from the runs' own
records: while a skill's runs are being retrained at a new budget, each run says its own."""

import json

import pandas as pd

from baselines.registry import family
from benchmark.protocol.record import Record
from benchmark.reports.notes import budgets_text, targets_note
from benchmark.reports.summary import summary_table


def _shipped(root, skill: str, seed: int, steps: int, successes: int) -> None:
    run = root / "policies" / "ddpg" / skill / f"seed{seed}"
    run.mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"family": "ddpg", "skill": skill, "seed": seed}))
    validation = {"episodes": 200, "successes": {f"step{steps:08d}.npz": 190}}
    (run / "validation.json").write_text(json.dumps(validation))
    folder = root / "episodes" / "default" / skill
    folder.mkdir(parents=True, exist_ok=True)
    n = 500
    pd.DataFrame(
        {
            "episode": range(n),
            "seed": [1_000_000 + i for i in range(n)],
            "success": [i < successes for i in range(n)],
            "time_s": [1.0] * n,
            "end_reason": ["success" if i < successes else "timeout" for i in range(n)],
        }
    ).to_csv(folder / f"ddpg-seed{seed}.csv", index=False)


def test_a_skill_mid_retraining_shows_each_runs_budget(tmp_path):
    _shipped(tmp_path, "go-to-ball", 1, 200_000, 480)
    _shipped(tmp_path, "go-to-ball", 2, 350_000, 499)
    record = Record.load(tmp_path)
    ddpg = family("ddpg")
    assert budgets_text(record, ddpg, ["go-to-ball"]) == "200,000 or 350,000"
    note = targets_note(ddpg, record)
    assert "after 200,000 or 350,000 training steps per run" in note
    assert "seed 1 0.960 (failures mostly timeout) at 200,000 steps" in note
    assert "seed 2 0.998 (failures mostly timeout) at 350,000 steps" in note
    last = summary_table(record).split("\n\n")[1].splitlines()[-1]
    assert last.startswith("| trained for (per run: go-to-ball / turn-and-shoot / shoot-goalie)")
    assert "| 200,000 or 350,000 |" in last
