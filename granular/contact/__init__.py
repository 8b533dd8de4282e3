"""Contact laws (force-displacement, Eqs. 4-10) and the kernels that apply them to pairs."""
from .linear import LinearModel

__all__ = ["LinearModel"]
