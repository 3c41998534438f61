"""Content negotiation: the representation a client's ``Accept`` header prefers (RFC 9110 §12).

Pure functions of the header and the offered media types, so the answer is known before any work
starts (an unacceptable ``Accept`` is refused with 406 without computing).
"""

from __future__ import annotations

JSON = "application/json"


def _accept_ranges(header: str) -> list[tuple[str, float]]:
    """``Accept`` header -> [(media range, q)] (RFC 9110 §12.5.1; other parameters ignored)."""
    ranges = []
    for part in header.split(","):
        fields = [f.strip() for f in part.split(";")]
        if not fields[0]:
            continue
        q = 1.0
        for param in fields[1:]:
            name, _, value = param.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        ranges.append((fields[0].lower(), q))
    return ranges


def _quality(media: str, ranges: list[tuple[str, float]]) -> float:
    """q of ``media`` under the most specific matching range (0 when none matches)."""
    kind = media.split("/")[0]
    best = (-1, 0.0)
    for pattern, q in ranges:
        if pattern == media:
            specificity = 2
        elif pattern == f"{kind}/*":
            specificity = 1
        elif pattern == "*/*":
            specificity = 0
        else:
            continue
        best = max(best, (specificity, q))
    return best[1]


def negotiate(accept: str | None, offered: tuple[str, ...]) -> str | None:
    """The offered media type the client prefers (ties: the server's order), or None."""
    if not accept:
        return offered[0]
    ranges = _accept_ranges(accept)
    scored = [(_quality(media, ranges), -i, media) for i, media in enumerate(offered)]
    q, _, media = max(scored)
    return media if q > 0 else None
