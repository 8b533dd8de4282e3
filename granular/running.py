"""Running many cycles: step counts, callbacks, a progress bar, threads and Ctrl-C."""
import contextlib
import math
import signal
import threading

import numba

from .errors import InputError, checked_int, checked_number


def steps_for(sim, steps, time):
    """The number of cycles asked for by ``steps`` or ``time`` [s] (exactly one given).

    ``time`` counts from where the last ``run(time=...)`` was asked to end, when the clock
    stands within that step: ``run(time=T)`` k times runs the cycles of one
    ``run(time=k*T)``, not k roundings up.
    """
    if (steps is None) == (time is None):
        raise InputError("run: give exactly one of steps= or time= [s].")
    if time is None:
        sim._asked = None
        return checked_int("run", "steps", steps, low=0,
                           fix="Give a whole number of cycles.")
    time = checked_number("run", "time", time, low=0.0, fix="Give a duration in seconds.")
    asked = getattr(sim, "_asked", None)
    start = asked if asked is not None and 0.0 <= sim.time - asked < sim.dt else sim.time
    sim._asked = start + time
    return max(steps_in(sim._asked - sim.time, sim.dt), 0)


def steps_in(duration, dt):
    """Cycles of ``dt`` [s] that cover ``duration`` [s] (rounded up)."""
    return int(math.ceil(duration / dt - 1e-9))


def run_cycles(sim, steps, progress=False, callback=None, every=1):
    """Run ``steps`` cycles of ``sim`` (see ``Simulation.run``); returns the cycles run."""
    every = checked_int("run", "every", every, low=1, fix="Call back every N cycles.")
    if callback is not None and not callable(callback):
        raise InputError(f"run: callback={callback!r} must be callable as callback(sim) "
                         "(return True to stop).")
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=steps, unit="cycle", mininterval=0.5)
    done = 0
    interrupt = _DeferredInterrupt()
    try:
        with threads_set(sim.threads):
            while done < steps:
                sim.cycle()
                done += 1
                if bar is not None and done % 100 == 0:
                    bar.update(100)
                if callback is not None and done % every == 0 and callback(sim):
                    break
                if interrupt.requested:
                    raise KeyboardInterrupt(f"stopped after a complete cycle at t = "
                                            f"{sim.time:.6g} s; the state is consistent")
    finally:
        interrupt.restore()
        if bar is not None:
            bar.update(done % 100)
            bar.close()
    return done


@contextlib.contextmanager
def threads_set(count):
    """numba's thread count set to ``count`` inside the block."""
    restore = numba.get_num_threads()
    numba.set_num_threads(count)
    try:
        yield
    finally:
        numba.set_num_threads(restore)


def thread_count(threads, n_balls, parallel_min):
    """Threads for the kernels: 1 below ``parallel_min`` balls (waking threads costs more
    than it gains there), else all of numba's; a given count is checked."""
    if threads is None:
        return 1 if n_balls < parallel_min else numba.config.NUMBA_NUM_THREADS
    return checked_int("Simulation", "threads", threads, low=1,
                       high=numba.config.NUMBA_NUM_THREADS, fix="(numba's thread count)")


class _DeferredInterrupt:
    """Ctrl-C during a run takes effect between cycles, never inside one, so an
    interrupted simulation keeps a consistent state (positions, velocities and forces of
    one instant) and can be measured, saved or continued."""

    def __init__(self):
        self.requested = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum, frame):
        if self.requested:                       # a second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self.requested = True

    def restore(self):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None
