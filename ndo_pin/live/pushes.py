"""What franky-sim is told to do to the arm, and what it reports it did: pushes, payload, truth.

A ``SimSpec`` is JSON-able (``to_dict``/``from_dict``): the launcher hands it to the server
process (``ndo_pin.live.simserver``), whose pre-step callback applies each ``Push`` as a
world-frame force at a body's centre of mass, or at a point fixed in the body (``Push.point``:
the force and its moment about the centre of mass, MuJoCo's ``xfrc_applied``). The server writes
what it applied, step by step, to a JSON-lines truth file that :func:`read_truth` reads:

* ``{"push": i, "body": ..., "force": [3], "t": [...], "t_sim": [...], "tau": [[7], ...]}``
  per finished push, ``t`` the robot's clock (``RobotState.time``) of the state that
  follows each step, ``t_sim`` MuJoCo's clock, ``tau`` = Jᵀ F at each step [N·m] (the
  body's centre-of-mass Jacobian, ``mujoco.mj_jacBodyCom``, or the point's, ``mj_jac``, on
  the arm's 7 joints), and ``"point"`` [3], where it pushed at its first step (world [m]);
* ``{"contact": "start" | "end", "t": ..., "t_sim": ...}`` when MuJoCo's contact count
  leaves or returns to its resting value (the arm touching the floor or itself), so a run
  can show it stayed free.

Push times are on the robot's clock [s]: the milliseconds since the client connected, which
is what the client logs, so events align without guessing offsets.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ndo_pin.checks import finite_number, finite_vector
from ndo_pin.errors import InvalidInputError

__all__ = ["AppliedPush", "Push", "SimSpec", "SimTruth", "random_pushes", "read_truth"]

BODIES = ("link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand")
"""The FR3's bodies a push may load (in franky-sim: ``robot0_fr3_link5``, ``robot0_hand``)."""


@dataclass(frozen=True)
class Push:
    """A constant world-frame force on one body for a while.

    Attributes:
        body: one of ``BODIES``.
        force: the force at the body's centre of mass, world frame [N], (3,).
        start: when it starts, on the robot's clock [s].
        duration: how long it lasts [s], > 0.
        point: where it pushes, in the body's frame [m], (3,) (franky-sim's FR3 bodies have
            the frames of the URDF's links); None for the centre of mass.
    """

    body: str
    force: tuple[float, float, float]
    start: float
    duration: float
    point: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.body not in BODIES:
            raise InvalidInputError(f"expected Push.body in {list(BODIES)}, got {self.body!r}")
        force = finite_vector("Push.force", self.force, 3)
        object.__setattr__(self, "force", tuple(float(v) for v in force))
        object.__setattr__(self, "start", finite_number("Push.start", self.start, "[s]"))
        duration = finite_number("Push.duration", self.duration, "[s]")
        if duration <= 0.0:
            raise InvalidInputError(f"expected Push.duration > 0 [s], got {self.duration!r}")
        object.__setattr__(self, "duration", duration)
        if self.point is not None:
            point = finite_vector("Push.point", self.point, 3)
            object.__setattr__(self, "point", tuple(float(v) for v in point))

    @property
    def end(self) -> float:
        """start + duration [s]."""
        return self.start + self.duration


@dataclass(frozen=True)
class SimSpec:
    """How franky-sim is set up: pushes known in advance, and a payload the model ignores.

    Attributes:
        pushes: applied in their time order (more can be sent to a running server).
        payload: mass added at the hand [kg], ≥ 0 (a body fixed to ``robot0_hand``).
        payload_com: its position in the hand's frame [m], (3,).
        initial_q: the arm's starting pose [rad], (7,), or ``None`` for franky-sim's.
        lockstep: during a motion, the server waits for the client's command of each
            cycle before stepping (up to 2 s, ``simprocess.LOCKSTEP_STALL``; a step taken
            without it is in ``SimTruth.late``), so a loaded machine slows the simulated
            robot instead of making it lose cycles;
            ``False`` is franky-sim's own loop, which steps on with the last command that
            arrived.
    """

    pushes: tuple[Push, ...] = ()
    payload: float = 0.0
    payload_com: tuple[float, float, float] = (0.0, 0.0, 0.1)
    initial_q: tuple[float, ...] | None = None
    lockstep: bool = True

    def __post_init__(self) -> None:
        if any(not isinstance(p, Push) for p in self.pushes):
            raise InvalidInputError("expected SimSpec.pushes as Push objects")
        object.__setattr__(self, "pushes", tuple(sorted(self.pushes, key=lambda p: p.start)))
        mass = finite_number("SimSpec.payload", self.payload, "[kg]")
        if mass < 0.0:
            raise InvalidInputError(f"expected SimSpec.payload >= 0 [kg], got {self.payload!r}")
        object.__setattr__(self, "payload", mass)
        com = finite_vector("SimSpec.payload_com", self.payload_com, 3)
        object.__setattr__(self, "payload_com", tuple(com.tolist()))
        if self.initial_q is not None:
            q = finite_vector("SimSpec.initial_q", self.initial_q, 7)
            object.__setattr__(self, "initial_q", tuple(q.tolist()))
        if not isinstance(self.lockstep, bool):
            raise InvalidInputError(
                f"expected SimSpec.lockstep as True or False, got {self.lockstep!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict (:meth:`from_dict` reads it back)."""
        return {
            "pushes": [push_dict(p) for p in self.pushes],
            "payload": self.payload,
            "payload_com": list(self.payload_com),
            "initial_q": None if self.initial_q is None else list(self.initial_q),
            "lockstep": self.lockstep,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SimSpec:
        """The spec of a :meth:`to_dict` dict.

        Raises:
            InvalidInputError: not a dict, unknown keys, or bad values (named).
        """
        if not isinstance(data, dict):
            raise InvalidInputError(f"expected a SimSpec as a dict, got {type(data).__name__}")
        unknown = set(data) - {"pushes", "payload", "payload_com", "initial_q", "lockstep"}
        if unknown:
            raise InvalidInputError(f"unknown SimSpec keys {sorted(unknown)}")
        pushes = tuple(push_from_dict(p) for p in data.get("pushes", ()))
        return cls(
            pushes,
            data.get("payload", 0.0),
            tuple(data.get("payload_com", (0.0, 0.0, 0.1))),
            data.get("initial_q"),
            data.get("lockstep", True),
        )


def push_dict(push: Push) -> dict[str, Any]:
    """A push as a JSON-able dict (``point`` only when it has one)."""
    out = {"body": push.body, "force": list(push.force), "start": push.start,
           "duration": push.duration}  # fmt: skip
    if push.point is not None:
        out["point"] = list(push.point)
    return out


def push_from_dict(data: Any) -> Push:
    """A push from :func:`push_dict`'s dict.

    Raises:
        InvalidInputError: not a dict with body, force, start and duration (and point).
    """
    keys = {"body", "force", "start", "duration"}
    if not isinstance(data, dict) or not keys <= set(data) <= keys | {"point"}:
        raise InvalidInputError(f"expected a push as a dict with keys {sorted(keys)}, got {data!r}")
    point = data.get("point")
    return Push(data["body"], tuple(data["force"]), data["start"], data["duration"],
                None if point is None else tuple(point))  # fmt: skip


def random_pushes(
    count: int,
    *,
    start: float,
    spacing: float = 1.0,
    duration: tuple[float, float] = (0.3, 0.5),
    force: tuple[float, float] = (12.0, 25.0),
    bodies: tuple[str, ...] = ("link4", "link5", "link7"),
    seed: int = 0,
) -> tuple[Push, ...]:
    """``count`` seeded pushes, one every ``spacing`` seconds, each on one body.

    Args:
        count: number of pushes.
        start: the first one's start on the robot's clock [s].
        spacing: from one start to the next [s]; must exceed the longest duration.
        duration: (shortest, longest) duration [s].
        force: (least, most) magnitude [N]; the direction is horizontal, uniformly random.
        bodies: drawn from uniformly.
        seed: seed of every draw.
    """
    if not duration[1] < spacing:
        raise InvalidInputError(
            f"expected the longest duration {duration[1]!r} s below the spacing {spacing!r} s"
        )
    rng = np.random.default_rng(seed)
    pushes = []
    for i in range(int(count)):
        angle = rng.uniform(0.0, 2.0 * np.pi)
        magnitude = rng.uniform(*force)
        vector = (magnitude * np.cos(angle), magnitude * np.sin(angle), 0.0)
        pushes.append(Push(str(rng.choice(bodies)), vector, start + i * spacing,
                           float(rng.uniform(*duration))))  # fmt: skip
    return tuple(pushes)


@dataclass(frozen=True, eq=False)
class AppliedPush:
    """One push as the server applied it.

    Attributes:
        body: the body it loaded.
        force: the world-frame force [N], (3,).
        t: the robot's clock at each step it acted [s], (N,).
        t_sim: MuJoCo's clock at those steps [s], (N,).
        tau: Jᵀ F on the 7 joints at each step [N·m], (N, 7).
        point: where it pushed at its first step, world frame [m], (3,) (the centre of mass
            for a push without a point).
    """

    body: str
    force: np.ndarray
    t: np.ndarray
    t_sim: np.ndarray
    tau: np.ndarray
    point: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))

    @property
    def start(self) -> float:
        """The robot's clock at its first step [s]."""
        return float(self.t[0])

    @property
    def end(self) -> float:
        """The robot's clock at its last step [s]."""
        return float(self.t[-1])


@dataclass(frozen=True, eq=False)
class SimTruth:
    """What a franky-sim server reported applying.

    Attributes:
        pushes: every finished push, in time order.
        contacts: (start, end) on the robot's clock [s] of each spell in which MuJoCo saw
            more contacts than at rest (end NaN if still open).
        late: the robot times [s] at which a lockstepped server stepped without the command
            of a client that had been answering it (a stall of over 2 s): from there on the
            run is not the one a machine without load gives.
    """

    pushes: tuple[AppliedPush, ...] = ()
    contacts: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    late: tuple[float, ...] = ()

    def torque(self, t: np.ndarray) -> np.ndarray:
        """The applied Jᵀ F at the robot times ``t`` [s] (zero between pushes) [N·m], (N, 7)."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((len(t), 7))
        for push in self.pushes:
            index = np.searchsorted(push.t, t)
            inside = (t >= push.t[0] - 1e-9) & (t <= push.t[-1] + 1e-9)
            out[inside] = push.tau[np.clip(index[inside], 0, len(push.t) - 1)]
        return out


def read_truth(path: str | os.PathLike) -> SimTruth:
    """The truth file a server wrote so far (a missing file is an empty truth)."""
    path = Path(path)
    if not path.exists():
        return SimTruth()
    pushes, contacts, late, open_start = [], [], [], None
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.endswith("}"):  # a line the server is still writing
            continue
        row = json.loads(line)
        if "push" in row:
            pushes.append(AppliedPush(row["body"], np.array(row["force"]), np.array(row["t"]),
                                      np.array(row["t_sim"]), np.array(row["tau"]),
                                      np.array(row.get("point", [np.nan] * 3))))  # fmt: skip
        elif "late" in row:
            late.append(float(row["late"]))
        elif row.get("contact") == "start":
            open_start = float(row["t"])
        elif row.get("contact") == "end" and open_start is not None:
            contacts.append((open_start, float(row["t"])))
            open_start = None
    if open_start is not None:
        contacts.append((open_start, float("nan")))
    return SimTruth(tuple(sorted(pushes, key=lambda p: p.start)), tuple(contacts), tuple(late))
