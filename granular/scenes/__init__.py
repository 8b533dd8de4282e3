"""Ready-made scenes: piles poured into boxes (the demo), and later the paper's columns."""
from .pile import lattice_pile, settled_pile

__all__ = ["lattice_pile", "settled_pile"]
