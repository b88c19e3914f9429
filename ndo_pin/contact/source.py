"""Which URDF a model came from, and where its mesh packages are.

A ``pinocchio.Model`` keeps no path, so ``contact_surfaces`` is told the URDF (``urdf=``) or
finds it from the name the model was loaded by: a URDF path, an example-robot-data name
(``"panda"``, ``"panda_arm"``, ``"ur5"``), or a model whose ``name`` is one of those robots or
``"fr3"`` (franky-sim's FR3, in its package's ``assets``).
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Sequence
from pathlib import Path

import pinocchio as pin

from ndo_pin.errors import ModelError, ModelNotFoundError

__all__ = ["franky_sim_fr3", "urdf_source"]

Source = tuple[Path, tuple[Path, ...]]


def franky_sim_fr3() -> Path | None:
    """franky-sim's ``assets/fr3.urdf`` (meshes beside it), or None if it is not installed."""
    spec = importlib.util.find_spec("franky_sim")
    if spec is None or spec.origin is None:
        return None
    path = Path(spec.origin).parent / "assets" / "fr3.urdf"
    return path if path.is_file() else None


def _example_robot(name: str) -> Source | None:
    from example_robot_data.robots_loader import ROBOTS, getModelPath

    from ndo_pin.models.loading import REDUCED_MODELS

    name = REDUCED_MODELS.get(name, (name,))[0]
    loader = ROBOTS.get(name)
    if loader is None or not loader.urdf_filename:
        return None
    subpath = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        folder = Path(getModelPath(subpath))
    except OSError:
        return None
    path = Path(os.path.normpath(folder / subpath))
    # URIs read package://example-robot-data/robots/...: the package's parent holds it
    return path, (folder.parent.parent, folder.parent)


def _by_name(name: str) -> Source | None:
    if name == "fr3":
        path = franky_sim_fr3()
        return None if path is None else (path, (path.parent,))
    try:
        return _example_robot(name)
    except ImportError:  # pragma: no cover - example-robot-data is a core dependency
        return None


def urdf_source(
    model: pin.Model | str | os.PathLike,
    urdf: str | os.PathLike | None = None,
    package_dirs: Sequence[str | os.PathLike] | None = None,
) -> Source:
    """The URDF file and package folders of a model.

    Args:
        model: a ``pinocchio.Model``, a robot name or a URDF path.
        urdf: the URDF file, overriding what the model says.
        package_dirs: folders holding the packages of ``package://`` URIs (added first).

    Returns:
        (URDF path, package folders).

    Raises:
        ModelNotFoundError: ``urdf`` (or the path given as model) does not exist.
        ModelError: a model whose URDF cannot be found from its name (say ``urdf=``).
    """
    extra = tuple(Path(d) for d in (package_dirs or ()))
    if urdf is not None:
        path = Path(urdf)
    elif isinstance(model, pin.Model):
        found = _by_name(model.name)
        if found is None:
            raise ModelError(
                f"expected urdf= for a model named {model.name!r}: its collision meshes come"
                " from a URDF, and the name is neither an example-robot-data robot nor 'fr3'"
            )
        return found[0], extra + found[1]
    else:
        text = os.fspath(model)
        if isinstance(model, os.PathLike) or text.endswith((".urdf", ".xml")) or os.sep in text:
            path = Path(text)
        else:
            found = _by_name(text)
            if found is None:
                raise ModelError(f"expected urdf= for {text!r}: its URDF could not be found")
            return found[0], extra + found[1]
    if not path.is_file():
        raise ModelNotFoundError(f"expected a URDF file, but {str(path)!r} does not exist")
    return path, (*extra, path.parent)
