"""Progress of a run through tqdm: on a terminal, in Jupyter and in log files."""
import numbers
import sys

from tqdm import tqdm

__all__ = ["ProgressBar"]

QUIET_SECONDS = 1.0  # progress=None: runs shorter than this print nothing
LOG_SECONDS = 10.0   # a log file gets a line at most this often


class _LogLines:
    """A log stream for tqdm: every redraw on a line of its own (no carriage returns)."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text):
        text = text.replace("\r", "").strip()
        if text:
            self.stream.write(text + "\n")

    def flush(self):
        self.stream.flush()


class _Bar(tqdm):
    """tqdm with an ``info`` text for the bar format (steps and simulated time)."""

    def __init__(self, *args, info="", **kwargs):
        self.info = info
        super().__init__(*args, **kwargs)

    @property
    def format_dict(self):
        return dict(super().format_dict, info=self.info)


def _live(stream):
    """True for a terminal or a Jupyter kernel's stream (they redraw a line)."""
    isatty = getattr(stream, "isatty", lambda: False)
    return bool(isatty()) or type(stream).__module__.split(".")[0] == "ipykernel"


class ProgressBar:
    """Progress of a run, in steps or in simulated time.

    Parameters
    ----------
    total : int
        Steps expected.
    enabled : bool or None
        True: show from the start; None: show once the run has taken
        ``QUIET_SECONDS`` (short runs stay quiet); False: never.
    stream : file, default sys.stderr
        A terminal or Jupyter redraws one line; any other stream (a log
        file) gets a line per update, at most every ``LOG_SECONDS``.
    t0 : float, default 0
        Simulated time at the start [s].
    t_end : float, optional
        End time [s] (``run_until``, dt = "auto"): the bar then counts
        simulated time, and ``total`` is only a bound.
    dt : float or "auto", optional
        A fixed time step [s] gives the end time t0 + total dt shown beside
        the steps.
    """

    def __init__(self, total, enabled=None, stream=None, t0=0.0, t_end=None, dt=None):
        self.enabled = enabled is not False
        self.t0 = float(t0)
        self.by_time = t_end is not None
        if t_end is None and isinstance(dt, numbers.Real):
            t_end = self.t0 + int(total) * float(dt)
        self.t_end = t_end
        self._bar = None
        if not self.enabled:
            return
        stream = sys.stderr if stream is None else stream
        live = _live(stream)
        if self.by_time:
            size, unit = max(float(t_end) - self.t0, 1e-300), "s"
            fmt = "{l_bar}{bar}| {info} [{elapsed}<{remaining}]"
        else:
            size, unit = max(int(total), 1), "step"
            fmt = ("{l_bar}{bar}| {n_fmt}/{total_fmt} steps, {info} "
                   "[{elapsed}<{remaining}, {rate_fmt}]")
        self._bar = _Bar(total=size, unit=unit, bar_format=fmt,
                         file=stream if live else _LogLines(stream),
                         mininterval=0.1 if live else LOG_SECONDS, ascii=not live,
                         ncols=None if live else 100, dynamic_ncols=live,
                         delay=QUIET_SECONDS if enabled is None else 0.0,
                         info=self._info(0, self.t0))

    def _info(self, done, t):
        end = "?" if self.t_end is None else f"{self.t_end:.4g}"
        info = f"t = {t:.4g}/{end} s"
        return f"{info}, {done} steps" if self.by_time else info

    def update(self, done, sim_time=None, force=False):
        """Show ``done`` steps taken and the simulated time ``sim_time`` [s]
        (redrawn at most every 0.1 s on a terminal)."""
        bar = self._bar
        if bar is None:
            return
        t = self.t0 if sim_time is None else float(sim_time)
        bar.info = self._info(done, t)
        value = min(t - self.t0, bar.total) if self.by_time else done
        if force:
            bar.n = value
            bar.refresh()
        else:
            bar.update(value - bar.n)

    def close(self, done, sim_time=None):
        """Final state and a new line (nothing if the bar was never shown)."""
        bar = self._bar
        if bar is None:
            return
        t = self.t0 if sim_time is None else float(sim_time)
        bar.info = self._info(done, t)
        bar.n = min(t - self.t0, bar.total) if self.by_time else done
        bar.close()
        self._bar = None
