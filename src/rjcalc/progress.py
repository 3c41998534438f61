"""Progress of a long computation: what the core is doing and how far it is.

The entry points that can take long (:func:`rjcalc.afc`, :func:`rjcalc.stability_map`,
:func:`rjcalc.stepped_run`, :func:`rjcalc.studies.optimize.minimize_design`) take
``progress: ProgressCallback | None = None``. With a callback they install it for the duration of
the call (:func:`reporting`), and the code below them reports at its natural points through this
module: each phase as it starts and ends (:func:`phase`: the synchronous orbit, a whirl family,
the run-up's time integrations, ...), each speed done on a grid (:func:`step`) and each accepted
continuation step, as the fraction of the speed range covered (:func:`fraction`). The callback
receives a :class:`Progress` each time.

The callback reaches the inner code through a :class:`contextvars.ContextVar` rather than an
argument of every function between the entry point and the continuation step: the numerics keep
their signatures, and without a callback (the default) a report is one context-variable lookup,
so results and speed are unchanged. The callback runs in the computing thread: it must be quick
(:func:`throttled` limits how often a costly one, e.g. one that crosses a process boundary,
is called).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Progress:
    """One report: ``done`` of ``total`` speeds (or designs) of ``phase``, on ``branch``.

    phase: what is being computed, e.g. ``"synchronous orbit (harmonic balance, H = 3)"``,
    ``"run-up: time integration"``; branch: the branch or family it follows (``""``: none);
    done / total: speeds of the requested grid done in this phase (``total`` 0: unknown).
    """

    phase: str
    done: int
    total: int
    branch: str = ""

    @property
    def fraction(self) -> float:
        """``done / total`` in [0, 1] (0 when the total is unknown)."""
        return min(1.0, self.done / self.total) if self.total > 0 else 0.0


#: What receives the reports.
ProgressCallback = Callable[[Progress], None]


@dataclass
class _Reporter:
    """The installed callback and the phase being reported."""

    callback: ProgressCallback
    phase: str = ""
    total: int = 0
    branch: str = ""
    done: int = field(default=-1)

    def send(self, done: int) -> None:
        """Report ``done`` once per value, never going back within a phase."""
        done = max(0, min(done, self.total)) if self.total > 0 else max(0, done)
        if done > self.done:
            self.done = done
            self.callback(Progress(self.phase, done, self.total, self.branch))


_current: ContextVar[_Reporter | None] = ContextVar("rjcalc_progress", default=None)


@contextmanager
def reporting(callback: ProgressCallback | None) -> Iterator[None]:
    """Send the reports made inside the block to ``callback`` (None: keep the caller's, so that
    an entry point called by another one reports to the outer callback)."""
    if callback is None:
        yield
        return
    token = _current.set(_Reporter(callback))
    try:
        yield
    finally:
        _current.reset(token)


@contextmanager
def phase(name: str, total: int, branch: str = "") -> Iterator[None]:
    """A phase of ``total`` units: reported at 0 when it starts and at ``total`` when it ends
    normally. A phase inside another one stands for it meanwhile; the enclosing phase's next
    report continues where it was."""
    reporter = _current.get()
    if reporter is None:
        yield
        return
    outer = (reporter.phase, reporter.total, reporter.branch, reporter.done)
    reporter.phase, reporter.total, reporter.branch, reporter.done = name, total, branch, -1
    reporter.send(0)
    try:
        yield
        reporter.send(total)
    finally:
        reporter.phase, reporter.total, reporter.branch, reporter.done = outer


def step(done: int) -> None:
    """``done`` units of the current phase are finished."""
    reporter = _current.get()
    if reporter is not None:
        reporter.send(done)


def fraction(value: float) -> None:
    """The fraction ``value`` (0 to 1) of the current phase is finished (a continuation's share
    of the speed range), as units of the phase."""
    reporter = _current.get()
    if reporter is not None and reporter.total > 0:
        reporter.send(int(value * reporter.total))


def throttled(callback: ProgressCallback, interval_s: float) -> ProgressCallback:
    """``callback`` called at most once per ``interval_s`` seconds, except that the start and the
    end of a phase (``done`` 0 or ``total``) always pass."""
    last = [float("-inf")]

    def send(report: Progress) -> None:
        now = time.monotonic()
        edge = report.done == 0 or report.done == report.total
        if edge or now - last[0] >= interval_s:
            last[0] = now
            callback(report)

    return send
