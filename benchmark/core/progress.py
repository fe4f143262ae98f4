"""A one-line progress bar on stderr for long commands (evaluations, sweeps, trainings)."""

from __future__ import annotations

import sys
import time


def _clock(seconds: float) -> str:
    m, s = divmod(int(seconds + 0.5), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """``label [####    ] done/total rate unit/s ETA mm:ss  status`` on stderr.

    On a terminal the line redraws itself; when stderr is piped (a log file) a long command
    may ask for a plain line at every tenth of the way instead (``piped_lines=True``).
    ``done`` may start above zero (a resumed run); the rate counts this session's work only.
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

    def line(self, status: str = "") -> str:
        elapsed = max(time.perf_counter() - self.start, 1e-9)
        rate = (self.done - self._first) / elapsed
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        bar = "#" * round(30 * self.done / max(self.total, 1))
        return (
            f"{self.label} [{bar:<30}] {self.done}/{self.total} {rate:.1f} {self.unit}/s "
            f"ETA {_clock(eta)} {status}"
        ).rstrip()

    def advance(self, n: int, status: str = "") -> None:
        self.done += n
        if self.enabled:
            sys.stderr.write(f"\r{self.line(status)}\x1b[K")
            sys.stderr.flush()
        elif self.piped_lines and (self.done >= self._next_line or self.done >= self.total):
            self._next_line += max(1, self.total // 10)
            sys.stderr.write(self.line(status) + "\n")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
