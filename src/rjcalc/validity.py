"""Where a result leaves the range its model was derived for: the warnings every analysis gives.

* The film model's geometry: the short-bearing (Ocvirk) film is derived for ``L/D -> 0`` and
  the long-bearing (Sommerfeld, Gümbel) film for ``L/D -> infinity``; both overestimate the film
  force elsewhere (docs/physics.md, "Range of validity"). The ``finite`` film solves the 2-D
  Reynolds equation for the bearing's own L/D and has no such warning; an L/D outside its
  database's range is rejected by :class:`~rjcalc.model.Bearing` instead.
* Unsettled time integration: a run called synchronous whose steady window still changes.
* The clearance: a relative clearance ``psi = 2C/d`` outside the range of real plain bearings
  (:data:`RELATIVE_CLEARANCE_RANGE`) is most likely a unit slip, and far from every published
  bearing the results could be checked against.
* Thin films: at eccentricity ratios of :data:`~rjcalc.film.forces.NEAR_CONTACT_ECCENTRICITY`
  and above the isoviscous rigid-surface film is at its limit.
* The linear shaft: a flexible shaft is a linear spring (small-deflection beam theory); a whip
  that bends it by a sizeable fraction of its diameter is outside that model.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .film.forces import NEAR_CONTACT_ECCENTRICITY
from .model import Bearing, System
from .transient.equations import SELF_EXCITED_SHARE
from .transient.integrate import TransientResult

#: L/D above which the short-bearing (Ocvirk) film is a rough approximation.
SHORT_BEARING_MAX_L_OVER_D = 0.5
#: L/D below which the infinitely-long (Sommerfeld/Gümbel) film is a rough approximation.
LONG_BEARING_MIN_L_OVER_D = 2.0


def film_model_warnings(system: System) -> list[str]:
    """Where the chosen film model is used outside the geometry it was derived for."""
    bearing = system.bearing
    ratio = bearing.length / bearing.diameter
    if bearing.film_model.startswith("short") and ratio > SHORT_BEARING_MAX_L_OVER_D:
        return [
            f"film_model: the short-bearing film is derived for L/D -> 0 and is approximate at "
            f"L/D = {ratio:.3g} (> {SHORT_BEARING_MAX_L_OVER_D}); it overestimates the film force"
        ]
    if bearing.film_model.startswith("long") and ratio < LONG_BEARING_MIN_L_OVER_D:
        return [
            f"film_model: the long-bearing film is derived for L/D -> infinity and is "
            f"approximate at L/D = {ratio:.3g} (< {LONG_BEARING_MIN_L_OVER_D}); it "
            "overestimates the film force"
        ]
    return []


#: Mean relative bearing clearances ``psi = (D_bore - d) / d = 2C/d`` [-] of the system of fits
#: for metallic plain bearings in general engineering, ISO 12129-1 (Plain bearings: tolerances,
#: fits and bearing clearance), scope: 0.56 per mille to 3.15 per mille.
RELATIVE_CLEARANCE_RANGE = (0.56e-3, 3.15e-3)


def clearance_warning(bearing: Bearing) -> list[str]:
    """A warning when the relative clearance ``psi = 2C/d`` [-] (``C`` radial clearance, ``d``
    journal diameter, both [m]) lies outside :data:`RELATIVE_CLEARANCE_RANGE`: the film models
    hold for any clearance, but such a bearing is unlike the ones they were validated on (small
    test rigs, like the paper's at 6 per mille, sit above it), and a clearance far outside is
    most often a millimetre typed for a metre."""
    psi = 2.0 * bearing.radial_clearance / bearing.diameter
    lo, hi = RELATIVE_CLEARANCE_RANGE
    if lo <= psi <= hi:
        return []
    side = "below" if psi < lo else "above"
    return [
        f"clearance: the relative clearance 2C/d = {1e3 * psi:.3g} per mille "
        f"(C = {1e3 * bearing.radial_clearance:.3g} mm, d = {1e3 * bearing.diameter:.3g} mm) is "
        f"{side} {1e3 * lo:g}-{1e3 * hi:g} per mille, the range of ISO 12129-1's fits for plain "
        "bearings: an unusual bearing (or a unit slip: bearing.radial_clearance_m is the radial "
        "clearance in metres)"
    ]


def bearing_warnings(system: System) -> list[str]:
    """The bearing's geometry against its film model and against real bearings."""
    return film_model_warnings(system) + clearance_warning(system.bearing)


def near_contact_warning(max_eps: float | None) -> list[str]:
    """A warning when the eccentricity ratio reaches the near-contact bound."""
    if max_eps is not None and max_eps >= NEAR_CONTACT_ECCENTRICITY:
        return [
            f"near_contact: eccentricity ratio reaches {max_eps:.3g} (>= "
            f"{NEAR_CONTACT_ECCENTRICITY}): the film is thin, the isoviscous rigid-surface "
            "model is at its limit"
        ]
    return []


#: A synchronous run whose orbit still changes by more than this over the steady window
#: (``steady_change``, relative) is not settled: twice the 0.5 % agreement the fast methods are
#: held to, so that a warned-of run is one whose amplitude cannot serve as a reference.
SETTLED_CHANGE = 0.01


def unsettled_warning(result: TransientResult) -> list[str]:
    """A run called synchronous whose steady window still carries a large non-synchronous share,
    or whose orbit still changes over the window (a slow drift, e.g. of a soft support, that the
    spectrum puts in its mean), is a start transient that has not died out (the regime rule of
    :mod:`rjcalc.transient.spectrum` calls decaying content synchronous): its amplitudes are
    not yet the steady ones."""
    if result.regime != "synchronous":
        return []
    share, change = result.nonsynchronous_fraction, result.steady_change
    if share > SELF_EXCITED_SHARE:
        return [
            f"not settled: {share:.0%} of the steady window's motion is non-synchronous and "
            "decaying; amplitudes are not steady yet: simulate more revolutions"
        ]
    if change > SETTLED_CHANGE:
        return [
            f"not settled: the orbit still changes by {change:.1%} over the steady window; "
            "amplitudes are not steady yet: simulate more revolutions"
        ]
    return []


#: A shaft bent by more than this fraction of its diameter leaves the linear-shaft model.
SHAFT_DEFLECTION_LIMIT = 0.1


def shaft_range_warning(
    system: System, rotor_amplitude: npt.ArrayLike, journal_amplitude: npt.ArrayLike
) -> list[str]:
    """A warning when the shaft's deflection leaves the linear-shaft model.

    The shaft is a linear spring ``ks`` (Euler-Bernoulli beam, small deflection). With ends that
    cannot move apart, bending by ``delta`` also stretches it; the membrane stiffness this adds
    grows as ``(delta / r_g)^2``, ``r_g = d / 4`` the radius of gyration of a round shaft
    (Timoshenko, Young & Weaver, *Vibration Problems in Engineering*, 1974, §5.16). It is some
    per cent of ``ks`` at ``delta = SHAFT_DEFLECTION_LIMIT * d``, and bending stress and contact
    with seals or the casing matter long before that. The deflection is bounded below by the
    disk's orbit radius less the journal's, ``max(rotor - journal)`` [m] over the points given
    (arrays, NaN ignored); the shaft diameter is taken as the journal diameter ``d``. Rigid
    shafts are not checked.
    """
    if system.rotor.rigid_shaft:
        return []
    gap = np.asarray(rotor_amplitude, dtype=float) - np.asarray(journal_amplitude, dtype=float)
    gap = gap[np.isfinite(gap)]
    if gap.size == 0:
        return []
    deflection, diameter = float(np.max(gap)), system.bearing.diameter
    if deflection <= SHAFT_DEFLECTION_LIMIT * diameter:
        return []
    return [
        f"shaft_range: the shaft bends by at least {1e3 * deflection:.3g} mm, "
        f"{deflection / diameter:.2g} of its diameter ({1e3 * diameter:.3g} mm, the journal's; "
        f"limit {SHAFT_DEFLECTION_LIMIT}): beyond the linear-shaft model (its stretching "
        "stiffens it, and the bending stress is high); such amplitudes are indicative only"
    ]
