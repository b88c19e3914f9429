"""A robot drawn as one meshcat node per joint, so that a live pose costs one command per joint.

``Scene.add_robot`` (Pinocchio's ``MeshcatVisualizer``) keeps every shape at the root and
sends each one its world placement on every ``display``: 34 commands for FR3's stick figure,
each a round trip to the meshcat server (~2 ms on a busy 2-core machine: 90 ms a pose). Here
each shape sits under the node of the joint that carries it, at its fixed placement in that
joint's frame, sent once; a pose then moves the joint nodes only (7 commands for a 7-joint
arm), and meshcat composes the transforms.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer
from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

from ndo_pin.viz import shapes
from ndo_pin.viz.geometry import VisualRobot, check_configurations

__all__ = ["JointedRobot"]


class JointedRobot:
    """A robot in a live meshcat viewer, posed by its joints' placements.

    Args:
        viewer: the ``meshcat.Visualizer`` (e.g. ``Scene.viewer``).
        visual: the robot and its shapes.
        root: the node it is drawn under.
        color: one colour for every shape ("#rrggbb"); None keeps the model's colours.
    """

    def __init__(self, viewer, visual: VisualRobot, root: str, color: str | None = None) -> None:
        self._viewer, self._visual = viewer, visual
        self._data = visual.model.createData()
        rgba = None if color is None else shapes.color_rgba(color)
        loader = MeshcatVisualizer(visual.model, None, visual.visual_model)
        loader.initViewer(viewer=viewer)
        joints = set()
        for obj in visual.visual_model.geometryObjects:
            # The visualizer names a shape's node "<group>/<name>": the group is its joint's node.
            loader.viewerVisualGroupName = f"{root}/joint{obj.parentJoint}"
            loader.loadViewerGeometryObject(obj, pin.GeometryType.VISUAL, rgba)
            node = loader.getViewerNodeName(obj, pin.GeometryType.VISUAL)
            local = applyScalingOnHomegeneousTransform(obj.placement.homogeneous, obj.meshScale)
            viewer[node].set_transform(local)
            joints.add(int(obj.parentJoint))
        # The universe's node never moves: it keeps meshcat's identity transform.
        self._nodes = [(j, viewer[f"{root}/joint{j}"]) for j in sorted(joints) if j > 0]

    def transforms(self, q: np.ndarray) -> list[tuple[object, np.ndarray]]:
        """(meshcat node, 4×4 world transform) of each moving joint at ``q`` (nq,), to send
        in one batch (``ndo_pin.live._viewer``) rather than one round trip each."""
        model, data = self._visual.model, self._data
        pin.forwardKinematics(model, data, check_configurations(model, q, None))
        return [(node, data.oMi[joint].homogeneous) for joint, node in self._nodes]

    def display(self, q: np.ndarray) -> np.ndarray:
        """Pose the robot at ``q`` (nq,) [rad or m].

        Returns:
            The joints' world positions [m] (njoints, 3), e.g. to frame a camera.
        """
        for node, matrix in self.transforms(q):
            node.set_transform(matrix)
        return np.array([M.translation for M in self._data.oMi])
