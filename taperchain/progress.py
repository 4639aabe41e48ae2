"""A progress line with ETA on stderr, shown only on a terminal (or when forced)."""
from __future__ import annotations

import sys
import time


class Progress:
    """Call with (done, total); prints at most every ``every_s`` seconds.

    Silent unless stderr is a TTY or ``force`` is set, and silent for runs
    that finish within ``quiet_s`` seconds. ``start_done`` is work already
    done before this run (a resumed sweep): the ETA counts only this run's rate.
    """

    def __init__(self, label: str, *, force: bool = False, every_s: float = 0.5, quiet_s: float = 1.0,
                 start_done: float = 0.0, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = force or self.stream.isatty()
        self.every_s = every_s
        self.quiet_s = quiet_s
        self.start = time.monotonic()
        self.last = 0.0
        self.shown = False
        self.start_done = start_done

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled or total <= 0:
            return
        now = time.monotonic()
        elapsed = now - self.start
        if elapsed < self.quiet_s or (now - self.last < self.every_s and done < total):
            return
        self.last = now
        frac = min(done / total, 1.0)
        ran = done - self.start_done
        eta = f"{elapsed / ran * (total - done):6.1f} s" if ran > 0 else "     ?  "
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.label} {done:g}/{total:g} [{bar:<30}] {100 * frac:5.1f}%  "
                          f"{elapsed:6.1f} s  ETA {eta}")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
