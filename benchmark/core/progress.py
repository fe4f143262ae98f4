"""A one-line progress bar on stderr for long commands (evaluations, sweeps, trainings)."""

from __future__ import annotations

import sys
import time
from collections import deque

REDRAW_S = 0.25  # ours: a terminal bar redraws at most four times a second
WARMUP_S = 5.0  # ours: no ETA before this much of the session (imports, demonstrations)
WINDOW_S = 60.0  # ours: the rate is that of the last minute, so a phase change shows soon


def plural(n: int, word: str) -> str:
    """``1 episode``, ``5 episodes``: a count as a command says it."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _clock(seconds: float) -> str:
    m, s = divmod(int(seconds + 0.5), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """``label [####    ] done/total rate unit/s ETA mm:ss  status`` on stderr.

    On a terminal the line redraws itself, at most every ``REDRAW_S``; when stderr is piped (a
    log file) a long command may ask for a plain line at every tenth of the way instead
    (``piped_lines=True``). ``done`` may start above zero (a resumed run); the rate counts this
    session's work only, over the last ``WINDOW_S``, and there is no ETA before ``WARMUP_S``
    (a training's first steps, without updates, run many times faster than the rest).
    """

    def __init__(
        self, total: int, label: str, unit: str = "ep", done: int = 0, piped_lines: bool = False
    ):
        self.total, self.label, self.unit = total, label, unit
        self.done = self._first = done
        self.start = time.perf_counter()
        self.enabled = sys.stderr.isatty()
        self.piped_lines = piped_lines and not self.enabled
        self._next_line = done + max(1, total // 10)
        self._samples: deque[tuple[float, int]] = deque([(self.start, done)])
        self._drawn = 0.0

    def line(self, status: str = "") -> str:
        now = time.perf_counter()
        self._samples.append((now, self.done))
        while len(self._samples) > 2 and now - self._samples[1][0] > WINDOW_S:
            self._samples.popleft()
        t0, d0 = self._samples[0]
        rate = (self.done - d0) / max(now - t0, 1e-9)
        warm = now - self.start >= WARMUP_S and rate > 0
        eta = _clock((self.total - self.done) / rate) if warm else "--:--"
        shown = f"{rate:.1f} {self.unit}/s" if warm else "warming up"
        bar = "#" * round(30 * self.done / max(self.total, 1))
        return (
            f"{self.label} [{bar:<30}] {self.done}/{self.total} {shown} ETA {eta} {status}"
        ).rstrip()

    def advance(self, n: int, status: str = "") -> None:
        self.done += n
        if self.enabled:
            now = time.perf_counter()
            if now - self._drawn < REDRAW_S and self.done < self.total:
                return
            self._drawn = now
            sys.stderr.write(f"\r{self.line(status)}\x1b[K")
            sys.stderr.flush()
        elif self.piped_lines and (self.done >= self._next_line or self.done >= self.total):
            self._next_line += max(1, self.total // 10)
            sys.stderr.write(self.line(status) + "\n")
            sys.stderr.flush()

    def clear(self) -> None:
        """Wipe the drawn bar, so that a line printed now stands on its own (it is redrawn
        at the next ``advance``)."""
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
