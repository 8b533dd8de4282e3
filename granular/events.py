"""Scheduled events: actions a scene runs at given simulated times (e.g. pull a baffle).

The package's own actions are data (:class:`Event` subclasses such as
:class:`RemoveWall`), so a simulation that has them pending can be saved
(:mod:`granular.restart`); any callable ``action(sim)`` of the user's can be scheduled too,
and is re-attached after a restart.
"""
from .errors import InputError, checked_number


class Event:
    """Base of the package's own scheduled actions: data that can be saved."""

    def __call__(self, sim):
        raise NotImplementedError

    def __repr__(self):
        fields = ", ".join(f"{k}={v!r}" for k, v in vars(self).items())
        return f"{type(self).__name__}({fields})"


class RemoveWall(Event):
    """Take wall ``index`` out of the scene (``sim.remove_wall(index)``)."""

    def __init__(self, index):
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise InputError(f"RemoveWall: index={index!r} must be a wall's index (an "
                             "integer >= 0).")
        self.index = index

    def __call__(self, sim):
        sim.remove_wall(self.index)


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

    def users(self):
        """The pending ``(time, action)`` whose action is not one of the package's
        :class:`Event` s (a user's function)."""
        return [(t, a) for t, a in self.pending if not isinstance(a, Event)]
