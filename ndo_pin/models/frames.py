"""Which frame of a model is its tip: where paths are traced and forces drawn."""

from __future__ import annotations

import pinocchio as pin

__all__ = ["tip_frame"]


def tip_frame(model: pin.Model) -> str:
    """``"tip"`` if the model has it, else the last body frame on the arm's end joint.

    The end joint is the deepest joint every leaf joint hangs from: the last joint of a
    serial arm, the wrist of an arm with free fingers (a Panda's hand TCP then, not a
    finger). A URDF may list sensor links after the hand (franky's FR3 has accelerometer
    links on links 0–5 last), so the last body frame alone can sit on the base. Where the
    leaves branch at the root (a mobile base with an arm and a head), the last body frame.
    """
    if model.existFrame("tip"):
        return "tip"
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY]
    if not bodies:
        return model.frames[len(model.frames) - 1].name
    parents = set(model.parents[1:])
    leaves = [j for j in range(1, model.njoints) if j not in parents]
    common = set(range(model.njoints))
    for leaf in leaves:
        common &= set(model.supports[leaf])
    end = max(common)
    on_end = [f.name for f in bodies if f.parentJoint == end]
    return on_end[-1] if end > 0 and on_end else bodies[-1].name
