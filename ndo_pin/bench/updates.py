"""Microseconds per observer update against Pinocchio's ABA (``python -m ndo_pin bench``).

Every row is measured in one run on one machine: the ratios are the numbers to quote, the
absolute times are noisy. Each time is the best of ``--repeat`` batches of ``--number``
calls, after one warm-up batch, interleaved, on a fixed sample (``ndo_pin.timing``).

"textbook" is the paper's eqs. (10)–(13) written literally, as most codes do: M by CRBA,
``np.linalg.inv(M)`` every sample, L = Y M⁻¹, C q̇ and G from separate calls, explicit
Euler on ψ. It is a yardstick only, not part of the library.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin import timing
from ndo_pin.models.loading import load_model
from ndo_pin.observers.gains import gain_matrix
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

__all__ = ["BenchRow", "bench_model", "format_table"]


class BenchRow(NamedTuple):
    """One model's timings [µs per call]."""

    model: str
    nv: int
    aba_us: float
    default_us: float
    implicit_us: float
    textbook_us: float


class _Textbook:
    """Eqs. (10)–(13) literally: explicit M⁻¹ every sample, explicit Euler on ψ."""

    def __init__(self, model: pin.Model, gain: float) -> None:
        self.model, self.data = model, model.createData()
        self.gain = np.array(gain_matrix(model.nv, gain))
        self.psi = np.zeros(model.nv)

    def update(self, q, dq, tau, dt):
        model, data = self.model, self.data
        inverse = np.linalg.inv(pin.crba(model, data, q))
        lgain = self.gain @ inverse
        coriolis = pin.computeCoriolisMatrix(model, data, q, dq) @ dq
        gravity = pin.computeGeneralizedGravity(model, data, q)
        p = self.gain @ dq
        self.psi = self.psi + dt * (-lgain @ self.psi + lgain @ (coriolis + gravity - tau - p))
        return self.psi + p


def bench_model(
    name: str,
    number: int = 2000,
    repeat: int = 5,
    gain: float = 50.0,
    model: pin.Model | None = None,
) -> BenchRow:
    """Time ABA, the default (momentum) update, the implicit-ψ update and the textbook step.

    Args:
        name: anything ``load_model`` takes (the row's label).
        number: calls per batch.
        repeat: batches; the best is kept.
        gain: the paper's scalar c.
        model: the model, already loaded from ``name``; ``None`` loads it.

    Returns:
        A :class:`BenchRow`.
    """
    model = load_model(name) if model is None else model
    q, dq, tau = timing.sample(model)
    dt = 1e-3
    calls = {}
    for method in ("momentum", "implicit"):
        observer = NonlinearDisturbanceObserver(model, gain=gain, method=method)
        observer.reset(q, dq)
        calls[method] = observer.update
    calls["textbook"] = _Textbook(model, gain).update
    timers = {
        label: timing.timer("update(q, dq, tau, dt)", update=update, q=q, dq=dq, tau=tau, dt=dt)
        for label, update in calls.items()
    }
    timers["aba"] = timing.aba_timer(model, q, dq, tau)
    with np.errstate(all="ignore"):  # the textbook step diverges on stiff arms; time it anyway
        us = timing.best_us(timers, number, repeat)
    return BenchRow(str(name), model.nv, us["aba"], us["momentum"], us["implicit"], us["textbook"])


def format_table(rows: list[BenchRow]) -> str:
    """A Markdown table of the rows, with the ratios the README quotes."""
    lines = [
        "| model | nv | aba [µs] | default update [µs] | default / aba | implicit-ψ [µs] |"
        " textbook [µs] | textbook / default |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.model} | {r.nv} | {r.aba_us:.2f} | {r.default_us:.2f} |"
            f" {r.default_us / r.aba_us:.1f}× | {r.implicit_us:.2f} | {r.textbook_us:.2f} |"
            f" {r.textbook_us / r.default_us:.1f}× |"
        )
    return "\n".join(lines)
