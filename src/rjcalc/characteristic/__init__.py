"""Amplitude–frequency characteristics: one entry point (:func:`afc`), one result
(:class:`AfcResult`) for the exact vertical method, harmonic balance of loaded rotors with time
integration beyond the onset, the paper's corrected estimator and time integration alone."""

from ..branches import AfcBranch
from .circular import vertical_afc
from .loaded import loaded_afc
from .methods import METHODS, AfcOptions, afc, resolve_method
from .paper import PaperResult, paper_afc, paper_method
from .result import AfcResult, AfcSummary, Event, Run, Zone
from .summary import summarise

__all__ = [
    "METHODS",
    "AfcBranch",
    "AfcOptions",
    "AfcResult",
    "AfcSummary",
    "Event",
    "PaperResult",
    "Run",
    "Zone",
    "afc",
    "loaded_afc",
    "paper_afc",
    "paper_method",
    "resolve_method",
    "summarise",
    "vertical_afc",
]
