"""Running a Simulation: ``run``, ``run_until`` and ``settle``, and the runner
the C loop calls back into every ``every`` steps (progress bar, output
file, snapshots, checkpoints, the user's callback).

The functions take the Simulation first; ``Simulation`` exposes them as its
methods of the same names.
"""
import math
import os
import warnings

from ._core import (INT64_MAX, InvalidInputError, as_count, as_number, as_real, error_from,
                    ffi, lib)

__all__ = ["run", "run_until", "settle", "run_counts", "NotSettledWarning"]


class NotSettledWarning(RuntimeWarning):
    """``Simulation.settle`` reached max_steps before the kinetic energy ratio fell below tol."""


def run_counts(steps, every):
    """``steps`` and ``every`` of a run, checked (integers >= 0, within int64);
    the one check for the Python API and the ``[run]`` table of scene files."""
    return as_count(steps, "steps"), as_count(every, "every")


@ffi.def_extern(error=1)
def _pympm_run_callback(user, step, time):
    """C -> Python trampoline for mpm_run_spec.callback (never raises)."""
    runner = ffi.from_handle(user)
    try:
        return 1 if runner(int(step), float(time)) else 0
    except BaseException as exc:  # stored and re-raised after mpm_sim_run
        runner.exc = exc
        return 1


class _Runner:
    """State of one mpm_sim_run call as seen by the callback."""

    def __init__(self, sim, step0, total, callback, every, bar, writer, snapshots=(),
                 checkpoint=None, checkpoint_every=0, phase=None):
        self.sim, self.step0, self.total = sim, step0, total
        # `every` counts from this step (the run's start; 0 for a resumed run)
        self.phase = step0 if phase is None else phase
        self.callback, self.every, self.bar, self.writer = callback, every, bar, writer
        self.snapshots = list(snapshots)  # times still to write, ascending [s]
        self.checkpoint, self.checkpoint_every = checkpoint, checkpoint_every
        self.exc = None
        self.stopped = False

    def __call__(self, step, time):
        done = step - self.step0
        if self.bar is not None:
            self.bar.update(done, time)
        if self.checkpoint_every and step % self.checkpoint_every == 0:
            from .checkpoint import save
            save(self.sim, self.checkpoint)
        if self.snapshots and self.writer is not None:
            # the first state at or past each requested time (the callback
            # runs every step while snapshot times are pending)
            written = False
            while self.snapshots and time >= self.snapshots[0] - 1e-9 * max(1.0, abs(time)):
                self.snapshots.pop(0)
                if not written:
                    self.writer.write(self.sim)
                    written = True
        if self.every and (step - self.phase) % self.every == 0:
            if self.writer is not None:
                self.writer.write(self.sim)
            if self.callback is not None:
                stop = self.callback(self.sim, step, time)
                self.sim._validate_after_callback(step)
                if stop:
                    self.stopped = True
                    return 1
        return 0


def run(sim, steps, every=0, callback=None, progress=None, stop_ratio=0.0,
        max_energy_growth=0.0, output=None, t_end=None, snapshots=None, checkpoint=None,
        checkpoint_every=0, append=False):
    """Advance ``steps`` time steps.

    Parameters
    ----------
    steps : int
        Steps to take, >= 0.
    every : int, default 0
        Call ``callback``, write ``output`` and test ``stop_ratio`` and
        ``max_energy_growth`` every ``every`` steps; 0 = never.
    callback : callable(sim, step, time) -> bool, optional
        Returning True stops the run (normally, no exception).  An
        exception raised inside is re-raised after the C run returns.
    progress : bool or None
        tqdm progress bar on stderr (terminal, Jupyter or log file); None:
        only once the run has taken a second; False: never.
    stop_ratio : float, default 0
        > 0: stop once kinetic < stop_ratio * strain energy.
    max_energy_growth : float, default 0
        > 0: raise UnstableError when kinetic + strain energy exceeds this
        factor times its value at the start of the run plus the work
        gravity has done since.
    output : str or path-like, optional
        HDF5 file (plus ``.xdmf`` sidecar): the initial state, every
        ``every`` steps, and the final state (also after a failure).
    t_end : float, optional
        Stop at this time [s], the last step shortened to end on it.
    snapshots : sequence of float, optional
        With ``output``: also write the first state at or after each of
        these times [s] (e.g. the figure times of a report), besides the
        ``every``-step ones.
    checkpoint : str or path-like, optional
        Checkpoint file (:mod:`pympm.checkpoint`), rewritten atomically
        at every step number divisible by ``checkpoint_every`` and at the
        end of the run; :meth:`resume` continues from it bit for bit.
    checkpoint_every : int, default 0
        Steps between checkpoints (0: only at the end).
    append : bool, default False
        Continue the ``output`` file instead of overwriting it (a run
        resumed from a checkpoint): snapshots after the current step
        are dropped and written again, and ``every`` counts from step 0
        as in the run it continues.

    Returns
    -------
    int
        Steps taken (fewer than ``steps`` if stopped early).

    Raises
    ------
    BoundsError, JacobianError, NonFiniteError, ConvergenceError,
    UnstableError, InvalidInputError
        From the C core; ``.step`` and ``.particle`` say where.
    """
    steps, every = run_counts(steps, every)
    stop_ratio = as_number(stop_ratio, "stop_ratio")
    max_energy_growth = as_number(max_energy_growth, "max_energy_growth")
    if t_end is not None:
        t_end = as_number(t_end, "t_end")
    try:
        times = [as_real(t, "snapshots") for t in (snapshots if snapshots is not None else ())]
    except TypeError:
        raise InvalidInputError(f"snapshots: expected a sequence of times [s], "
                                f"got {snapshots!r}") from None
    checkpoint_every = as_count(checkpoint_every, "checkpoint_every")
    if checkpoint is None and checkpoint_every:
        raise InvalidInputError("checkpoint: checkpoint_every needs the checkpoint file")
    if checkpoint is not None:
        checkpoint = os.fspath(checkpoint)
    if callback is not None and not callable(callback):
        raise InvalidInputError("callback: must be callable(sim, step, time)")
    if callback is not None and every == 0:
        raise InvalidInputError("every: a callback needs every > 0")
    if stop_ratio and every == 0:
        raise InvalidInputError("every: stop_ratio is tested every `every` steps; set every > 0")
    if max_energy_growth and every == 0:
        raise InvalidInputError("every: max_energy_growth is tested every `every` steps; "
                                "set every > 0")

    from .io import RunWriter
    from .progress import ProgressBar
    bar = (ProgressBar(steps, progress, t0=sim.time, t_end=t_end, dt=sim.solver["dt"])
           if progress is not False else None)
    if bar is not None and not bar.enabled:
        bar = None
    writer = RunWriter(output, sim, append=bool(append)) if output is not None else None
    if snapshots is not None and writer is None:
        raise InvalidInputError("snapshots: needs output (the file to write them to)")
    pending = sorted(t for t in times if t > sim.time)
    step0 = sim.step
    c_every = every
    if bar is not None and every == 0:
        c_every = max(1, min(steps // 200, 100))
    if pending:
        c_every = 1  # the callback looks at every step while snapshots are pending
        # (the energy tests stay at `every`: check_every below)
    if checkpoint_every:
        c_every = math.gcd(c_every, checkpoint_every)
    if append and c_every:
        # a resumed run keeps the rhythm of the run it continues: `every`
        # counts from step 0 (the C loop counts from this run's start)
        c_every = math.gcd(c_every, step0) or c_every
    runner = _Runner(sim, step0, steps, callback, every, bar, writer, pending, checkpoint,
                     checkpoint_every, phase=0 if append else None)
    handle = ffi.new_handle(runner)
    spec = ffi.new("mpm_run_spec *")
    spec.n_steps = steps
    spec.every = c_every
    if c_every and (callback is not None or writer is not None or bar is not None
                    or checkpoint_every):
        spec.callback = lib._pympm_run_callback
        spec.user = handle
    spec.stop_ratio = float(stop_ratio)
    spec.max_energy_growth = float(max_energy_growth)
    spec.t_end = 0.0 if t_end is None else float(t_end)
    spec.check_every = every  # the energy tests keep the caller's period
    done = ffi.new("int64_t *", 0)
    status = lib.MPM_OK
    try:
        if writer is not None and not (append and writer.last_step is not None):
            writer.write(sim)
        status = lib.mpm_sim_run(sim._ctx, sim._ptr, spec, done)
        if runner.exc is not None:
            raise runner.exc
        if status == lib.MPM_EINTR and runner.stopped:
            status = lib.MPM_OK
        if status == lib.MPM_OK:
            # the last step moved the particles after its bounds check
            status = lib.mpm_sim_check_bounds(sim._ctx, sim._ptr)
        err = error_from(status, sim._ctx) if status != lib.MPM_OK else None
        if writer is not None:
            if err is not None or writer.last_step != sim.step:
                writer.write(sim, status="ok" if err is None else type(err).__name__)
        if err is not None:
            raise err
        if checkpoint is not None:
            from .checkpoint import save
            save(sim, checkpoint)
    finally:
        if bar is not None:
            bar.close(sim.step - step0, sim.time)
        if writer is not None:
            writer.close()
    del handle
    return int(done[0])


def run_until(sim, t_end, **kwargs):
    """Run to time ``t_end`` [s]; see :meth:`run`.  With a fixed dt:
    round((t_end - time) / dt) steps; with dt = "auto": until the time
    reaches t_end (the last step shortened)."""
    t_end = as_number(t_end, "t_end")
    if t_end < sim.time:
        raise InvalidInputError(f"t_end: {t_end} is before the current time {sim.time}")
    if sim.solver["dt"] == "auto":
        return sim.run(10 ** 12, t_end=t_end, **kwargs)
    dt = sim.solver["dt"]
    steps = round((t_end - sim.time) / dt)
    if steps > INT64_MAX:
        raise InvalidInputError(f"t_end: {t_end} s is more than 2^63 steps of {dt} s away")
    return sim.run(steps, **kwargs)


def settle(sim, tol=1e-6, max_steps=100000, every=100, damping=0.5, pic=0.0, **kwargs):
    """Damp the motion to a quasi-static state.

    Runs with local damping ``damping`` and PIC fraction ``pic`` until
    kinetic < tol * strain energy (tested every ``every`` steps) or
    ``max_steps``; then restores both settings.  The damping acts on the
    grid; particle velocity components the grid does not see (the FLIP
    null space) are removed only by the PIC part, so settling with pure
    FLIP (``pic=0``) can stall above a tight ``tol``; but PIC is so
    dissipative that the kinetic-energy test can stop a slow creep that
    is still far from equilibrium (measured: a column's stress error
    rose from 1.3 % to 15 %), so the default stays FLIP.  Warns with
    NotSettledWarning if not settled.

    Returns
    -------
    int
        Steps taken.
    """
    tol = as_number(tol, "tol")
    max_steps = as_count(max_steps, "max_steps")
    old = {"damping": sim.solver["damping"], "pic": sim.solver["pic"]}
    sim.set_solver(damping=damping, pic=pic)
    try:
        done = sim.run(max_steps, every=every, stop_ratio=tol, **kwargs)
    finally:
        sim.set_solver(**old)
    if done >= max_steps:
        e = sim.energy()
        warnings.warn(f"settle: not settled after {done} steps (kinetic {e['kinetic']:.3g} "
                      f"vs tol * strain {tol * e['strain']:.3g} J/m)", NotSettledWarning,
                      stacklevel=2)
    return done
