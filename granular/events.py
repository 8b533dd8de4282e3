"""Scheduled events: actions a scene runs at given simulated times (e.g. pull a baffle)."""
from .errors import InputError, checked_number


class Events:
    """Actions ``action(sim)`` kept in time order, fired once their time has come."""

    def __init__(self):
        self.pending = []

    def at(self, time, action):
        """Schedule ``action(sim)`` at simulated ``time`` [s]."""
        if not callable(action):
            raise InputError(f"at: action={action!r} must be callable as action(sim).")
        time = checked_number("at", "time", time, fix="Give the time in seconds.")
        self.pending.append((time, action))
        self.pending.sort(key=lambda e: e[0])

    def fire_due(self, sim):
        """Run, in order, every action whose time is at or before ``sim.time``."""
        while self.pending and self.pending[0][0] <= sim.time + 1e-12 * sim.dt:
            _, action = self.pending.pop(0)
            action(sim)
