"""The rows of τ = W θ, filtered in parallel: the same zero-phase low-pass on τ and on W.

τ_k = W(q_k, q̇_k, q̈_k) θ holds sample by sample, and a linear filter F keeps it:
F[τ] = F[W] θ, column by column. So the regressor is built from the log's own samples
(q̇ as logged, q̈ by central differences of it, ``numpy.gradient`` on the stamps), and then
both sides go through F, a Butterworth low-pass of order 4 at ``cutoff`` run forwards and
backwards (``scipy.signal.sosfiltfilt``: no delay). The noise that differentiation amplifies
enters W linearly through the q̈ columns and is removed by F like that of τ.

Filtering the signals BEFORE the nonlinear columns instead (tanh(q̇/v_s), products of
velocities) breaks the identity wherever the motion has content above the cut-off: at each
velocity reversal Coulomb friction switches within milliseconds, a step that a closed-loop
run's acceleration carries and its smooth motor torque does not (measured on the tests'
20 s Panda log, plain least squares: Coulomb off by up to 7 % and viscous by up to 62 %
with filtered signals, within 3 % filtered in parallel; ``tests/test_identification.py``).
This is the "parallel filtering" of the identification literature
(W. Khalil, E. Dombre, "Modeling, Identification and Control of Robots", Hermes Penton
Science, 2002).

Timing: the log's τ[k] is held over [t_k, t_k+1] and the central difference at sample k
spans [t_k−1, t_k+1], so the torque matched to sample k is ½(τ[k−1] + τ[k]).

Long logs are processed in chunks with a margin of 4/cutoff seconds on each side (the
filter's impulse response has died out by then), so memory stays O(chunk·nv·p). After F
the rows carry nothing above the cut-off, so every ``stride``-th is enough: by default the
stride keeps ≥ 10 samples per period of the cut-off.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from ndo_pin.identification.filtering import kept_samples, log_rate, lowpass
from ndo_pin.identification.regressor import Terms, regressor
from ndo_pin.logs.model_order import configuration

__all__ = ["filtered_rows"]

_CHUNK = 4000


def filtered_rows(
    model: pin.Model,
    data: pin.Data,
    terms: Terms,
    t: np.ndarray,
    positions: np.ndarray,
    dq: np.ndarray | None,
    tau: np.ndarray,
    *,
    cutoff: float = 10.0,
    edge: float = 0.2,
    stride: int | None = None,
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield chunks (F[W] rows (n·nv, p), F[τ − τ_known] (n·nv,)) of one log.

    Args:
        model, data, terms: the regressor's model, its Data, the columns.
        t: time stamps [s], (N,).
        positions: one position per joint [rad], (N, nv).
        dq: velocities [rad/s], (N, nv); None to differentiate the low-passed positions.
        tau: motor torques held over [t_k, t_k+1] [N·m], (N, nv).
        cutoff: the low-pass cut-off [Hz].
        edge: seconds dropped at each end (filter start-up) [s]; twice that without dq.
        stride: keep every stride-th filtered sample; None for ≥ 10 per cut-off period.

    Raises:
        InvalidInputError: see :func:`log_rate`; a bad stride; a log shorter than 2·edge.
    """
    t = np.asarray(t, dtype=float)
    rate = log_rate(t, cutoff)
    if dq is None:  # filtered twice (positions, then rows): twice the start-up to drop
        dq = np.gradient(lowpass(positions, cutoff, rate), t, axis=0)
        edge = 2.0 * edge
    ddq = np.gradient(dq, t, axis=0)
    held = np.array(tau, dtype=float)
    held[1:] = 0.5 * (held[1:] + held[:-1])
    if stride is None:
        stride = max(1, math.floor(rate / (10.0 * cutoff)))
    keep = kept_samples(t, edge, stride)
    count, nv, p = len(t), model.nv, terms.size(model)
    margin = math.ceil(4.0 * rate / cutoff)
    for start in range(0, count, _CHUNK):
        rows = keep[(keep >= start) & (keep < start + _CHUNK)]
        if len(rows) == 0:
            continue
        lo, hi = max(0, start - margin), min(count, start + _CHUNK + margin)
        q = configuration(model, positions[lo:hi])
        W, known = regressor(model, data, terms, q, dq[lo:hi], ddq[lo:hi])
        y = held[lo:hi] - known.reshape(hi - lo, nv)
        W = lowpass(W.reshape(hi - lo, nv * p), cutoff, rate)
        y = lowpass(y, cutoff, rate)
        yield W[rows - lo].reshape(-1, p), y[rows - lo].reshape(-1)
