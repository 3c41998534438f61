"""Harmonic balance of loaded rotors: AFT film forces, the residual, Hill stability."""

from .balance import HbmAfc, hbm_afc

__all__ = ["HbmAfc", "hbm_afc"]
