"""Read a URDF and check its kinematic tree before Pinocchio sees it.

Pinocchio's parser crashes the process (SIGSEGV) on a joint cycle or on a chain of 5,000
links, allocates memory growing like nv³ in ``createData`` (0.6 GB at nv = 200, 4 GB at
400, measured here), and its XML reader takes time quadratic in the size of a comment. So
before it runs, the file is parsed once by ElementTree (linear time), bounded, checked, and
re-serialized: Pinocchio is handed only the robot's own top-level ``<link>``, ``<joint>`` and
``<material>`` elements, as UTF-8 text, never the raw file (no comments, no ``<transmission>``
or ``<gazebo>`` blocks, no latin-1 bytes it would store as invalid UTF-8 names).

Only the direct children of ``<robot>`` are the robot: the ``<joint>`` inside a
``<transmission>`` or ``<ros2_control>`` block names a joint, it is not one.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import deque
from pathlib import Path

from ndo_pin.errors import UrdfError

__all__ = [
    "MAX_DEPTH",
    "MAX_LINKS",
    "MAX_URDF_BYTES",
    "check_urdf_tree",
    "pinocchio_xml",
    "read_urdf",
    "welded_to_root",
]

MAX_URDF_BYTES = 10_000_000  # [bytes] 100x a xacro-expanded UR10e URDF (~100 kB)
MAX_LINKS = 1_000  # links per robot; 2,000 load in Pinocchio, 5,000 crash it
MAX_DEPTH = 500  # links on the longest root-to-leaf path
_ROBOT_TAGS = ("link", "joint", "material")


def read_urdf(path: Path) -> ET.Element:
    """Parse a URDF file into its ``<robot>`` element, with the size bound.

    Raises:
        UrdfError: the file is larger than :data:`MAX_URDF_BYTES`, is not well-formed XML,
            declares DTD entities, or its root is not ``<robot>``.
    """
    size = path.stat().st_size
    if size > MAX_URDF_BYTES:
        raise UrdfError(
            f"{path}: expected a URDF of at most {MAX_URDF_BYTES:,} bytes, got {size:,} bytes"
        )
    data = path.read_bytes()
    # ElementTree expands internal entities and urdfdom does not, so a value such as
    # mass="&m;" would be 2 kg to one parser and 0 kg to the other: refuse both readings.
    if b"<!ENTITY" in data:
        raise UrdfError(
            f"{path}: expected a URDF without DTD entity declarations (<!ENTITY ...>):"
            " Pinocchio's parser does not expand them; write the values out"
        )
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise UrdfError(f"{path}: malformed XML: {exc}") from None
    if root.tag != "robot":
        raise UrdfError(f"{path}: expected a <robot> root element, got <{root.tag}>")
    return root


def _named(root: ET.Element, tag: str, path: Path) -> dict[str, ET.Element]:
    elements: dict[str, ET.Element] = {}
    for index, element in enumerate(root.findall(tag)):
        name = element.get("name")
        if not name:
            raise UrdfError(
                f"{path}: expected a name on every <{tag}>, <{tag}> #{index + 1} has none"
            )
        if name in elements:
            raise UrdfError(f"{path}: expected unique <{tag}> names, '{name}' appears twice")
        elements[name] = element
    return elements


def check_urdf_tree(root: ET.Element, path: str | Path) -> tuple[str, dict[str, str]]:
    """Check that the robot's links and joints form one tree within the bounds.

    Args:
        root: the ``<robot>`` element.
        path: where it came from, for the messages.

    Returns:
        (name of the root link, {child link: joint name}).

    Raises:
        UrdfError: a missing or repeated name, a joint naming a missing link, a link with two
            parents, a cycle, several roots, or more than :data:`MAX_LINKS` links or
            :data:`MAX_DEPTH` levels; the message names the elements.
    """
    path = Path(path)
    links = _named(root, "link", path)
    joints = _named(root, "joint", path)
    if not links:
        raise UrdfError(f"{path}: expected at least one <link> in <robot>, got none")
    if len(links) > MAX_LINKS:
        raise UrdfError(f"{path}: expected at most {MAX_LINKS} links, got {len(links)}")
    parent_of: dict[str, str] = {}
    joint_of: dict[str, str] = {}
    children: dict[str, list[str]] = {name: [] for name in links}
    for name, joint in joints.items():
        ends = []
        for role in ("parent", "child"):
            element = joint.find(role)
            link = element.get("link") if element is not None else None
            if link not in links:
                known = sorted(links)
                shown = ", ".join(known[:20]) + (", ..." if len(known) > 20 else "")
                raise UrdfError(
                    f"{path}: joint '{name}' has {role} link '{link}', which does not exist"
                    f" (links: {shown})"
                )
            ends.append(link)
        parent, child = ends
        if child in parent_of:
            raise UrdfError(
                f"{path}: link '{child}' has two parents: joint '{joint_of[child]}' (from"
                f" '{parent_of[child]}') and joint '{name}' (from '{parent}'); a URDF is a tree"
            )
        parent_of[child], joint_of[child] = parent, name
        children[parent].append(child)
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        if not roots:
            raise UrdfError(f"{path}: expected one root link, got none: the joints form a cycle")
        raise UrdfError(
            f"{path}: expected one root link (a link no joint has as child), got {len(roots)}:"
            f" {', '.join(roots[:10])}; connect them with joints"
        )
    depth = {roots[0]: 1}
    queue = deque(roots)
    while queue:
        link = queue.popleft()
        for child in children[link]:
            depth[child] = depth[link] + 1
            if depth[child] > MAX_DEPTH:
                raise UrdfError(
                    f"{path}: expected a tree at most {MAX_DEPTH} links deep, link '{child}'"
                    f" is at depth {depth[child]}"
                )
            queue.append(child)
    unreachable = [name for name in links if name not in depth]
    if unreachable:
        raise UrdfError(
            f"{path}: the joints form a cycle through links {', '.join(unreachable[:10])}"
            f" (joint '{joint_of[unreachable[0]]}' closes it); a URDF is a tree"
        )
    return roots[0], joint_of


def welded_to_root(root: ET.Element, root_link: str) -> set[str]:
    """The links joined to ``root_link`` by fixed joints only: on a fixed base they never
    move, so their inertia never enters the dynamics."""
    children: dict[str, list[str]] = {}
    for joint in root.findall("joint"):
        if joint.get("type") == "fixed":
            parent, child = joint.find("parent"), joint.find("child")
            children.setdefault(parent.get("link"), []).append(child.get("link"))
    welded, stack = {root_link}, [root_link]
    while stack:
        for child in children.get(stack.pop(), []):
            if child not in welded:
                welded.add(child)
                stack.append(child)
    return welded


def pinocchio_xml(root: ET.Element) -> str:
    """The robot's own ``<link>``, ``<joint>`` and ``<material>`` elements as URDF text."""
    robot = ET.Element("robot", {"name": root.get("name", "robot")})
    robot.extend(child for child in root if child.tag in _ROBOT_TAGS)
    return ET.tostring(robot, encoding="unicode")
