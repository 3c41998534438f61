"""Tests of rjcalc.optimize: analytic optima (interior, at a bound, on a binding constraint, with
an integer variable), reproducibility, the infeasible case, ill-posed input, and one physical
case (the support damping that maximises the linear threshold) against a brute-force grid."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rjcalc import presets
from rjcalc.errors import InputError
from rjcalc.linear import stability
from rjcalc.model import rpm_to_rad_s
from rjcalc.studies.optimize import (
    CONVERGED,
    MAX_EVALUATIONS,
    MAX_GENERATIONS,
    MAX_VARIABLES,
    STOPPED,
    Evaluation,
    Variable,
    minimize_design,
)

# Differential evolution stops when the population's objectives agree to TIGHT (relative).
# Near a smooth minimum f - f* ~ |x - x*|^2, so the designs then agree to about sqrt(TIGHT):
# 1e-5 of the scale of the problems below (1), asserted at X_TOL = 1e-4 (ten times that).
TIGHT = 1e-10
X_TOL = 1e-4
OPTIONS = {"max_generations": 500, "population": 20, "tolerance": TIGHT}


def batch(f):
    """An evaluate_batch from a function of one design (N,) -> Evaluation."""
    return lambda designs: [f(x) for x in designs]


def bowl(x) -> Evaluation:
    # f = 1 + (a - 1)^2 + 2 (b + 1/2)^2: minimum 1 at (1, -1/2) (closed form)
    return Evaluation(1.0 + (x[0] - 1.0) ** 2 + 2.0 * (x[1] + 0.5) ** 2)


def test_interior_optimum_of_a_quadratic():
    result = minimize_design(batch(bowl), [Variable("a", -2, 2), Variable("b", -2, 2)], **OPTIONS)
    assert result.feasible and result.success and result.status == CONVERGED
    assert_allclose(result.x, [1.0, -0.5], atol=X_TOL)
    assert_allclose(result.objective, 1.0, rtol=10 * TIGHT)  # f - f* ~ TIGHT at convergence


def test_optimum_at_a_bound():
    # a in [2, 3]: the quadratic's minimum over the box is at a = 2 (f = 2), b = -1/2
    result = minimize_design(batch(bowl), [Variable("a", 2, 3), Variable("b", -2, 2)], **OPTIONS)
    assert result.success
    # at a bound f - f* ~ |a - 2| (first order): within TIGHT-ish of 2, asserted at X_TOL
    assert_allclose(result.x, [2.0, -0.5], atol=X_TOL)
    assert 2.0 <= result.x[0]  # never outside the box
    assert_allclose(result.objective, 2.0, rtol=X_TOL)


def disc_with_half_plane(x) -> Evaluation:
    # minimise a^2 + b^2 subject to a + b >= 1: optimum on the line, (1/2, 1/2), f = 1/2
    # (Lagrange: 2a = 2b = lambda, a + b = 1). Violation normalised by the limit 1.
    return Evaluation(x[0] ** 2 + x[1] ** 2, (1.0 - (x[0] + x[1]),))


def test_binding_constraint_optimum_on_the_boundary():
    result = minimize_design(
        batch(disc_with_half_plane),
        [Variable("a", -2, 2), Variable("b", -2, 2)],
        constraint_names=["sum_at_least_one"],
        **OPTIONS,
    )
    assert result.feasible and result.success
    # the constrained optimum is approached from the feasible side only: f - f* is first order
    # in the distance to the line, so the designs agree to about TIGHT / |grad f| ~ 1e-10; the
    # spread along the line is second order: sqrt(TIGHT). Asserted at X_TOL.
    assert_allclose(result.x, [0.5, 0.5], atol=X_TOL)
    assert_allclose(result.objective, 0.5, rtol=X_TOL)
    assert -X_TOL < result.violations[0] <= 0.0  # the constraint binds
    assert result.constraint_names == ("sum_at_least_one",)
    # the unconstrained minimum (0, 0) violates it: the constraint is what moved the optimum
    assert disc_with_half_plane([0.0, 0.0]).violations[0] > 0


def test_integer_variable_takes_the_nearest_whole_value():
    # f = 1 + (a - 2.3)^2 + (k - 3.7)^2, k whole: k = 4 (nearest to 3.7), a = 2.3
    def f(x):
        assert x[1] == round(x[1])  # the black box only ever sees whole values
        return Evaluation(1.0 + (x[0] - 2.3) ** 2 + (x[1] - 3.7) ** 2)

    variables = [Variable("a", 0, 5), Variable("k", 0, 10, integer=True)]
    result = minimize_design(batch(f), variables, **OPTIONS)
    assert result.success
    assert result.x[1] == 4.0
    assert_allclose(result.x[0], 2.3, atol=X_TOL)
    assert_allclose(result.objective, 1.09, rtol=X_TOL)


def test_log_scale_variable():
    # minimum of (log10 c - 3.5)^2 + 1 at c = 10^3.5, searched over [10, 1e6] on a log scale
    f = batch(lambda x: Evaluation(1.0 + (math.log10(x[0]) - 3.5) ** 2))
    result = minimize_design(f, [Variable("c", 10.0, 1e6, log=True)], **OPTIONS)
    assert result.success
    assert_allclose(math.log10(result.x[0]), 3.5, atol=X_TOL)
    assert np.all((result.points.x >= 10.0) & (result.points.x <= 1e6))


def test_same_seed_same_run_other_seed_other_run():
    variables = [Variable("a", -2, 2), Variable("b", -2, 2)]
    options = {"max_generations": 15, "population": 10, "tolerance": TIGHT}
    one = minimize_design(batch(bowl), variables, seed=7, **options)
    two = minimize_design(batch(bowl), variables, seed=7, **options)
    other = minimize_design(batch(bowl), variables, seed=8, **options)
    assert np.array_equal(one.points.x, two.points.x)
    assert np.array_equal(one.x, two.x) and one.objective == two.objective
    assert not np.array_equal(one.points.x[:10], other.points.x[:10])


def test_infeasible_problem_is_reported_not_optimised():
    # a + b >= 1 cannot hold with a, b <= 0: no design is feasible
    result = minimize_design(
        batch(disc_with_half_plane),
        [Variable("a", -2, 0), Variable("b", -2, 0)],
        constraint_names=["sum_at_least_one"],
        max_generations=10,
        population=10,
        tolerance=TIGHT,
    )
    assert not result.feasible and not result.success
    assert not result.points.feasible.any()
    assert "no feasible design" in result.message and "`sum_at_least_one`" in result.message
    assert np.all(np.isnan(result.history))  # no best feasible objective at any generation
    # the design reported is the least infeasible one evaluated
    assert result.violations[0] == result.points.violations[:, 0].min()


def test_failed_analyses_are_infeasible():
    # the analysis "fails" (NaN) for a > 0.5: the minimum of (a - 1)^2 over what works is at
    # a = 0.5 (f = 1/4), approached from below
    def f(x):
        return Evaluation(math.nan if x[0] > 0.5 else (x[0] - 1.0) ** 2)

    result = minimize_design(batch(f), [Variable("a", -2, 2)], **OPTIONS)
    assert result.feasible
    assert result.x[0] <= 0.5
    assert_allclose(result.x[0], 0.5, atol=X_TOL)
    assert not result.points.feasible[result.points.x[:, 0] > 0.5].any()

    every = minimize_design(
        batch(lambda x: Evaluation(math.inf)),
        [Variable("a", -2, 2)],
        max_generations=5,
        population=10,
        tolerance=TIGHT,
    )
    assert not every.feasible
    assert f"{every.evaluations} of {every.evaluations} analyses failed" in every.message


def test_one_batch_per_generation_and_the_run_record():
    batches: list[int] = []
    seen: list[tuple[int, float]] = []

    def evaluate(designs):
        batches.append(len(designs))
        return [bowl(x) for x in designs]

    population = 12
    result = minimize_design(
        evaluate,
        [Variable("a", -2, 2), Variable("b", -2, 2)],
        max_generations=8,
        population=population,
        tolerance=TIGHT,
        on_generation=lambda g, best: seen.append((g, best)),
    )
    assert result.status == MAX_GENERATIONS and not result.success  # 8 is too few to converge
    assert batches[0] == population and max(batches) <= population
    assert len(batches) == result.generations + 1 == 9  # the start, then one per generation
    assert result.evaluations == sum(batches) == len(result.points.objective)
    assert [g for g, _ in seen] == list(range(9))
    assert np.all(np.diff(result.history) <= 0)  # the best so far never gets worse
    assert result.history[-1] == result.objective == result.points.objective.min()
    # each recorded value is the function's at the recorded design (independent re-evaluation)
    assert_allclose(result.points.objective, [bowl(x).objective for x in result.points.x])


def test_stop_request_and_evaluation_budget():
    variables = [Variable("a", -2, 2), Variable("b", -2, 2)]
    stop = minimize_design(batch(bowl), variables, should_stop=lambda: True, **OPTIONS)
    assert stop.status == STOPPED and stop.generations == 1 and "stopped on request" in stop.message
    capped = minimize_design(batch(bowl), variables, max_evaluations=70, **OPTIONS)
    assert capped.status == MAX_EVALUATIONS and capped.evaluations <= 70


@pytest.mark.parametrize(
    ("variables", "options", "field"),
    [
        ([], {}, "variables"),
        ([Variable("a", 1, 1)], {}, "variables[0]"),
        ([Variable("a", 2, 1)], {}, "variables[0]"),
        ([Variable("a", -math.inf, 1)], {}, "variables[0]"),
        ([Variable("a", 0, math.nan)], {}, "variables[0]"),
        ([Variable("a", 0, 1, log=True)], {}, "variables[0]"),
        ([Variable("a", 0.5, 3, integer=True)], {}, "variables[0]"),
        ([Variable(f"v{i}", 0, 1) for i in range(MAX_VARIABLES + 1)], {}, "variables"),
        ([Variable("a", 0, 1)], {"population": 4}, "population"),
        ([Variable("a", 0, 1)], {"max_generations": 0}, "max_generations"),
        ([Variable("a", 0, 1)], {"tolerance": 0.0}, "tolerance"),
        ([Variable("a", 0, 1)], {"max_evaluations": 19}, "max_evaluations"),  # < population
    ],
)
def test_ill_posed_problems_are_refused(variables, options, field):
    called = []
    with pytest.raises(InputError) as info:
        minimize_design(lambda x: called.append(x) or [], variables, **{**OPTIONS, **options})
    assert info.value.field == field
    assert not called  # refused before any evaluation


# --- a physical case ---------------------------------------------------------------------------


def test_support_damping_maximising_the_threshold_matches_a_grid():
    """Lund (1965): support damping raises the threshold up to an optimum, beyond which it
    locks the support. On jeffcott-flexible-damped-supports with stiffer supports (5 MN/m
    instead of 0.5: the preset's own supports make it stable over the whole range for a wide
    band of damping, a plateau with no unique optimum) the optimum is interior, near 18 kN s/m.
    """
    preset = presets.get_preset("jeffcott-flexible-damped-supports").system
    system = dataclasses.replace(preset, support=dataclasses.replace(preset.support, stiffness=5e6))
    lo, hi = rpm_to_rad_s(500.0), rpm_to_rad_s(30000.0)
    bounds = (3e3, 1e5)  # N s/m

    def threshold(damping: float) -> float:
        damped = dataclasses.replace(
            system, support=dataclasses.replace(system.support, damping=damping)
        )
        onset = stability.threshold_speed(damped, lo, hi)
        return hi if onset is None else onset.speed

    grid = np.geomspace(*bounds, 121)
    values = np.array([threshold(c) for c in grid])
    best = int(values.argmax())
    assert 0 < best < grid.size - 1 and values.max() < hi  # interior, not a stable plateau
    result = minimize_design(
        lambda designs: [Evaluation(-threshold(c)) for (c,) in designs],
        [Variable("support.damping", *bounds, log=True)],
        max_generations=60,
        population=8,
        tolerance=1e-8,
    )
    assert result.success
    # The grid's best point is within one grid step (a factor 1.03) of the true optimum when the
    # threshold is unimodal in damping (checked: it rises to the best grid point and then falls),
    # and so is the optimiser's answer.
    assert np.all(np.diff(values[: best + 1]) > 0) and np.all(np.diff(values[best:]) < 0)
    step = grid[1] / grid[0]
    assert 1 / step <= result.x[0] / grid[best] <= step
    # ... and it is at least as good as every grid point (up to the optimiser's tolerance)
    assert -result.objective >= values.max() * (1 - 1e-8)
