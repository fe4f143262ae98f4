"""The hand-coded skills: batch and single answers agree; the sweep is reproducible."""

import json

import numpy as np
import pytest

from baselines.handcoded import (
    GoToBallHandcoded,
    ShootGoalieHandcoded,
    TurnAndShootHandcoded,
    load_params,
)
from baselines.handcoded.tune import SweepConfig, threshold_sweep
from baselines.handcoded.turn_and_shoot import FIRST_GUESS, save_params
from baselines.registry import make_controller
from benchmark.core.errors import BadInput
from benchmark.skills.vector import SSLVectorEnv


@pytest.mark.parametrize(
    "ctrl", [GoToBallHandcoded(), TurnAndShootHandcoded(), ShootGoalieHandcoded()]
)
def test_batch_equals_rows(ctrl):
    venv = SSLVectorEnv(ctrl.skill, 5)
    obs, _ = venv.reset(seed=3)
    batch = ctrl.act(obs)
    assert batch.shape == (5, venv.single_action_space.shape[0]) and batch.dtype == np.float32
    for i in range(5):
        np.testing.assert_array_equal(ctrl.act(obs[i]), batch[i])
    assert (np.abs(batch) <= 1).all()


def test_turn_and_shoot_kicks_only_when_aimed():
    ctrl = TurnAndShootHandcoded()
    # Facing the goal centre from 3 m: posts at +-atan(0.2); aimed, at rest -> kick.
    a = np.arctan(0.2)
    aimed = np.array([0.0945, 0, 0, 0, 0.0, 3.0, np.sin(a), np.cos(a), np.sin(-a), np.cos(-a)])
    assert ctrl.act(aimed)[2] == 1.0
    b = 1.0  # goal 1 rad to the left: turn left, no kick
    away = np.array(
        [0.0945, 0, 0, 0, 0.0, 3.0, np.sin(b + a), np.cos(b + a), np.sin(b - a), np.cos(b - a)]
    )
    action = ctrl.act(away)
    assert action[0] > 0 and action[2] == -1.0 and action[1] == 1.0


def test_sweep_is_reproducible_and_writes_its_record(tmp_path):
    config = SweepConfig(episodes=8, grid={"turn_gain": (2.0, 8.0), "kick_window": (0.5,)})
    paths = [(tmp_path / f"s{i}.csv", tmp_path / f"p{i}.json") for i in range(2)]
    choices = [threshold_sweep(config, workers=2, sweep_path=s, params_path=p)[0] for s, p in paths]
    for c in choices:
        c.pop("sweep")
    assert choices[0] == choices[1]
    assert paths[0][0].read_text() == paths[1][0].read_text()
    assert len(paths[0][0].read_text().splitlines()) == 3
    saved = json.loads(paths[0][1].read_text())
    assert saved["tuning_episodes"] == 8 and saved["params"]["kick_window"] == 0.5
    ctrl = make_controller("handcoded-tuned", "turn-and-shoot", policy=str(paths[0][1]))
    assert ctrl.params == load_params(paths[0][1])


def test_bad_tuned_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not a tuned-thresholds file"):
        load_params(bad)
    with pytest.raises(BadInput, match="no tuned thresholds"):
        load_params(tmp_path / "missing.json")
    bogus = tmp_path / "bogus.json"
    bogus.write_text('{"params": {"bogus": 1}}')
    with pytest.raises(BadInput, match="unknown"):
        load_params(bogus)


def test_tuned_file_is_standard_json(tmp_path):
    path = tmp_path / "t.json"
    save_params(FIRST_GUESS, path, {"rule": "test"})  # FIRST_GUESS holds an infinite threshold
    text = path.read_text()
    assert "Infinity" not in text and "NaN" not in text
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON {c}"))
    assert load_params(path) == FIRST_GUESS
    with pytest.raises(ValueError, match="handcoded-tuned has no controller for go-to-ball"):
        make_controller("handcoded-tuned", "go-to-ball")


def test_the_robust_thresholds_were_tuned_over_randomised_worlds_and_load():
    from benchmark.core.paths import ROBUST_PARAMS, results_dir

    record = json.loads((results_dir() / ROBUST_PARAMS).read_text())
    assert record["randomised_worlds"] is True and "--robust" in record["command"]
    controller = make_controller("handcoded-robust", "turn-and-shoot")
    assert controller.params == load_params(results_dir() / ROBUST_PARAMS)
    with pytest.raises(ValueError, match="handcoded-robust has no controller for go-to-ball"):
        make_controller("handcoded-robust", "go-to-ball")
