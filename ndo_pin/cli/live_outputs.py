"""The end of a ``live`` run: its record written into ``--out``, and what it found printed.

The run's files are written into a staging folder first and moved into ``--out`` together
(``ndo_pin.cli.staging``), so an interrupted write leaves no half of a run folder.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ndo_pin.cli.args import fail
from ndo_pin.cli.staging import publish
from ndo_pin.residual.localized import where_text

__all__ = ["OUTPUTS", "finish"]

OUTPUTS = ("contacts.csv", "estimate.csv", "estimate.parquet", "estimate.png", "log.parquet",
           "replay.html", "robot.urdf")  # fmt: skip
"""The command's own names in ``--out``: one of them this run does not write is removed."""


def finish(args, out, staging, model, estimator, interrupted, pushes=()) -> int:
    """Write the run folder, print the contacts; returns the exit code (130: interrupted)."""
    if estimator.count < 2:
        fail("the robot sent fewer than two samples: nothing to write")
    result = estimator.finish()  # closes an event still open at the last sample
    contacts = result.contacts
    truth = [(p.start, p.start + p.duration) for p in pushes]
    written = _write(args, staging, out, model, result, contacts, truth)
    log = result.log
    state = "interrupted" if interrupted else "done"
    print(f"{state}: {len(log)} samples over {log.duration:.3f} s, {len(contacts)} contacts")
    if result.missed:  # franky drops the callbacks a starved Python thread cannot take
        print(f"warning: {result.missed} of the robot's 1 ms cycles never reached the estimator (a"
              " loaded machine); a contact among them may be missed", file=sys.stderr,
              flush=True)  # fmt: skip
    for c in contacts:
        print(f"  {c.start:9.3f} – {c.end:9.3f} s  {c.joint_name:<8}  peak"
              f" {c.peak[c.joint]:+7.2f} N·m")  # fmt: skip
        if c.localization is not None:
            print(f"    {where_text(c)}")
    print(f"wrote {', '.join(written)} to {out}")
    return 130 if interrupted else 0


def _write(args, staging: Path, out: Path, model, result, contacts, truth) -> list[str]:
    from ndo_pin.estimation.figure import estimate_figure
    from ndo_pin.residual.contacts_csv import write_contacts_csv

    log, estimate = result.log, result.estimate
    log.write_parquet(staging / "log.parquet")  # first: the record itself
    estimate.write_parquet(staging / "estimate.parquet")
    estimate.write_csv(staging / "estimate.csv")
    write_contacts_csv(staging / "contacts.csv", contacts)
    figure = estimate_figure(estimate, log, contacts=contacts, truth=truth or None)
    figure.savefig(staging / "estimate.png", dpi=110)
    if not args.no_page:
        from ndo_pin.viz.log_page import log_page

        log_page(model, log, estimate.f_hat, staging / "replay.html", contacts=contacts)
    return publish(staging, out, OUTPUTS)
