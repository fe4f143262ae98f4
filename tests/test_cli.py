"""The command line: renderings are written, bad input is one line and exit status 2."""

import subprocess
import sys

import pytest
from PIL import Image

from benchmark.cli import main


def test_render_writes_png_and_gif(tmp_path):
    png, gif = tmp_path / "start.png", tmp_path / "episode.gif"
    assert (
        main(
            [
                "render",
                "--skill",
                "turn-and-shoot",
                "--controller",
                "scripted",
                "--profile",
                "ideal",
                "--seed",
                "3",
                "--png",
                str(png),
                "--gif",
                str(gif),
            ]
        )
        == 0
    )
    assert Image.open(png).size == (756, 576)
    with Image.open(gif) as anim:
        assert anim.n_frames > 5
    assert not list(tmp_path.glob(".*tmp*"))


@pytest.mark.parametrize(
    "argv",
    [
        ["render", "--skill", "go-to-ball", "--controller", "nobody", "--png", "x.png"],
        ["render", "--skill", "shoot-goalie", "--controller", "scripted", "--png", "x.png"],
        ["render", "--skill", "go-to-ball", "--profile", "realistic", "--png", "x.png"],
        ["render", "--skill", "go-to-ball"],
        ["demos", "--skill", "go-to-ball", "--transitions", "0", "--out", "d.npz"],
        ["bench-sim", "--steps", "0"],
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(argv, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "benchmark", *argv], cwd=tmp_path, capture_output=True, text=True
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), proc.stderr
    assert "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_demos_written_atomically(tmp_path):
    out = tmp_path / "demos.npz"
    assert main(["demos", "--skill", "go-to-ball", "--transitions", "300", "--out", str(out)]) == 0
    import numpy as np

    with np.load(out) as data:
        assert data["obs"].shape == (300, 14)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz"]
