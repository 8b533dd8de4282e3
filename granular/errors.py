"""Exceptions raised by granular: every message names what is wrong and how to fix it."""


class GranularError(Exception):
    """Base class of granular's own errors."""


class InputError(GranularError, ValueError):
    """Bad input, found in Python before any compiled kernel runs."""


class StabilityError(GranularError, RuntimeError):
    """The run stopped because it would no longer be physically meaningful.

    Raised when a step moves a ball too far, an overlap grows beyond what the contact law
    can represent, or a value becomes NaN/inf. The simulation keeps the state it had at
    the end of the last completed step, so nothing computed is lost.
    """


class DomainError(GranularError, RuntimeError):
    """A ball left the model domain and the scene asked for an error (``on_exit='error'``)."""
