"""``load_model``: the bundled arm, any URDF file, or an example-robot-data robot, checked.

The path of a URDF through the checks (each raises a :class:`~ndo_pin.errors.UrdfError` that
names the file and the element):

1. read with the size bound, no DTD entities (:mod:`ndo_pin.models.urdf_tree`);
2. the robot's own links and joints form one tree within the bounds;
3. every ``<inertial>`` number read the way urdfdom reads it
   (:mod:`ndo_pin.models.urdf_inertials`); each link judged, errors or
   :class:`~ndo_pin.errors.NdoWarning` (:mod:`ndo_pin.models.validation`), optionally balanced;
4. mesh URIs resolved, if ``package_dirs`` is given (:mod:`ndo_pin.models.meshes`);
5. Pinocchio builds the model from the checked elements; its body inertias must equal the
   file's; joints are locked (:mod:`ndo_pin.models.reduce`); size, limits and M(q) ≻ 0.
"""

from __future__ import annotations

import contextlib
import difflib
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path

import pinocchio as pin

from ndo_pin.errors import ModelError, ModelNotFoundError, UnknownRobotError, UrdfError
from ndo_pin.models.reduce import PANDA_FINGER_JOINTS
from ndo_pin.models.reduce import _positions as lock_positions
from ndo_pin.models.reduce import lock_joints as _lock
from ndo_pin.models.urdf_inertials import check_against_file, read_inertials
from ndo_pin.models.urdf_tree import check_urdf_tree, pinocchio_xml, read_urdf, welded_to_root
from ndo_pin.models.validation import balance_links, balance_model, check_links, check_model

__all__ = ["BUNDLED_MODELS", "REDUCED_MODELS", "bundled_urdf_path", "load_model", "robot_name"]

BUNDLED_MODELS = ("arm3r",)
# Names for reduced example-robot-data robots: name -> (robot, joints locked at neutral).
REDUCED_MODELS = {"panda_arm": ("panda", PANDA_FINGER_JOINTS)}

LockSpec = Iterable[str] | Mapping[str, float] | None


def bundled_urdf_path(name: str = "arm3r") -> Path:
    """Path of a bundled URDF inside the installed package.

    Args:
        name: one of :data:`BUNDLED_MODELS`.

    Returns:
        The file's path (the package ships it as data, so this works for any install).
    """
    if name not in BUNDLED_MODELS:
        raise UnknownRobotError(f"expected a bundled model {BUNDLED_MODELS}, got {name!r}")
    return Path(str(resources.files("ndo_pin.models") / "data" / f"{name}.urdf"))


@contextlib.contextmanager
def _captured_stderr():
    """Collect what C++ code writes to file descriptor 2 (Python's sys.stderr misses it)."""
    captured: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode(errors="replace").strip())


def _build(xml: str, path: Path, root_joint: pin.JointModel | None) -> pin.Model:
    with _captured_stderr() as printed:
        try:
            if root_joint is None:
                model, error = pin.buildModelFromXML(xml), None
            else:
                model, error = pin.buildModelFromXML(xml, root_joint), None
        except (ValueError, RuntimeError) as exc:
            model, error = None, exc
    if model is None:
        # urdfdom prints "Error: <reason>" lines followed by "at line N in <file.cpp>".
        lines = [ln.strip() for ln in printed[0].splitlines()]
        reasons = [ln.removeprefix("Error:").strip() for ln in lines if ln.startswith("Error:")]
        reason = "; ".join(reasons) or printed[0] or str(error)
        raise UrdfError(f"{path}: Pinocchio could not build a model: {reason}") from None
    return model


def _load_urdf(
    path: Path,
    *,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    lock_joints: LockSpec = None,
    strict: bool = False,
    balance_inertia: bool = False,
    root_joint: pin.JointModel | None = None,
) -> pin.Model:
    if not path.is_file():
        raise ModelNotFoundError(f"expected a URDF file, but {str(path)!r} does not exist")
    root = read_urdf(path)
    root_link, _ = check_urdf_tree(root, path)
    inertials = read_inertials(root, path)
    if balance_inertia and balance_links(root, inertials):
        inertials = read_inertials(root, path)
    static = frozenset(welded_to_root(root, root_link)) if root_joint is None else frozenset()
    check_links(inertials, path, strict, static)
    if package_dirs is not None:
        from ndo_pin.models.meshes import resolve_meshes

        resolve_meshes(root, path, package_dirs)
    model = _build(pinocchio_xml(root), path, root_joint)
    check_against_file(model, inertials, path)
    if lock_joints is not None:
        model = _lock(model, lock_joints, str(path))
    check_model(model, str(path), bodies=False)
    return model


def _example_robot_names() -> list[str]:
    from example_robot_data.robots_loader import ROBOTS

    return sorted(ROBOTS)


def robot_name(text: str) -> str:
    """The known robot name ``text`` means: itself, or the one name equal to it but for case
    (``"UR5"`` → ``"ur5"``, ``"Panda"`` → ``"panda"``).

    Raises:
        UnknownRobotError: no such name; the message is one short line, with the close
            matches (``difflib``) if there are any.
    """
    names = [*BUNDLED_MODELS, *REDUCED_MODELS, *_example_robot_names()]
    if text in names:
        return text
    same = [name for name in names if name.casefold() == text.casefold()]
    if len(same) == 1:
        return same[0]
    close = same or difflib.get_close_matches(text.casefold(), names, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
    raise UnknownRobotError(
        f"expected a URDF path, a bundled model {list(BUNDLED_MODELS)} or an example-robot-data"
        f" name, got {text!r}{hint} ({len(names)} known names, e.g. arm3r, panda_arm, panda,"
        " ur5, xarm7: see load_model)"
    )


def _example_robot(name: str, options: dict) -> pin.Model:
    """An example-robot-data robot: through the URDF checks when its loader only reads a
    URDF, else through its own loader and the model checks."""
    from example_robot_data.robots_loader import ROBOTS, RobotLoader, getModelPath

    loader = ROBOTS[name]
    plain = loader.__init__ is RobotLoader.__init__ and not loader.has_rotor_parameters
    if plain and loader.urdf_filename and not loader.sdf_filename:
        subpath = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        try:
            path = Path(os.path.normpath(Path(getModelPath(subpath)) / subpath))
        except OSError as exc:
            raise ModelError(f"example-robot-data knows {name!r} but has no file: {exc}") from None
        root_joint = pin.JointModelFreeFlyer() if loader.free_flyer else None
        return _load_urdf(path, root_joint=root_joint, **options)
    import example_robot_data

    try:
        with _captured_stderr():
            model = example_robot_data.load(name).model
    except Exception as exc:  # its loaders raise ImportError, OSError, RuntimeError...
        raise ModelError(
            f"example-robot-data knows {name!r} but cannot load it here:"
            f" {type(exc).__name__}: {exc}"
        ) from None
    return _checked_model(model, name, options)


def _checked_model(model: pin.Model, name: str, options: dict) -> pin.Model:
    if options["package_dirs"] is not None:
        raise ModelError(f"{name}: package_dirs applies to URDF files, not to a built model")
    if options["balance_inertia"]:
        model, _ = balance_model(model)
    if options["lock_joints"] is not None:
        model = _lock(model, options["lock_joints"], name)
    check_model(model, name, strict=options["strict"])
    return model


def load_model(
    source: str | os.PathLike | pin.Model = "arm3r",
    *,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    lock_joints: LockSpec = None,
    strict: bool = False,
    balance_inertia: bool = False,
) -> pin.Model:
    """Load and validate a robot model.

    Args:
        source: ``"arm3r"`` (the paper's bundled 3R arm), a path to a URDF file (ROS
            ``<transmission>``, ``<gazebo>``, ``<ros2_control>`` blocks are ignored), an
            example-robot-data robot name (``"ur5"``, ``"panda"``, ``"xarm7"``, ...), a name of
            :data:`REDUCED_MODELS` (``"panda_arm"``: the Panda with its fingers locked), or a
            ``pinocchio.Model`` to validate.
        package_dirs: folders holding the packages of ``package://`` mesh URIs, as
            Pinocchio's ``package_dirs``; when given, every mesh must resolve to a file
            (relative URIs start from the URDF's folder). Meshes are not needed for the
            dynamics, so None (the default) does not look for them.
        lock_joints: joint names to fix at their neutral position, or {name: position}; the
            reduced model keeps every frame. The Panda without its fingers (nv = 7):
            ``load_model("panda", lock_joints=PANDA_FINGER_JOINTS)``.
        strict: raise a ``ModelError`` instead of an ``NdoWarning`` for a zero principal
            moment or a violated triangle inequality.
        balance_inertia: repair those links (bodies, for a built model) by replacing their
            principal moments with their mean, as MuJoCo's ``balanceinertia``: mass, centre
            of mass and trace unchanged; a ``pinocchio.Model`` is copied, not modified.

    Returns:
        A ``pinocchio.Model`` (fixed base for URDF files; example-robot-data's choice of base
        for its robots). A ``pinocchio.Model`` source is returned as it is unless it is
        balanced or reduced.

    Raises:
        ModelNotFoundError: ``source`` looks like a path that does not exist.
        UrdfError: the URDF is too large, malformed, not a tree, has a number urdfdom cannot
            read, or is physically invalid (the message names the file and the element).
        ModelError: impossible inertias, M(q) not positive definite, joint limits with
            lower > upper, more than ``MAX_DOF`` degrees of freedom, a bad ``lock_joints``,
            or an example-robot-data robot that cannot be loaded here.
        UnknownRobotError: ``source`` is not a known name, even ignoring case (the message
            gives the close ones).

    Warns:
        NdoWarning: a link with a zero principal moment or violating the triangle inequality.
    """
    options = {
        "package_dirs": package_dirs,
        "lock_joints": lock_joints,
        "strict": bool(strict),
        "balance_inertia": bool(balance_inertia),
    }
    if isinstance(source, pin.Model):
        return _checked_model(source, source.name or "model", options)
    if not isinstance(source, str | os.PathLike):
        raise ModelError(
            "expected a URDF path, a robot name or a pinocchio.Model, got"
            f" {type(source).__name__} {source!r:.80}"
        )
    text = os.fspath(source)
    if isinstance(source, os.PathLike) or text.endswith((".urdf", ".xml")) or os.sep in text:
        return _load_urdf(Path(source), **options)
    text = robot_name(text)
    if text in BUNDLED_MODELS:
        return _load_urdf(bundled_urdf_path(text), **options)
    if text in REDUCED_MODELS:
        robot, locked = REDUCED_MODELS[text]
        extra = options["lock_joints"]
        # The caller's joints read by lock_joints' own parser, added to the name's joints.
        options["lock_joints"] = {
            **dict.fromkeys(locked),
            **({} if extra is None else lock_positions(extra)),
        }
        return _example_robot(robot, options)
    return _example_robot(text, options)
