"""The progress line: no ETA while warming up, the rate of the last minute, few redraws."""

import io

from benchmark.core import progress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_the_eta_waits_for_warm_up_then_follows_the_recent_rate(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    bar = progress.Progress(10_000, "run", "step")
    bar.done = 3_000  # the first steps: no updates yet, many times faster
    clock.now += 1.0
    assert "warming up ETA --:--" in bar.line()
    for _ in range(120):  # then 200 steps/s, redrawn every second
        clock.now += 1.0
        bar.done += 200
        bar.line()
    line = bar.line()
    assert "step/s ETA" in line
    rate = float(line.split(" step/s")[0].rsplit(" ", 1)[1])
    assert 190 <= rate <= 260  # the last minute's, not 3,000 steps in the first second's


def test_a_terminal_bar_redraws_at_most_four_times_a_second(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    err = io.StringIO()
    monkeypatch.setattr(progress.sys, "stderr", err)
    bar = progress.Progress(3_000, "run", "step")
    bar.enabled = True
    for _ in range(3_000):
        clock.now += 0.001  # 3 s of work, a step a millisecond
        bar.advance(1)
    assert err.getvalue().count("\r") <= 3 / progress.REDRAW_S + 2
    assert "3000/3000" in err.getvalue()
