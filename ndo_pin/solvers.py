"""Solving with Clarabel, a cvxpy problem or conic data, every failure as one ``NdoError``.

Clarabel is written in Rust; a panic inside it reaches Python as ``pyo3_runtime.PanicException``,
which derives from ``BaseException`` (not ``Exception``), so ``except Exception`` and the CLI's
handler miss it. cvxpy reports numerical trouble as ``cvxpy.SolverError`` and NaN/inf in the
problem data as ``ValueError``. :func:`solve` turns all three into the caller's error class.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

import numpy as np

from ndo_pin.errors import NdoError

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = ["is_panic", "solve", "solve_conic"]

_STATUS = {
    "Solved": "optimal",
    "AlmostSolved": "optimal_inaccurate",
    "PrimalInfeasible": "infeasible",
    "AlmostPrimalInfeasible": "infeasible_inaccurate",
    "DualInfeasible": "unbounded",
    "AlmostDualInfeasible": "unbounded_inaccurate",
}
"""Clarabel's statuses that end a solve, by cvxpy's names (the rest are failures)."""


def is_panic(exc: BaseException) -> bool:
    """Whether ``exc`` is a Rust panic surfaced by PyO3 (its class cannot be imported by name)."""
    kind = type(exc)
    return kind.__name__ == "PanicException" or kind.__module__ == "pyo3_runtime"


@contextmanager
def _panics_as(what: str, error: type[NdoError]) -> Iterator[None]:
    """A Rust panic inside the block as ``error``; everything else passes unchanged."""
    try:
        yield
    except BaseException as exc:  # a Rust panic is a BaseException: nothing else is caught
        if not is_panic(exc):
            raise
        raise error(f"{what} failed: Clarabel panicked ({exc})") from exc


def solve(problem: cp.Problem, what: str, error: type[NdoError]) -> str:
    """``problem.solve(solver=CLARABEL)``; returns cvxpy's status.

    Args:
        problem: the cvxpy problem.
        what: the problem's name for the message, e.g. ``"the gain SDP"``.
        error: the ``NdoError`` subclass to raise, e.g. ``GainError``.

    Raises:
        error: Clarabel failed (``SolverError``), cvxpy refused the data (``ValueError``,
            e.g. NaN or inf entries), or Clarabel panicked. The status of a solve that ended
            (infeasible, unbounded) is returned for the caller to judge.
    """
    import cvxpy as cp  # here: the CLI imports is_panic without paying for cvxpy

    with _panics_as(what, error):
        try:
            problem.solve(solver=cp.CLARABEL)
        except (cp.SolverError, ValueError, ArithmeticError) as exc:
            raise error(f"{what} failed in Clarabel ({type(exc).__name__}: {exc})") from exc
    return str(problem.status)


def solve_conic(
    cost: np.ndarray,
    A: np.ndarray,
    b: np.ndarray,
    cones: list[tuple[str, int]],
    what: str,
    error: type[NdoError],
) -> tuple[np.ndarray | None, str]:
    """Minimise costᵀx subject to A x + s = b, s in ``cones``, with Clarabel (no quadratic term).

    Args:
        cost: (n,); A: (rows, n); b: (rows,).
        cones: ("psd", k) for a k×k PSD cone in Clarabel's packed upper triangle, or
            ("soc", k) for a second-order cone of k rows, in the order of A's rows.
        what: the problem's name for the message; error: the ``NdoError`` subclass to raise.

    Returns:
        (x, status): x (n,) when the solve ended with a solution ("optimal" or
        "optimal_inaccurate"), else None; the status by cvxpy's names.

    Raises:
        error: non-finite data, Clarabel stopped without an answer (numerical trouble, its
            iteration or time limit), or Clarabel panicked.
    """
    import clarabel
    from scipy import sparse

    for name, value in (("cost", cost), ("A", A), ("b", b)):
        if not np.all(np.isfinite(value)):
            raise error(f"{what} failed in Clarabel (ValueError: non-finite entries in {name})")
    kinds = {"psd": clarabel.PSDTriangleConeT, "soc": clarabel.SecondOrderConeT}
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    n = len(cost)
    with _panics_as(what, error):
        solver = clarabel.DefaultSolver(
            sparse.csc_matrix((n, n)),
            np.ascontiguousarray(cost, dtype=float),
            sparse.csc_matrix(A),
            np.ascontiguousarray(b, dtype=float),
            [kinds[kind](size) for kind, size in cones],
            settings,
        )
        solution = solver.solve()
    name = str(solution.status).rsplit(".", 1)[-1]
    if name not in _STATUS:
        raise error(f"{what} failed in Clarabel ({name}: it stopped without an answer)")
    status = _STATUS[name]
    x = np.array(solution.x, dtype=float)
    if status.startswith("optimal") and np.all(np.isfinite(x)):
        return x, status
    return None, status
