"""Solving a cvxpy problem with Clarabel, every failure of the solver as one ``NdoError``.

Clarabel is written in Rust; a panic inside it reaches Python as ``pyo3_runtime.PanicException``,
which derives from ``BaseException`` (not ``Exception``), so ``except Exception`` and the CLI's
handler miss it. cvxpy reports numerical trouble as ``cvxpy.SolverError`` and NaN/inf in the
problem data as ``ValueError``. :func:`solve` turns all three into the caller's error class.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ndo_pin.errors import NdoError

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = ["is_panic", "solve"]


def is_panic(exc: BaseException) -> bool:
    """Whether ``exc`` is a Rust panic surfaced by PyO3 (its class cannot be imported by name)."""
    kind = type(exc)
    return kind.__name__ == "PanicException" or kind.__module__ == "pyo3_runtime"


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

    try:
        problem.solve(solver=cp.CLARABEL)
    except (cp.SolverError, ValueError, ArithmeticError) as exc:
        raise error(f"{what} failed in Clarabel ({type(exc).__name__}: {exc})") from exc
    except BaseException as exc:  # a Rust panic is a BaseException: nothing else is caught
        if not is_panic(exc):
            raise
        raise error(f"{what} failed: Clarabel panicked ({exc})") from exc
    return str(problem.status)
