"""A minimal text progress bar on stderr (shown only on a terminal)."""
import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """Progress of a run in steps.

    Parameters
    ----------
    total : int
        Steps expected.
    enabled : bool or None
        None or True: show when the stream is a TTY; False: never show.
    stream : file, default sys.stderr
    width : int
        Characters of the bar itself.
    """

    def __init__(self, total, enabled=None, stream=None, width=30):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", lambda: False)
        self.enabled = enabled is not False and bool(isatty())
        self.total = max(int(total), 1)
        self.width = width
        self.t0 = time.perf_counter()
        self._last = -1.0

    def update(self, done, sim_time=None, force=False):
        """Redraw for ``done`` steps (throttled to ~10 redraws per second)."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.1:
            return
        self._last = now
        frac = min(max(done / self.total, 0.0), 1.0)
        fill = int(round(frac * self.width))
        elapsed = now - self.t0
        rate = done / elapsed if elapsed > 0 else 0.0
        t = "" if sim_time is None else f" t={sim_time:.4g} s"
        self.stream.write(f"\r[{'#' * fill}{'.' * (self.width - fill)}] {100 * frac:5.1f}% "
                          f"{done}/{self.total} steps{t} {rate:.3g} steps/s ")
        self.stream.flush()

    def close(self, done, sim_time=None):
        if self.enabled:
            self.update(done, sim_time, force=True)
            self.stream.write("\n")
            self.stream.flush()
