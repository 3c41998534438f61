"""The core's progress reports (:mod:`rjcalc.progress`): where they come from, what they say,
and that they change no result.

Every test counts reports of a real computation (no stand-ins): a continuation along a known
curve, a stepped run-up, the AFC of a preset. None asserts a time: throttling is tested with an
interval no run reaches.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import rjcalc as rj
from rjcalc import progress
from rjcalc.continuation import continue_branch
from rjcalc.progress import Progress

#: A short, cheap run-up: 6 speeds of 20 revolutions each (well below a second).
RUN_SPEEDS_RPM = np.linspace(1000.0, 6000.0, 6)
RUN_OPTIONS = {"revolutions": 20, "steady_revolutions": 5}


def _parabola(u: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``R(u, lam) = u - lam^2``: one solution per ``lam``, no fold."""
    return np.array([u[0] - lam**2]), np.array([[1.0]]), np.array([-2.0 * lam])


def test_without_a_callback_nothing_is_reported_or_needed() -> None:
    with progress.phase("nobody listens", 10):
        progress.step(3)
        progress.fraction(0.5)  # no reporter installed: all of these are no-ops


def test_continuation_reports_its_share_of_the_range_in_order() -> None:
    reports: list[Progress] = []
    with progress.reporting(reports.append), progress.phase("parabola", 100):
        branch = continue_branch(_parabola, [0.0], 0.0, (0.0, 1.0), ds=0.05, ds_max=0.05)
    assert branch.status == 0
    done = [r.done for r in reports]
    # one report per accepted step that moved the share (steps of 0.05 in arclength: at least
    # ~14 over an arc of length 1.48), strictly increasing, from 0 to the whole range
    assert len(done) > 10
    assert done[0] == 0 and done[-1] == 100
    assert all(b > a for a, b in zip(done[:-1], done[1:], strict=True))
    assert {r.phase for r in reports} == {"parabola"}


def test_a_phase_inside_another_stands_for_it_and_gives_it_back() -> None:
    reports: list[Progress] = []
    with progress.reporting(reports.append), progress.phase("outer", 4):
        progress.step(1)
        with progress.phase("inner", 2, branch="whirl"):
            progress.step(1)
        progress.step(3)
    assert [(r.phase, r.done, r.total, r.branch) for r in reports] == [
        ("outer", 0, 4, ""),
        ("outer", 1, 4, ""),
        ("inner", 0, 2, "whirl"),
        ("inner", 1, 2, "whirl"),
        ("inner", 2, 2, "whirl"),
        ("outer", 3, 4, ""),
        ("outer", 4, 4, ""),
    ]


def test_throttled_reports_keep_the_start_and_end_of_each_phase() -> None:
    reports: list[Progress] = []
    slow = progress.throttled(reports.append, interval_s=1.0e6)  # no run lasts this long
    with progress.reporting(slow), progress.phase("a", 5):
        for k in range(1, 5):
            progress.step(k)
    # the first report opens the interval; 1..4 fall inside it; the end always passes
    assert [r.done for r in reports] == [0, 5]


def test_stepped_run_reports_every_speed_and_changes_nothing() -> None:
    system = rj.get_preset("jeffcott-oil-whip").system
    speeds = rj.rpm_to_rad_s(RUN_SPEEDS_RPM)
    reports: list[Progress] = []
    watched = rj.stepped_run(system, speeds, progress=reports.append, **RUN_OPTIONS)
    plain = rj.stepped_run(system, speeds, **RUN_OPTIONS)
    assert [r.done for r in reports] == list(range(speeds.size + 1))
    assert {(r.phase, r.total) for r in reports} == {("run-up: time integration", speeds.size)}
    for name in ("rotor_amplitude", "journal_amplitude", "max_eccentricity_ratio"):
        assert_array_equal(getattr(watched, name), getattr(plain, name))  # bit for bit


@pytest.fixture(scope="module")
def afc_reports() -> tuple[list[Progress], rj.AfcResult]:
    """The hbm AFC of a horizontal preset over 40 speeds, with its reports (the synchronous
    orbit only: the whirl search would take seconds, and reports through the same code)."""
    preset = rj.get_preset("jeffcott-oil-whip")
    speeds = rj.rpm_to_rad_s(np.linspace(preset.speed.start_rpm, preset.speed.stop_rpm, 40))
    reports: list[Progress] = []
    options = rj.AfcOptions(whirl_samples=0)
    result = rj.afc(preset.system, speeds, options=options, progress=reports.append)
    return reports, result


def test_afc_reports_its_phases_and_speeds(afc_reports: tuple[list[Progress], object]) -> None:
    reports, _ = afc_reports
    phases = [r.phase for r in reports]
    assert phases[0] == phases[-1] == "AFC by method hbm"
    assert reports[-1].done == reports[-1].total == 40
    assert any(p.startswith("synchronous orbit (harmonic balance") for p in phases)
    assert any(p.startswith("whirl search") for p in phases)
    # the continuation moves the count through the range, not only at the phase ends
    inside = [r for r in reports if 0 < r.done < r.total]
    assert len(inside) > 10
    for r in reports:
        assert 0 <= r.done <= r.total and 0.0 <= r.fraction <= 1.0


def test_the_optimiser_reports_its_generations() -> None:
    from rjcalc.studies.optimize import Evaluation, Variable, minimize_design

    def bowl(designs: np.ndarray) -> list[Evaluation]:  # minimum 0 at (1, -1/2), closed form
        return [Evaluation((a - 1.0) ** 2 + (b + 0.5) ** 2) for a, b in designs]

    reports: list[Progress] = []
    variables = [Variable("a", -2, 2), Variable("b", -2, 2)]
    options = {"max_generations": 6, "population": 8, "tolerance": 1e-12}  # never converges
    watched = minimize_design(bowl, variables, progress=reports.append, **options)
    plain = minimize_design(bowl, variables, **options)
    assert [r.done for r in reports] == list(range(7))  # the start, then each generation
    assert {(r.phase, r.total) for r in reports} == {("optimisation: generations", 6)}
    assert_array_equal(watched.x, plain.x)  # same seed, same run: the reports change nothing
