"""Pictures of a simulation (matplotlib, imported lazily by the functions that need it)."""
from .balls import plot_balls

__all__ = ["plot_balls"]
