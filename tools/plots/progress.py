"""Progress on stderr for the plotting scripts, by the rules of sim/progress.hpp: nothing for the
first 2 s, then a bar redrawn in place (WTSIM_PROGRESS=bar, the C++ command's choice on a
terminal) or a line every 5 s (lines); none with --quiet (none, or the variable unset)."""
import os
import sys
import time

QUIET_FOR_S, LINE_EVERY_S, BAR_EVERY_S = 2.0, 5.0, 0.1


def duration(s):
    s = max(0, round(s))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60}:{s % 60:02d}"
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    def __init__(self, what, total, unit, style=None, clock=time.monotonic, out=sys.stderr):
        self.style = style if style is not None else os.environ.get("WTSIM_PROGRESS", "none")
        self.what, self.total, self.unit, self.clock, self.out = what, total, unit, clock, out
        self.start, self.done, self.last = clock(), 0, None

    def advance(self, n=1):
        self.done += n
        if self.style not in ("bar", "lines"):
            return
        t = self.clock() - self.start
        every = BAR_EVERY_S if self.style == "bar" else LINE_EVERY_S
        if t >= QUIET_FOR_S and (self.last is None or t - self.last >= every):
            self._show(t, False)

    def finish(self):
        if self.style in ("bar", "lines") and self.last is not None:
            self._show(self.clock() - self.start, True)
            self.last = None

    def _show(self, t, final):
        self.last = t
        count = f"{self.done}/{self.total} {self.unit}"
        tail = f" in {duration(t)}" if final else (
            f", {duration(t / self.done * (self.total - self.done))} left" if 0 < self.done <= self.total else "")
        if self.style == "bar":
            fill = 24 * min(self.done, self.total) // self.total if self.total else 0
            bar = "#" * fill + "." * (24 - fill)
            self.out.write(f"\r\033[K{self.what} [{bar}] {count}{tail}" + ("\n" if final else ""))
        else:
            self.out.write(f"{self.what}: {count}{tail}\n")
        self.out.flush()
