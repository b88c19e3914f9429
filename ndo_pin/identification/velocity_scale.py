"""Choosing the Coulomb velocity scale v_s of tanh(q̇/v_s) from the data.

v_s enters the regressor nonlinearly, only through the Coulomb columns. A wrong v_s is not
absorbed by the Coulomb level: with v_s too small the model switches the friction too early
and the fit moves the missing slope into the viscous term (a plant with v_s = 0.05 rad/s
fitted with 0.01 gave a wrist viscous coefficient 20× the truth). So v_s is chosen by a
one-dimensional search on held-out samples:

1. the rows of every log are built once (``parallel``, all columns), filtered in parallel;
2. the kept samples are split into blocks of ``_BLOCK`` seconds, alternately fitting and
   held out (filtered rows are correlated over about 1/cutoff, so blocks, not samples);
3. for each candidate v_s on a logarithmic grid the Coulomb columns are replaced (tanh of
   the log's q̇, low-passed by the same filter), θ is fitted by regularised least squares
   on the fitting blocks (the same ρ toward the URDF as the final fit, no LMI), and the
   RMS torque error on the held-out blocks is recorded;
4. the grid's minimum is refined by a parabola in log v_s through it and its neighbours.

The winner goes to the physically consistent fit (``consistency``); the curve is kept.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ndo_pin.friction import JointFriction
from ndo_pin.identification.filtering import kept_samples, log_rate, lowpass
from ndo_pin.identification.parallel import filtered_rows
from ndo_pin.identification.regressor import Terms

__all__ = ["GRID", "ScaleSearch", "search_velocity_scale"]

GRID = tuple(float(v) for v in np.geomspace(1e-3, 0.3, 13))
"""Candidate v_s [rad/s]: 1 mrad/s (a stiff Coulomb switch) to 0.3 rad/s, 13 points."""
_BLOCK = 1.0  # [s]


class ScaleSearch(NamedTuple):
    """The search's result: ``velocity_scale`` [rad/s], the candidates (k,) [rad/s] and the
    held-out RMS torque error of each (k,) [N·m] (over all joints)."""

    velocity_scale: float
    candidates: tuple[float, ...]
    held_out_rms: tuple[float, ...]


def _coulomb(dq: np.ndarray, velocity_scale: float, cutoff: float, rate: float) -> np.ndarray:
    unit = JointFriction((1.0,) * dq.shape[1], (0.0,) * dq.shape[1], velocity_scale=velocity_scale)
    return lowpass(unit.torque(dq), cutoff, rate)


def search_velocity_scale(
    model, data, terms: Terms, arrays, scale, prior, cutoff, stride, regularization
) -> ScaleSearch:
    """The v_s of ``terms`` (which must include "coulomb") that predicts held-out rows best.

    Args:
        model, data, terms: as ``parallel.filtered_rows``.
        arrays: per log (t, positions, dq or None, tau), the model's joint order.
        scale, prior: parameter scales s and θ_nom, (p,).
        cutoff, stride: as ``identify``.
        regularization: ρ [N·m²].
    """
    nv, p = model.nv, terms.size(model)
    column = terms.names(model).index(f"coulomb.{model.names[1]}")
    W_parts, y_parts, dq_parts, held_parts = [], [], [], []
    for t, positions, dq, tau in arrays:
        t = np.asarray(t, dtype=float)
        rate = log_rate(t, cutoff)
        chunks = list(
            filtered_rows(model, data, terms, t, positions, dq, tau, cutoff=cutoff, stride=stride)
        )
        W_parts.append(np.concatenate([W for W, _ in chunks]).reshape(-1, nv, p))
        y_parts.append(np.concatenate([y for _, y in chunks]).reshape(-1, nv))
        edge = 0.2 if dq is not None else 0.4
        step = stride if stride is not None else max(1, math.floor(rate / (10.0 * cutoff)))
        keep = kept_samples(t, edge, step)
        velocity = (
            dq if dq is not None else np.gradient(lowpass(positions, cutoff, rate), t, axis=0)
        )
        dq_parts.append((velocity, keep, rate))
        held_parts.append((np.floor((t[keep] - t[keep[0]]) / _BLOCK) % 2).astype(bool))
    W = np.concatenate(W_parts) * scale
    y = np.concatenate(y_parts)
    held = np.concatenate(held_parts)
    joints = np.arange(nv)
    W[:, joints, column + joints] = 0.0  # the Coulomb columns: per candidate, below
    # Gram matrices without the Coulomb columns, once; each candidate only adds its own
    # (diagonal per joint) columns: O(n·p) per candidate instead of O(n·p²)
    parts = []
    for rows in (~held, held):
        F, target = W[rows], y[rows]
        flat = F.reshape(-1, p)
        parts.append((F, target, flat.T @ flat, flat.T @ target.reshape(-1), target.size))
    x0 = prior / scale
    coulomb_scale = scale[column + joints]

    def normal(which: int, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, int]:
        F, target, gram, moment, rows = parts[which]
        gram, moment = gram.copy(), moment.copy()
        cross = np.einsum("njp,nj->jp", F, c)  # F_jᵀ c_j per joint
        gram[:, column + joints] += cross.T
        gram[column + joints, :] += cross
        gram[column + joints, column + joints] += np.sum(c * c, axis=0)
        moment[column + joints] += np.sum(c * target, axis=0)
        return gram, moment, float(np.sum(target * target)), rows

    def error(velocity_scale: float) -> float:
        columns = np.concatenate(
            [_coulomb(v, velocity_scale, cutoff, rate)[keep] for v, keep, rate in dq_parts]
        )
        columns = columns * coulomb_scale
        gram, moment, _, rows = normal(0, columns[~held])
        x = np.linalg.solve(
            gram / rows + regularization * np.eye(p), moment / rows + regularization * x0
        )
        gram, moment, energy, rows = normal(1, columns[held])
        squares = x @ gram @ x - 2.0 * moment @ x + energy
        return float(np.sqrt(max(squares, 0.0) / rows))

    errors = [error(v) for v in GRID]
    best = int(np.argmin(errors))
    chosen = GRID[best]
    if 0 < best < len(GRID) - 1:  # vertex of the parabola through log v_s and the errors
        u = np.log(GRID[best - 1 : best + 2])
        a, b, _ = np.polyfit(u, errors[best - 1 : best + 2], 2)
        if a > 0:
            chosen = float(np.exp(np.clip(-b / (2 * a), u[0], u[2])))
    return ScaleSearch(chosen, GRID, tuple(errors))
