"""Amplitude–frequency characteristics: the exact vertical method, harmonic balance of loaded
rotors with time integration beyond the onset, and the paper's corrected estimator."""

from .circular import CircularAfc, vertical_afc
from .loaded import LoadedAfc, loaded_afc
from .paper import PaperResult, paper_afc

__all__ = ["CircularAfc", "LoadedAfc", "PaperResult", "loaded_afc", "paper_afc", "vertical_afc"]
