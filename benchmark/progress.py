"""A one-line progress bar on stderr for long commands (evaluations, sweeps, trainings)."""

from __future__ import annotations

import sys
import time


def _clock(seconds: float) -> str:
    m, s = divmod(int(seconds + 0.5), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """``label [####    ] done/total rate unit/s ETA mm:ss  status``, shown only on a terminal.

    ``done`` may start above zero (a resumed run); the rate counts this session's work only.
    """

    def __init__(self, total: int, label: str, unit: str = "ep", done: int = 0):
        self.total, self.label, self.unit = total, label, unit
        self.done = self._first = done
        self.start = time.perf_counter()
        self.enabled = sys.stderr.isatty()

    def advance(self, n: int, status: str = "") -> None:
        self.done += n
        if not self.enabled:
            return
        elapsed = max(time.perf_counter() - self.start, 1e-9)
        rate = (self.done - self._first) / elapsed
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        bar = "#" * round(30 * self.done / max(self.total, 1))
        sys.stderr.write(
            f"\r{self.label} [{bar:<30}] {self.done}/{self.total} {rate:.1f} {self.unit}/s "
            f"ETA {_clock(eta)} {status}\x1b[K"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
