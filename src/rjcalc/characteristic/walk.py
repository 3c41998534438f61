"""The slow sweep through the branches of an AFC: what a run-up and a run-down show.

Both exact AFCs (the vertical rotor's circular orbits and whirl with unbalance, the loaded
rotor's synchronous orbits and whirl tori) give their branches as :class:`OrbitBranch`
(columnar, with the index of the requested speed at each point). :func:`walk` follows a slow
sweep through them by continuity, which gives the jumps at folds, the whirl onset and its
hysteresis; :func:`sweep_response` turns what it shows into the :class:`.result.Run`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..branches import AfcBranch
from ..film.forces import NEAR_CONTACT_ECCENTRICITY
from ..linear.rotating import STABILITY_TOL
from .result import Run
from .whirl_orbits import WhirlFamily


@dataclass(frozen=True)
class OrbitBranch(AfcBranch):
    """One branch of circular orbits (:class:`.result.AfcBranch`), columnar, in
    arclength order (speeds turn back at folds).

    kind: ``"synchronous"`` (unbalance orbit, whirl at the spin speed) or ``"whirl"`` (free
    circular whirl, no unbalance). speeds [rad/s]; rotor_amplitude (disk), journal_amplitude
    (journal, absolute), support_amplitude (sleeve) [m]: orbit radii; eccentricity_ratio
    ``|z_j - z_s|/C``; whirl_ratio: whirl frequency / spin speed (1 for synchronous); stable:
    no rotating-frame eigenvalue with positive real part; fold: refined fold points; grid:
    index of the requested speed (-1 for a fold or an end point off the grid); segment: the
    piece between folds; growth_rate (of :class:`.result.AfcBranch`): rotating-frame eigenvalues
    of a circular orbit, Floquet exponents of a whirl with unbalance, the neutral phase mode
    dropped. All (P,). status/message: how the continuation ended
    (0 end of the range, 2 stopped by the near-contact/centre guard, -1 failed); wall_ends:
    the points where the branch stopped at the eccentricity limit.

    kind ``"whirl"`` is whirl with unbalance (:mod:`.whirl_orbits`) for a rotor with
    unbalance, the free circular whirl (:mod:`.whirl`) without.
    """

    fold: np.ndarray
    grid: np.ndarray
    segment: np.ndarray
    status: int
    message: str
    wall_ends: tuple[int, ...] = ()


def family_branch(family: WhirlFamily) -> OrbitBranch:
    """A whirl-with-unbalance family (:mod:`.whirl_orbits`) as a branch."""
    return OrbitBranch(
        "whirl",
        family.speeds,
        family.rotor_amplitude,
        family.journal_amplitude,
        family.support_amplitude,
        family.eccentricity_ratio,
        family.whirl_ratio,
        family.growth_rate <= STABILITY_TOL * family.speeds,
        fold=family.fold,
        grid=family.grid,
        segment=family.segment,
        growth_rate=family.growth_rate,
        status=family.status,
        message=family.message,
        wall_ends=family.wall_ends,
    )


#: a (branch, point) pair: point ``point`` of ``branches[branch]``
_Option = tuple[int, int]


def _options(branches: list[OrbitBranch], kind: str, n_speeds: int) -> list[list[tuple[int, int]]]:
    """For each requested speed, the (branch, point) pairs of that kind at that speed."""
    opts: list[list[tuple[int, int]]] = [[] for _ in range(n_speeds)]
    for b, br in enumerate(branches):
        if br.kind == kind:
            for j in np.flatnonzero(br.grid >= 0):
                opts[br.grid[j]].append((b, int(j)))
    return opts


def _continuing(
    branches: list[OrbitBranch], options: list[_Option], current: _Option | None
) -> _Option | None:
    """The option on the same branch and segment as ``current``, or None."""
    if current is None:
        return None
    b0, j0 = current
    seg = branches[b0].segment[j0]
    same = [o for o in options if o[0] == b0 and branches[b0].segment[o[1]] == seg]
    return same[0] if same else None


def _pick(
    branches: list[OrbitBranch], options: list[_Option], current: _Option | None
) -> _Option | None:
    """The option continuing ``current``, else the nearest in eccentricity among the stable
    ones (a jump), else among all; None if there is none."""
    if not options:
        return None
    nxt = _continuing(branches, options, current)
    if nxt is not None:
        return nxt
    pool = [o for o in options if branches[o[0]].stable[o[1]]] or options
    eps0 = 0.0 if current is None else branches[current[0]].eccentricity_ratio[current[1]]
    return min(pool, key=lambda o: abs(branches[o[0]].eccentricity_ratio[o[1]] - eps0))


def walk(
    branches: list[OrbitBranch], order: np.ndarray, speeds: np.ndarray
) -> tuple[list[_Option | None], np.ndarray]:
    """Follow the slow sweep through the speeds in ``order``: (shown (S,) of (branch, point),
    self-excited (S,) bool).

    Synchronous while its orbit is stable (jumping at folds); when it loses stability the
    whirl takes over: the stable whirl orbit nearest in eccentricity to the orbit left (by
    continuity: the small orbit of a supercritical Hopf point, the large one where it is
    subcritical); the whirl stays while its branch continues stable, even where the
    synchronous orbit is stable again (hysteresis). Where no stable orbit exists, the nearest
    point where a whirl branch met the eccentricity limit (the motion runs into the wall:
    near contact), else the unstable synchronous orbit.
    """
    n_speeds = speeds.size
    sync = _options(branches, "synchronous", n_speeds)
    whirl = _options(branches, "whirl", n_speeds)
    walls = [(b, j) for b, br in enumerate(branches) for j in br.wall_ends]
    shown: list[_Option | None] = [None] * n_speeds
    excited = np.zeros(n_speeds, bool)
    cur_sync: _Option | None = None
    cur_whirl: _Option | None = None
    last: _Option | None = None
    for i in order:
        nxt = _continuing(branches, whirl[i], cur_whirl)
        cur_sync = _pick(branches, sync[i], cur_sync)
        if nxt is not None and branches[nxt[0]].stable[nxt[1]]:
            cur_whirl, shown[i], excited[i] = nxt, nxt, True
        elif cur_sync is not None and branches[cur_sync[0]].stable[cur_sync[1]]:
            cur_whirl, shown[i] = None, cur_sync
        else:
            stable_whirl = [o for o in whirl[i] if branches[o[0]].stable[o[1]]]
            excited[i] = True
            eps0 = 0.0 if last is None else branches[last[0]].eccentricity_ratio[last[1]]
            cur_whirl = min(
                stable_whirl,
                key=lambda o: abs(branches[o[0]].eccentricity_ratio[o[1]] - eps0),
                default=None,
            )
            wall = min(
                walls, key=lambda o: abs(branches[o[0]].speeds[o[1]] - speeds[i]), default=None
            )
            shown[i] = cur_whirl or wall or cur_sync
        last = shown[i] if shown[i] is not None else last
    return shown, excited


def sweep_response(
    branches: list[OrbitBranch],
    speeds: np.ndarray,
    shown: list[_Option | None],
    excited: np.ndarray,
) -> Run:
    """Columnar :class:`Run` of the points shown; NaN amplitudes where none exists; the whirl
    floor of a point on a whirl branch is the lowest speed of its piece between folds."""
    fields = (
        "rotor_amplitude",
        "journal_amplitude",
        "support_amplitude",
        "eccentricity_ratio",
        "whirl_ratio",
    )
    cols = {f: np.full(len(speeds), np.nan) for f in fields}
    floor = np.full(len(speeds), np.nan)
    for b, br in enumerate(branches):
        at = [(i, pt[1]) for i, pt in enumerate(shown) if pt is not None and pt[0] == b]
        if at:
            i, j = np.array(at).T
            for f in fields:
                cols[f][i] = getattr(br, f)[j]
            if br.kind == "whirl":
                lowest = {g: np.min(br.speeds[br.segment == g]) for g in np.unique(br.segment[j])}
                floor[i] = [lowest[g] for g in br.segment[j]]
    regime = np.where(excited, "self_excited", "synchronous").astype(object)
    regime[~(cols["eccentricity_ratio"] < NEAR_CONTACT_ECCENTRICITY)] = "near_contact"
    return Run(speeds, regime=regime, self_excited=excited, whirl_floor=floor, **cols)
