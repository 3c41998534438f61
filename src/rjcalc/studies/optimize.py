"""Design optimisation: bounded, constrained minimisation of an expensive black box
(docs/methods.md).

The black box is an analysis of the machine (an AFC, a stability map) that gives, for one
design ``x``, an objective and the violations of the constraints together. It is expensive, and
the caller evaluates many designs at once on its own pool, so the optimiser hands it a whole
generation as one batch.

Method: differential evolution (Storn & Price 1997), ``scipy.optimize.differential_evolution``:
global, derivative-free (the objectives are not smooth: a threshold jumps where another mode
becomes the least stable), bounded, with ``integrality`` for discrete choices (an oil grade as
an index into a list) and ``vectorized=True`` so that one generation is one call. The whole
population is evaluated each generation (``updating='deferred'``), so the work is
``population x (generations + 1)`` evaluations at most.

Constraints: scipy's ``NonlinearConstraint`` with the feasibility rules of Lampinen (2002),
which differential_evolution implements: a feasible design beats an infeasible one, two feasible
ones compare by objective, two infeasible ones by their violations. This needs no penalty weight
(a penalty would have to know the objective's scale: amplitudes of 1e-5 m, thresholds of 1e4
rpm) and never lets an infeasible design win because its objective is good. scipy asks for the
constraints first and the objective of the feasible designs afterwards; a memo keyed on the
design makes that ONE analysis per design (the memo also serves the designs scipy re-asks for).
The evaluations report violations normalised (``<= 0`` met, ``> 0`` by how much relative to the
limit); a design whose objective is not finite (its analysis failed) violates an extra internal
constraint, so it is infeasible however the others look.

Variables may be searched on a logarithmic scale (``log=True``): support stiffness and damping
span decades, and differential evolution samples its box uniformly.

No polishing step (scipy's default L-BFGS-B/trust-constr polish): it would evaluate one design at
a time, serially, and it needs a smooth objective.

References: Storn, R. & Price, K. (1997), "Differential Evolution - a simple and efficient
heuristic for global optimization over continuous spaces", J. Global Optim. 11, 341-359;
Lampinen, J. (2002), "A constraint handling approach for the differential evolution algorithm",
Proc. CEC 2002, 1468-1473; scipy.optimize.differential_evolution (SciPy 1.17 documentation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import cast

import numpy as np
import numpy.typing as npt
from scipy.optimize import NonlinearConstraint, OptimizeResult, differential_evolution

from ..errors import InputError
from ..progress import ProgressCallback, phase, reporting, step

#: Most design variables in one problem (the service has seven paths; DE needs a population
#: of several times the dimension, so more variables would not fit a sensible budget anyway).
MAX_VARIABLES = 8
#: Smallest population scipy's differential evolution accepts (its mutation draws 4 others).
MIN_POPULATION = 5
#: Designs closer than this fraction of each variable's range are the same design (memo key):
#: far below any meaningful difference of a machine parameter, far above the rounding of
#: scipy's scaling of the population to [0, 1] and back.
SAME_DESIGN = 1e-12
#: Name of the internal constraint that a design whose objective is not finite violates.
FAILED = "analysis_failed"

#: Termination reasons (``DesignResult.status``).
CONVERGED, MAX_GENERATIONS, MAX_EVALUATIONS, STOPPED = 0, 1, 2, 3


@dataclass(frozen=True)
class Variable:
    """A design variable: ``name``, bounds ``lower < upper`` (in the variable's own units),
    ``integer`` (whole values and whole bounds: an index into a list of choices), ``log``
    (searched uniformly in log10, for quantities that span decades; needs ``lower > 0``)."""

    name: str
    lower: float
    upper: float
    integer: bool = False
    log: bool = False


@dataclass(frozen=True)
class Evaluation:
    """What one analysis of one design gives: the objective (to minimise; NaN/inf when the
    analysis failed) and the constraint violations (M,), normalised: ``<= 0`` met, ``> 0`` by
    how much (e.g. ``1 - h / h_min`` for a minimum film thickness); NaN counts as violated."""

    objective: float
    violations: tuple[float, ...] = ()


@dataclass(frozen=True)
class EvaluatedPoints:
    """Every design evaluated, in order: x (E, N) in the variables' units, objective (E,),
    violations (E, M) (NaN replaced by inf), feasible (E,) bool."""

    x: npt.NDArray[np.float64]
    objective: npt.NDArray[np.float64]
    violations: npt.NDArray[np.float64]
    feasible: npt.NDArray[np.bool_]


@dataclass(frozen=True)
class DesignResult:
    """Outcome of :func:`minimize_design`.

    x (N,): the best feasible design, or the least infeasible one when ``feasible`` is False
    (then it is no optimum); objective and violations (M,) there; feasible; success: feasible and
    converged; status: CONVERGED 0 (the population's objectives agree to ``tolerance``),
    MAX_GENERATIONS 1, MAX_EVALUATIONS 2, STOPPED 3 (``should_stop``); message; evaluations
    (analyses run, the memo's repeats not counted); generations (after the initial population);
    history (generations + 1,): best feasible objective after each generation (NaN while none is
    feasible); points: every design evaluated.
    """

    x: npt.NDArray[np.float64]
    objective: float
    violations: npt.NDArray[np.float64]
    feasible: bool
    success: bool
    status: int
    message: str
    evaluations: int
    generations: int
    history: npt.NDArray[np.float64]
    points: EvaluatedPoints
    constraint_names: tuple[str, ...] = field(default=())


# --- validation ----------------------------------------------------------------------------------


def _check_variables(variables: Sequence[Variable]) -> None:
    if not variables:
        raise InputError("variables", "need at least one design variable")
    if len(variables) > MAX_VARIABLES:
        raise InputError(
            "variables", f"{len(variables)} variables; at most {MAX_VARIABLES} are supported"
        )
    for i, v in enumerate(variables):
        where = f"variables[{i}]"
        if not (math.isfinite(v.lower) and math.isfinite(v.upper)):
            raise InputError(
                where, f"bounds of {v.name!r} must be finite, got [{v.lower}, {v.upper}]"
            )
        if not v.lower < v.upper:
            raise InputError(
                where, f"{v.name!r}: lower ({v.lower}) must be below upper ({v.upper})"
            )
        if v.log and v.lower <= 0.0:
            raise InputError(where, f"{v.name!r}: a log-scale variable needs lower > 0")
        if v.integer and not (float(v.lower).is_integer() and float(v.upper).is_integer()):
            raise InputError(where, f"{v.name!r}: an integer variable needs whole bounds")
        if v.integer and v.log:
            raise InputError(where, f"{v.name!r}: an integer variable cannot be log-scale")


def _check_options(
    population: int, max_generations: int, tolerance: float, max_evaluations: int | None
) -> None:
    if population < MIN_POPULATION:
        raise InputError("population", f"need at least {MIN_POPULATION}, got {population}")
    if max_generations < 1:
        raise InputError("max_generations", f"need at least 1, got {max_generations}")
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise InputError("tolerance", f"need a finite tolerance > 0, got {tolerance}")
    if max_evaluations is not None and max_evaluations < population:
        raise InputError(
            "max_evaluations",
            f"{max_evaluations} evaluations cannot hold one generation of {population}",
        )


# --- search coordinates --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Space:
    """The variables as differential evolution sees them: log10 where ``log``; t (N,) or (N, S)."""

    variables: tuple[Variable, ...]

    @property
    def bounds(self) -> list[tuple[float, float]]:
        # cast: _to_search gives one value per argument, here two
        return [
            cast("tuple[float, float]", self._to_search(v, v.lower, v.upper))
            for v in self.variables
        ]

    @staticmethod
    def _to_search(v: Variable, *values: float) -> tuple[float, ...]:
        return tuple(math.log10(x) if v.log else float(x) for x in values)

    @property
    def integrality(self) -> npt.NDArray[np.bool_]:
        return np.array([v.integer for v in self.variables])

    def to_design(self, t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Search coordinates (S, N) -> designs (S, N) in the variables' units, never outside
        the bounds (``10 ** log10(lower)`` may round below ``lower``)."""
        logs = np.array([v.log for v in self.variables])
        lower, upper = (
            np.array([getattr(v, b) for v in self.variables]) for b in ("lower", "upper")
        )
        return np.clip(np.where(logs, 10.0 ** np.where(logs, t, 0.0), t), lower, upper)

    def key(self, t: npt.NDArray[np.float64]) -> bytes:
        """Memo key of one design (N,): its position in the box, rounded to SAME_DESIGN."""
        lo: npt.NDArray[np.float64]
        hi: npt.NDArray[np.float64]
        lo, hi = np.array(self.bounds).T
        return np.round((t - lo) / (hi - lo) / SAME_DESIGN).astype(np.int64).tobytes()

    def initial(self, population: int, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Latin hypercube start (S, N) in search coordinates, integer variables on whole
        values (scipy's own default start, but of exactly ``population`` members)."""
        # imported here: scipy.stats takes ~0.35 s to import, a third of the service's cold start
        from scipy.stats import qmc

        unit: npt.NDArray[np.float64] = qmc.LatinHypercube(d=len(self.variables), rng=rng).random(
            population
        )
        out = np.empty_like(unit)
        for j, (v, (lo, hi)) in enumerate(zip(self.variables, self.bounds, strict=True)):
            if v.integer:
                out[:, j] = np.clip(np.floor(lo + unit[:, j] * (hi - lo + 1)), lo, hi)
            else:
                out[:, j] = lo + unit[:, j] * (hi - lo)
        return out


# --- the memo: one analysis per design -----------------------------------------------------------


class _Memo:
    """Evaluations by design, filled a batch at a time; remembers every design in order."""

    def __init__(
        self,
        space: _Space,
        evaluate_batch: Callable[[npt.NDArray[np.float64]], Sequence[Evaluation]],
        n_constraints: int,
    ) -> None:
        self.space = space
        self.evaluate_batch = evaluate_batch
        self.n_constraints = n_constraints
        self.known: dict[bytes, int] = {}
        self.x: list[npt.NDArray[np.float64]] = []
        self.objective: list[float] = []
        self.violations: list[npt.NDArray[np.float64]] = []

    def lookup(self, t: npt.NDArray[np.float64]) -> npt.NDArray[np.int_]:
        """Indices (S,) of designs t (S, N) in the record, evaluating the new ones in one batch."""
        keys = [self.space.key(row) for row in t]
        new: dict[bytes, npt.NDArray[np.float64]] = {}
        for k, row in zip(keys, t, strict=True):
            if k not in self.known and k not in new:
                new[k] = row
        if new:
            self._evaluate(new)
        return np.array([self.known[k] for k in keys], dtype=int)

    def _evaluate(self, new: dict[bytes, npt.NDArray[np.float64]]) -> None:
        designs = self.space.to_design(np.array(list(new.values())))
        results = list(self.evaluate_batch(designs))
        if len(results) != len(designs):
            raise InputError(
                "evaluate_batch", f"returned {len(results)} evaluations for {len(designs)} designs"
            )
        for k, x, r in zip(new, designs, results, strict=True):
            if len(r.violations) != self.n_constraints:
                raise InputError(
                    "evaluate_batch",
                    f"an evaluation has {len(r.violations)} violations, expected "
                    f"{self.n_constraints}",
                )
            violations = np.array(r.violations, dtype=float)
            self.known[k] = len(self.x)
            self.x.append(x)
            self.objective.append(float(r.objective))
            self.violations.append(np.where(np.isnan(violations), np.inf, violations))

    def points(self) -> EvaluatedPoints:
        n = len(self.space.variables)
        objective = np.array(self.objective)
        violations = np.array(self.violations).reshape(len(self.x), self.n_constraints)
        feasible = np.isfinite(objective) & np.all(violations <= 0.0, axis=1)
        return EvaluatedPoints(
            x=np.array(self.x).reshape(len(self.x), n),
            objective=objective,
            violations=violations,
            feasible=feasible,
        )

    def best_feasible(self) -> float:
        points = self.points()
        values = points.objective[points.feasible]
        return float(values.min()) if values.size else math.nan


# --- the optimiser -------------------------------------------------------------------------------


def minimize_design(
    evaluate_batch: Callable[[npt.NDArray[np.float64]], Sequence[Evaluation]],
    variables: Sequence[Variable],
    *,
    constraint_names: Sequence[str] = (),
    seed: int = 0,
    max_generations: int,
    population: int,
    tolerance: float,
    max_evaluations: int | None = None,
    should_stop: Callable[[], bool] | None = None,
    on_generation: Callable[[int, float], None] | None = None,
    progress: ProgressCallback | None = None,
) -> DesignResult:
    """Minimise a batched black box over bounded variables under constraints (module docstring).

    evaluate_batch: designs (S, N) in the variables' units -> S :class:`Evaluation` with
    ``len(constraint_names)`` violations each; called once per generation with the designs not
    seen before. population: designs per generation (>= 5); max_generations: generations after
    the initial one; tolerance: relative spread of the population's objectives at which it has
    converged (scipy's ``tol``: ``std <= tolerance |mean|``); max_evaluations: stop before a
    generation that could exceed it; should_stop: checked after each generation (a deadline);
    on_generation(generation, best feasible objective or NaN): after each generation, 0 being
    the initial population. ``progress`` receives the generations done of ``max_generations``
    (:mod:`rjcalc.progress`), and what ``evaluate_batch`` reports. ``seed`` makes the run
    reproducible.

    Raises :class:`InputError` for ill-posed problems (bounds, sizes, budget).
    """
    _check_variables(variables)
    _check_options(population, max_generations, tolerance, max_evaluations)
    space = _Space(tuple(variables))
    names = (*constraint_names, FAILED)
    memo = _Memo(space, evaluate_batch, len(constraint_names))
    rng = np.random.default_rng(seed)
    start = space.initial(population, rng)

    def violations(
        t: npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]:  # (N, S) or (N,) -> (M + 1, S) or (M + 1,)
        rows = memo.lookup(np.atleast_2d(t.T))
        user = np.array([memo.violations[i] for i in rows]).reshape(rows.size, -1)
        failed = [0.0 if math.isfinite(memo.objective[i]) else 1.0 for i in rows]
        out = np.column_stack([user, failed]).T
        return out if t.ndim == 2 else out[:, 0]

    def objective(
        t: npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]:  # (N, S) -> (S,); only feasible designs
        return np.array([memo.objective[i] for i in memo.lookup(np.atleast_2d(t.T))])

    with reporting(progress), phase("optimisation: generations", max_generations):
        memo.lookup(start)  # the initial population as one batch (scipy would ask one first)
        history = [memo.best_feasible()]
        if on_generation is not None:
            on_generation(0, history[0])
        stopped: list[int] = []

        def callback(intermediate_result: OptimizeResult) -> bool:
            history.append(memo.best_feasible())
            step(len(history) - 1)
            if on_generation is not None:
                on_generation(len(history) - 1, history[-1])
            if should_stop is not None and should_stop():
                stopped.append(STOPPED)
            elif max_evaluations is not None and len(memo.x) + population > max_evaluations:
                stopped.append(MAX_EVALUATIONS)
            return bool(stopped)

        result = differential_evolution(
            objective,
            space.bounds,
            constraints=NonlinearConstraint(violations, -np.inf, 0.0),
            integrality=space.integrality,
            init=start,
            rng=rng,
            maxiter=max_generations,
            tol=tolerance,
            polish=False,
            vectorized=True,
            updating="deferred",
            callback=callback,
        )
    status = stopped[0] if stopped else _termination(result, tolerance)
    return _result(memo, space, result.x, status, len(history) - 1, np.array(history), names)


def _termination(result: OptimizeResult, tolerance: float) -> int:
    """CONVERGED when the final population meets scipy's criterion, else MAX_GENERATIONS."""
    energies = np.asarray(result.population_energies)
    if np.all(np.isfinite(energies)) and np.std(energies) <= tolerance * abs(np.mean(energies)):
        return CONVERGED
    return MAX_GENERATIONS


_STATUS_TEXT = {
    CONVERGED: "converged (the population's objectives agree to the tolerance)",
    MAX_GENERATIONS: "stopped at the generation limit before converging",
    MAX_EVALUATIONS: "stopped at the evaluation limit before converging",
    STOPPED: "stopped on request (deadline or cancellation) before converging",
}


def _result(
    memo: _Memo,
    space: _Space,
    t_best: npt.NDArray[np.float64],
    status: int,
    generations: int,
    history: npt.NDArray[np.float64],
    names: Sequence[str],
) -> DesignResult:
    points = memo.points()
    best = int(memo.lookup(np.atleast_2d(t_best))[0])
    feasible = bool(points.feasible[best])
    run = f"{_STATUS_TEXT[status]} after {generations} generations, {len(memo.x)} evaluations"
    if feasible:
        message = f"optimum found; {run}"
    else:
        message = f"no feasible design: {_infeasibility(points, names)}; {run}"
    return DesignResult(
        x=points.x[best],
        objective=float(points.objective[best]),
        violations=points.violations[best],
        feasible=feasible,
        success=feasible and status == CONVERGED,
        status=status,
        message=message,
        evaluations=len(memo.x),
        generations=generations,
        history=history,
        points=points,
        constraint_names=tuple(names[:-1]),
    )


def _infeasibility(points: EvaluatedPoints, names: Sequence[str]) -> str:
    """Which constraints no evaluated design met, the hardest first (largest least violation),
    and how many analyses failed."""
    failed = ~np.isfinite(points.objective)
    parts = []
    ok = ~failed
    if ok.any() and points.violations.shape[1]:
        least = points.violations[ok].min(axis=0)
        order = np.argsort(-least)
        never = [f"`{names[j]}` (least violation {least[j]:.3g})" for j in order if least[j] > 0]
        if never:
            parts.append("never met by any design evaluated: " + ", ".join(never))
        else:
            parts.append("each constraint was met by some design, never all together")
    if failed.any():
        parts.append(f"{int(failed.sum())} of {failed.size} analyses failed")
    return "; ".join(parts)
