"""Pictures of a simulation (matplotlib, imported lazily by the functions that need it)."""
from .balls import plot_balls
from .figures import collapse_figure, fronts_figure, pour_figure
from .movie import CollapseMovie

__all__ = ["plot_balls", "pour_figure", "collapse_figure", "fronts_figure", "CollapseMovie"]
