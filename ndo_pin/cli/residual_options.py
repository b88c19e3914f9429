"""The ``estimate`` command's options that read the residual (not a command of its own).

``--identified FILE`` replaces the URDF's inertias, armature and (unless ``--friction`` is
given) friction by those of an ``identify`` JSON; ``--payload-frame FRAME`` prints the mass
and centre of mass of a load at FRAME (``estimate_payload``, from ``--payload-start`` on,
the estimate's lag ``--payload-delay``: by default, as the function's, 1/K of a momentum
observer; ``--payload-baseline LOG``, an unloaded run of the same trajectory, subtracted
after aligning it in time); ``--contacts`` prints the contact events (``detect_contacts``
with its defaults: tare and thresholds from the ``--quiet`` segment, default the
estimate's first second as in the API), writes them to contacts.csv
(``ndo_pin.residual.contacts_csv``, as ``live`` does) and draws them into contacts.png;
``--localize`` adds where on the arm each one was (``detect_contacts(localize=...)``: the
link, the point and the force, on the surfaces of the URDF's collision meshes,
``--package-dir`` resolving them).
"""

from __future__ import annotations

import argparse
import math

from ndo_pin.cli.args import fail, non_negative_float
from ndo_pin.residual.localized import where_text

__all__ = [
    "add_arguments",
    "apply_identified",
    "identified_gains",
    "interpret",
    "report",
    "write_figures",
]

from ndo_pin.residual.thresholds import QUIET  # [s]: the API's default quiet window


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --identified, --payload-frame, --payload-start, --payload-delay, --contacts and
    --quiet."""
    parser.add_argument(
        "--identified", metavar="FILE", help="an identify JSON: identified inertias and friction"
    )
    parser.add_argument("--payload-frame", metavar="FRAME", help="print the load's mass and COM")
    parser.add_argument(
        "--payload-start",
        type=non_negative_float,
        metavar="T",
        help="use the log from T [s] on for the payload (when it was picked up)",
    )
    parser.add_argument(
        "--payload-baseline",
        metavar="LOG",
        help="an unloaded run of the same trajectory: estimated alike, aligned in time and"
        " subtracted before the payload fit (removes what both runs share)",
    )
    parser.add_argument(
        "--payload-delay",
        type=non_negative_float,
        metavar="T",
        help="f_hat's lag behind f_dis [s], compensated (default: the estimate's own, 1/K for"
        " the momentum observer, 0 for the NDO)",
    )
    parser.add_argument(
        "--contacts", action="store_true",
        help="print the contact events, write contacts.csv, plot contacts.png",
    )  # fmt: skip
    parser.add_argument(
        "--localize", action="store_true",
        help="with --contacts: the link, point and force of each contact (contacts.csv)",
    )  # fmt: skip
    parser.add_argument(
        "--quiet",
        nargs=2,
        type=non_negative_float,
        metavar=("T0", "T1"),
        help=f"contact-free segment for the thresholds [s] (default 0 {QUIET:g})",
    )


def apply_identified(args: argparse.Namespace, model, friction):
    """(model, friction) with ``--identified`` applied."""
    if args.identified is None:
        return model, friction
    from ndo_pin.identification import Identification

    found = Identification.load(args.identified, model)
    return found.model, friction if friction is not None else found.friction


def identified_gains(args: argparse.Namespace, model):
    """The drive gains an ``--identified`` file holds, or None (``model``: the nominal)."""
    if args.identified is None:
        return None
    from ndo_pin.identification import Identification

    return Identification.load(args.identified, model).drive_gains


def interpret(args: argparse.Namespace, model, log, estimate, baseline=None) -> dict:
    """Payload and contacts from the estimate (before anything is written: errors stop);
    ``baseline``: (unloaded log, its estimate) for the payload."""
    from ndo_pin.residual import contact_thresholds, detect_contacts, estimate_payload

    found = {}
    if args.payload_frame is not None:
        if not model.existFrame(args.payload_frame):
            fail(f"--payload-frame: the robot has no frame {args.payload_frame!r}")
        found["payload"] = estimate_payload(
            model,
            log,
            estimate,
            args.payload_frame,
            start=args.payload_start,
            delay=args.payload_delay,
            baseline=baseline,
        )
    if args.localize and not args.contacts:
        fail("--localize: needs --contacts (it localizes the contact events)")
    if args.contacts:
        quiet = tuple(args.quiet) if args.quiet is not None else QUIET
        thresholds = contact_thresholds(estimate, quiet)
        where = {}
        if args.localize:
            where = {"model": model, "log": log, "localize": _surfaces(args, model)}
        found["contacts"] = (detect_contacts(estimate, quiet=quiet, **where), thresholds)
    return found


def _surfaces(args: argparse.Namespace, model):
    """The candidate points of --robot's collision geometry (its URDF's, if a path)."""
    import os

    from ndo_pin.contact import contact_surfaces
    from ndo_pin.models.loading import BUNDLED_MODELS, bundled_urdf_path

    if os.path.exists(args.robot):
        return contact_surfaces(model, urdf=args.robot, package_dirs=args.package_dir)
    if args.robot in BUNDLED_MODELS:
        return contact_surfaces(model, urdf=bundled_urdf_path(args.robot))
    return contact_surfaces(args.robot)


def write_figures(found: dict, estimate, folder) -> list[str]:
    """Write contacts.csv and draw contacts.png into ``folder`` if contacts were asked for;
    the files written."""
    if "contacts" not in found:
        return []
    from ndo_pin.residual.contacts_csv import write_contacts_csv
    from ndo_pin.residual.figure import contacts_figure

    events, thresholds = found["contacts"]
    write_contacts_csv(folder / "contacts.csv", events)
    contacts_figure(estimate, events, thresholds).savefig(folder / "contacts.png", dpi=110)
    return ["contacts.csv", "contacts.png"]


def report(found: dict) -> None:
    """Print what ``interpret`` found."""
    if "payload" in found:
        p = found["payload"]
        com = ", ".join(f"{100 * c:.2f}" for c in p.com)
        if math.isfinite(p.mass_std):
            print(f"payload at {p.frame}: mass {p.mass:.3f} ± {p.mass_std:.3f} kg, COM ({com}) cm")
        else:
            print(
                f"payload at {p.frame}: the mass is not identifiable from this log (its torques"
                " do not separate it from the COM)"
            )
        if p.unexcited:
            print(f"  not excited by the poses: {', '.join(p.unexcited)}")
    if "contacts" in found:
        events, thresholds = found["contacts"]
        print(
            f"{len(events)} contact event(s), thresholds [N·m]: "
            + " ".join(f"{x:.2f}" for x in thresholds)
        )
        for e in events:
            print(
                f"  {e.start:9.3f} – {e.end:9.3f} s: on the link of {e.joint_name} or beyond,"
                f" peak {abs(e.peak[e.joint]):.2f} N·m there"
            )
            if e.localization is not None:
                print(f"    {where_text(e)}")
