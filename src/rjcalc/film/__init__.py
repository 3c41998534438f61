"""Film forces of the plain journal bearing and their one linearisation."""

from .forces import (
    ECCENTRICITY_LIMIT,
    NEAR_CONTACT_ECCENTRICITY,
    film_force,
    film_force_polar,
    force_scale,
)
from .linearisation import film_coefficients, film_force_derivatives

__all__ = [
    "ECCENTRICITY_LIMIT",
    "NEAR_CONTACT_ECCENTRICITY",
    "film_coefficients",
    "film_force",
    "film_force_derivatives",
    "film_force_polar",
    "force_scale",
]
