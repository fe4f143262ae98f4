"""The command line: renderings, wording, bad input (one line, exit 2, nothing written), help."""

import numpy as np
import pytest
from conftest import benchmark_cli, rooted
from PIL import Image

from benchmark.cli import build_parser, main
from benchmark.sim.render import RenderParams, gif_durations_ms


def test_render_writes_a_titled_zoomed_png_and_a_real_time_gif(tmp_path, capsys):
    png, gif = tmp_path / "start.png", tmp_path / "episode.gif"
    argv = ["render", "--skill", "go-to-ball", "--profile", "ideal", "--seed", "3"]
    assert main([*argv, "--png", str(png), "--gif", str(gif)]) == 0
    summary = capsys.readouterr().out
    assert "success at" in summary and "success=True" not in summary
    p = RenderParams()
    width, height = Image.open(png).size
    assert p.zoom_min_width_px <= width <= p.zoom_max_width_px
    time_s = float(summary.split(" at ")[1].split(" s")[0])
    with Image.open(gif) as anim:
        assert anim.n_frames > 5
        durations = []
        for i in range(anim.n_frames):
            anim.seek(i)
            durations.append(anim.info["duration"])
    assert durations[-1] == p.last_frame_pause_ms
    assert sum(durations[:-1]) == pytest.approx(time_s * 1000, abs=20)
    assert not list(tmp_path.glob(".*tmp*"))


def test_gif_durations_keep_real_time():
    times = [i * 2 / 60 for i in range(31)]  # every 2nd step of a 1 s episode
    durations = gif_durations_ms(times, 1500)
    assert sum(durations[:-1]) == 1000 and set(durations[:-1]) <= {30, 40}
    assert durations[-1] == 1500


@pytest.mark.parametrize(
    "argv",
    [
        ["render", "--skill", "go-to-ball", "--controller", "nobody", "--png", "x.png"],
        ["render", "--skill", "shoot-goalie", "--controller", "scripted", "--png", "x.png"],
        ["render", "--skill", "go-to-ball", "--profile", "realistic", "--png", "x.png"],
        ["render", "--skill", "go-to-ball"],
        ["render", "--skill", "go-to-ball", "--seed", "-1", "--png", "x.png"],
        ["render", "--skill", "go-to-ball", "--gif", "."],
        ["render", "--skill", "go-to-ball", "--png", "x.png", "--policy", "p.json"],
        ["demos", "--skill", "go-to-ball", "--transitions", "0", "--out", "d.npz"],
        ["demos", "--skill", "go-to-ball", "--out", "."],
        ["bench-sim", "--steps", "0"],
        ["perturbations", "--family", "nobody"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--out", "."],
        # a folder no file can be made in: refused before the episodes, not after them
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--out", "/proc/x.csv"],
        # a controller with memory and no lanes cannot play batched
        ["evaluate", "--skill", "go-to-ball", "--controller", "scripted", "--world", "batched"],
        ["sweep", "--ship", "--ship-only"],
        ["sweep", "--address", "1.2.3.4:6379"],
        ["sweep", "--ship-only", "--slots", "2"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--policy", "c.json"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--training-seed", "3"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "cmaes"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "cmaes", "--training-seed", "99"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--workers", "0"],
        ["check", "--episodes", "0"],
        ["reproduce-tables", "--workers", "0"],
        ["tune-handcoded", "--episodes", "0"],
        ["ship", "cmaes", "--skill", "go-to-ball", "--seed", "-1"],
        ["evaluate", "--skill", "dribble", "--controller", "handcoded"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "nobody"],
        ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--episodes", "0"],
        *(
            ["evaluate", "--skill", "turn-and-shoot", "--controller", "handcoded-tuned", *policy]
            for policy in (["--policy", "bogus.json"], ["--policy", "missing.json"])
        ),
        ["check", "--thresholds", "broken.toml"],
        ["check", "--thresholds", "absent.toml"],
    ],
)
@pytest.mark.spot_check(key=lambda item: int(item.callspec.id.removeprefix("argv")) % 5)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(argv, tmp_path):
    (tmp_path / "c.json").write_text("{corrupt")
    (tmp_path / "bogus.json").write_text('{"params": {"bogus": 1}}')
    (tmp_path / "broken.toml").write_text("[go-to-ball\nhandcoded = ")
    before = sorted(tmp_path.rglob("*"))
    proc = benchmark_cli([*argv], cwd=tmp_path, env=rooted(tmp_path))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), proc.stderr
    assert "Traceback" not in proc.stderr
    assert sorted(tmp_path.rglob("*")) == before


def test_a_bug_keeps_its_traceback(monkeypatch, tmp_path):
    """Only bad input becomes a one-line error; an unexpected ValueError is not hidden."""
    import benchmark.reports.render_episode as render_episode

    def broken(**_):
        raise ValueError("a bug deep inside")

    monkeypatch.setattr(render_episode, "render_episode", broken)
    with pytest.raises(ValueError, match="a bug deep inside"):
        main(["render", "--skill", "go-to-ball", "--png", str(tmp_path / "x.png")])


def test_demos_written_atomically_and_worded(tmp_path, capsys):
    out = tmp_path / "demos.npz"
    assert main(["demos", "--skill", "go-to-ball", "--transitions", "50", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert said.startswith("50 transitions: 0 complete episodes (0 successful), and one cut")
    with np.load(out) as data:
        assert data["obs"].shape == (50, 14)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz"]


def _options(parser):
    for action in parser._actions:
        if action.choices and isinstance(action.choices, dict):  # subcommands
            for sub in action.choices.values():
                yield from _options(sub)
        elif action.option_strings and action.dest != "help":
            yield parser.prog, action


def test_every_option_has_help_and_shows_its_default():
    for prog, action in _options(build_parser()):
        assert action.help, f"{prog} {action.option_strings} has no help"
    text = build_parser().format_help()
    assert "``" not in text
    tables = build_parser()._subparsers._group_actions[0].choices["tables"].format_help()
    assert "reality_gap" in tables
    evaluate = build_parser()._subparsers._group_actions[0].choices["evaluate"].format_help()
    assert "(default: 500)" in evaluate


@pytest.mark.parametrize(
    "flags",
    [
        ["--critic-lr", "-1"],
        ["--gamma", "1.5"],
        ["--gamma", "nan"],
        ["--tau", "-1"],
        ["--ou-sigma", "-0.3"],
        ["--ou-theta", "-5"],
        ["--ou-dt", "0"],
        ["--kick", "sideways"],
        ["--batch-size", "two"],
    ],
)
def test_a_config_flag_outside_its_declared_range_is_a_usage_error(flags, capsys, tmp_path):
    run = tmp_path / "run"
    with pytest.raises(SystemExit) as stop:  # argparse stops before any command runs
        main(["train", "ddpg", "--skill", "go-to-ball", "--out", str(run), *flags])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"argument {flags[0]}: must be" in err
    assert not run.exists()


def test_train_out_under_a_file_is_a_one_line_error(capsys, tmp_path):
    (tmp_path / "file").write_text("")
    code = main(["train", "ddpg", "--skill", "go-to-ball", "--out", str(tmp_path / "file" / "r")])
    assert code == 2 and "is not a folder" in capsys.readouterr().err


def test_every_command_has_help(capsys):
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    for name, sub in commands.items():
        assert sub.format_help(), name
    for fam in commands["train"]._subparsers._group_actions[0].choices.values():
        assert "valid:" in fam.format_help()


def test_bench_world_plays_only_the_skills_and_cells_asked_for(capsys):
    argv = ["bench-world", "--skill", "shoot-goalie", "--episodes", "2"]
    assert main([*argv, "--controller", "handcoded", "--controller", "td3-seed1"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[1:-1]]
    assert [r[0] for r in rows] == ["shoot-goalie/handcoded", "shoot-goalie/td3-seed1"]
    assert all(r[-4:-2] == ["2/2", "2/2"] for r in rows)  # outcomes and records agree


def test_every_study_is_a_command_and_a_make_target_of_one_rule():
    """One declaration per study: its command comes from the registry, and the Makefile's one
    pattern rule lists exactly the registry's studies."""
    import re
    from pathlib import Path

    from benchmark.studies import STUDIES

    names = [s.name for s in STUDIES]
    commands = build_parser()._subparsers._group_actions[0].choices
    assert set(names) <= set(commands)
    makefile = (Path(__file__).resolve().parents[1] / "Makefile").read_text()
    (listed,) = re.findall(r"^STUDIES := (.*)$", makefile, re.M)
    assert listed.split() == names
    assert "$(STUDIES): %: $(STAMP)\n\t$(PY) -m benchmark $*" in makefile
    for name in names:  # no study has a rule of its own beside the pattern
        assert not re.search(rf"^{re.escape(name)}:", makefile, re.M), name
