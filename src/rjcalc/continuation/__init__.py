"""Numerical continuation: pseudo-arclength through folds, and small problems on a grid."""

from .arclength import Branch, continue_branch, newton
from .grid import GridBranch, continue_on_grid, vector_newton

__all__ = ["Branch", "GridBranch", "continue_branch", "continue_on_grid", "newton", "vector_newton"]
