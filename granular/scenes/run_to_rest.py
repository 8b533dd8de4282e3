"""Running a scene until it rests: chunks, watchers, checkpoints and resuming.

:class:`RunToRest` runs a simulation in chunks of ``check_every`` [s] of model time until
its ``at_rest(sim)`` says so or ``max_time`` is reached, recording a row after each chunk.
On the way it calls *watchers* (objects with ``interval_s``, simulated seconds between
calls, ``__call__(sim)`` and optionally ``finish(sim)``: a VTK series, a movie) and writes
restart files (``checkpoint``, every ``checkpoint_every`` seconds of wall-clock time, on
Ctrl-C and at the end). The run itself is saved with the simulation, so a resumed run
(:func:`read_run`) finishes its chunk and goes on: the same cycles, bitwise, as a run never
stopped.
"""
import math
import time as wall_clock

from ..errors import InputError, checked_number
from ..restart import read, save
from ..running import steps_in


class RunToRest:
    """``sim`` run until ``at_rest(sim)`` (after ``min_time`` [s]) or ``max_time`` [s].

    ``record(sim)`` gives the row kept after each chunk (``rows``); ``job`` is any
    picklable data the caller keeps with the run (saved in checkpoints).
    """

    def __init__(self, sim, max_time, check_every, at_rest, record, min_time=0.3, job=None):
        self.sim = sim
        self.max_time = float(max_time)
        self.check_every = float(check_every)
        self.at_rest = at_rest
        self.record = record
        self.min_time = float(min_time)
        self.job = job
        self.rows = [record(sim)]
        self.chunk_end = None      # the step the current chunk ends at
        self.reason = None         # 'rest', 'time cap', or None while running
        self.wall_s = 0.0          # wall-clock seconds of every session so far

    def run(self, progress=False, watchers=(), checkpoint=None, checkpoint_every=600.0):
        """Run to the end; returns the end reason (``'rest'``, ``'time cap'`` or
        ``'interrupted'``: Ctrl-C, the state kept and checkpointed)."""
        watchers = Watchers(self.sim, watchers)
        saver = Checkpoints(checkpoint, checkpoint_every)
        bar = Progress(self.max_time, self.sim.time) if progress else None
        start = wall_clock.perf_counter()
        interrupted = False
        try:
            while self.reason is None:
                self._chunk(watchers, bar)
                self.wall_s += wall_clock.perf_counter() - start
                start = wall_clock.perf_counter()
                saver.maybe(self)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            self.wall_s += wall_clock.perf_counter() - start
            if bar is not None:
                bar.close(self.sim.time, self.reason)
        saver.write(self)
        if interrupted:
            return "interrupted"
        watchers.finish()
        return self.reason

    def _chunk(self, watchers, bar):
        sim = self.sim
        if sim.time >= self.max_time - 1e-12:
            self.reason = "time cap"
            return
        if self.chunk_end is None:
            duration = min(self.check_every, self.max_time - sim.time)
            self.chunk_end = sim.steps + steps_in(duration, sim.dt)
        before = sim.time
        watchers.run_to(self.chunk_end)
        self.chunk_end = None
        self.rows.append(self.record(sim))
        if bar is not None:
            bar.advance(sim.time - before)
        if sim.time > self.min_time and self.at_rest(sim):
            self.reason = "rest"
        elif sim.time >= self.max_time - 1e-12:
            self.reason = "time cap"


def read_run(path, threads=None):
    """``(sim, run)``: the :class:`RunToRest` saved in the checkpoint ``path``, ready to
    :meth:`~RunToRest.run` on (``threads``: the kernels' thread count from now on)."""
    sim, run = read(path, threads)
    if not isinstance(run, RunToRest):
        raise InputError(f"resume: {str(path)!r} is a restart file of a simulation, not of "
                         "a run to rest (written by a checkpoint); load it with gr.load.")
    return sim, run


class Watchers:
    """Calls each watcher at the start, then at the first cycle at or after each multiple
    of its ``interval_s`` [s] of model time."""

    def __init__(self, sim, watchers):
        self.sim = sim
        self.watchers = list(watchers)
        for w in self.watchers:
            interval = getattr(w, "interval_s", None)
            if not callable(w) or interval is None or not interval > 0:
                raise InputError(f"watchers: {w!r} must be callable as watcher(sim) and "
                                 "have interval_s > 0 [s].")
        self.due = [self._next(w.interval_s, first=True) for w in self.watchers]
        self._call_due()

    def _next(self, interval, first=False):
        k = self.sim.time / interval
        return interval * (math.ceil(k - 1e-9) if first else math.floor(k + 1e-9) + 1)

    def _call_due(self):
        for k, w in enumerate(self.watchers):
            if self.sim.time >= self.due[k] - 1e-9 * w.interval_s:
                w(self.sim)
                self.due[k] = self._next(w.interval_s)

    def run_to(self, step):
        """Cycles up to step number ``step``, calling the watchers on the way."""
        left = step - self.sim.steps
        if left > 0:
            self.sim.run(steps=left, callback=self._callback if self.watchers else None)

    def _callback(self, sim):
        self._call_due()

    def finish(self):
        for w in self.watchers:
            if hasattr(w, "finish"):
                w.finish(self.sim)


class Checkpoints:
    """Restart files of a run: every ``every`` [s] of wall-clock time, and on
    :meth:`write` (Ctrl-C, the end); ``path`` None writes none."""

    def __init__(self, path, every):
        if path is not None:
            every = checked_number("checkpoint", "checkpoint_every", every, low=0.0,
                                   low_inclusive=False, fix="Give wall-clock seconds.")
        self.path = path
        self.every = every
        self.last = wall_clock.monotonic()

    def maybe(self, run):
        if self.path is not None and wall_clock.monotonic() - self.last >= self.every:
            self.write(run)

    def write(self, run):
        if self.path is not None:
            save(run.sim, self.path, meta=run)
            self.last = wall_clock.monotonic()


class Progress:
    """A tqdm bar in seconds of model time, ending at 100 % when the run rests."""

    def __init__(self, max_time, now):
        from tqdm.auto import tqdm
        self.bar = tqdm(total=max_time, initial=now, unit="s", mininterval=0.5,
                        bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s of model time "
                                   "[{elapsed}<{remaining}{postfix}]")

    def advance(self, seconds):
        self.bar.update(seconds)

    def close(self, now, reason):
        if reason == "rest":               # the run is done: the bar says so
            self.bar.total = now
            self.bar.set_postfix_str("at rest")
        self.bar.n = now
        self.bar.refresh()
        self.bar.close()
