"""Make the README's viewer screenshot: docs/images/viewer_friction_payload.png.

Runs case 2 of the paper (friction + unknown 2 kg payload, 10 s), writes its page with the
same writer ``python -m ndo_pin reproduce`` uses, and renders it in headless Chromium at
t = 6 s with the legend visible. Needs Chromium (Debian: ``apt-get install chromium``).

    python tools/make_screenshot.py [--out docs/images/viewer_friction_payload.png] [--time 6]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import ndo_pin.sim as sim
from ndo_pin.reproduction import run_case
from ndo_pin.reproduction.pages import write_case_pages
from ndo_pin.viz.browser import screenshot

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=ROOT / "docs" / "images" / "viewer_friction_payload.png")
    parser.add_argument("--time", type=float, default=6.0, help="animation time [s]")
    args = parser.parse_args()
    case = run_case(sim.FRICTION_PAYLOAD)
    with tempfile.TemporaryDirectory(prefix="ndo-shot-") as folder:
        (page,) = write_case_pages({case.scenario.name: case}, [], folder)
        png = screenshot(page, args.out, time=args.time, size=(1000, 620))
    print(f"wrote {png} ({png.stat().st_size / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
