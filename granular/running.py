"""Running many cycles: step counts, callbacks, a progress bar, threads and Ctrl-C."""
import contextlib
import math
import numbers
import signal
import threading

import numba
import numpy as np

from .errors import InputError


def steps_for(sim, steps, time):
    """The number of cycles asked for by ``steps`` or ``time`` [s] (exactly one given)."""
    if (steps is None) == (time is None):
        raise InputError("run: give exactly one of steps= or time= [s].")
    if time is not None:
        time = float(time)
        if not (time >= 0 and math.isfinite(time)):
            raise InputError(f"run: time={time} must be a finite duration >= 0 [s].")
        steps = int(math.ceil(time / sim.dt - 1e-9))
    if isinstance(steps, (bool, np.bool_)) or not (
            isinstance(steps, numbers.Integral)
            or (isinstance(steps, numbers.Real) and float(steps).is_integer())):
        raise InputError(f"run: steps={steps!r} must be a whole number (an integer >= 0).")
    steps = int(steps)
    if steps < 0:
        raise InputError(f"run: steps={steps} must be >= 0.")
    return steps


def run_cycles(sim, steps, progress=False, callback=None, every=1):
    """Run ``steps`` cycles of ``sim`` (see ``Simulation.run``); returns the cycles run."""
    every = max(int(every), 1)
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
    if not 1 <= int(threads) <= numba.config.NUMBA_NUM_THREADS:
        raise InputError(f"Simulation: threads={threads} must be between 1 and "
                         f"{numba.config.NUMBA_NUM_THREADS} (numba's thread count).")
    return int(threads)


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
