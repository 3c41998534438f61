"""Studies over many analyses: design optimisation."""

from .optimize import DesignResult, Evaluation, Variable, minimize_design

__all__ = ["DesignResult", "Evaluation", "Variable", "minimize_design"]
