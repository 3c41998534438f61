"""Constraints of a design study that are not single numbers of one analysis.

A speed band free of self-excited zones (an operating range): how much of the band the zones
cover, and, when none does, how far the nearest zone is, both normalised by the band's width
so that the optimiser's feasibility rules see a violation > 0 inside and < 0 outside.
"""

from __future__ import annotations

from collections.abc import Sequence


def band_overlap(
    zones: Sequence[tuple[float, float]], band: tuple[float, float], step: float
) -> tuple[float, float]:
    """``(covered, violation)`` of the band ``[a, b]`` by the zones ``[(start, end)]``.

    covered: the self-excited length inside the band, each touching zone counted at least
    ``step`` long (a zone of one grid speed still covers a step); violation: ``covered / width``
    when positive, else ``-gap / width`` with ``gap`` the distance to the nearest zone (the
    width when there is none). All speeds in one unit (``covered`` comes out in it; the
    violation does not depend on it).
    """
    a, b = band
    width = b - a
    covered, gap = 0.0, width
    for start, end in zones:
        if start <= b and end >= a:
            covered += max(min(b, end) - max(a, start), step)
        else:
            gap = min(gap, a - end if end < a else start - b)
    return covered, covered / width if covered > 0 else -gap / width
