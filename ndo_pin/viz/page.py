"""A self-contained HTML page: meshcat's viewer script, the recorded scene, a legend, a clock.

The page needs no server and no network: the viewer's JavaScript (shipped inside the meshcat
Python package) and every command are inlined. Unlike ``Visualizer.static_html()``, which
replays commands through asynchronous ``fetch`` calls, the commands are decoded and applied
synchronously, so the scene and its animation exist before the first frame is drawn.

URL fragment: ``page.html#t=1.5`` opens the animation paused at t = 1.5 s after its start
(``#t=...&play`` keeps it playing); ``&nolegend`` hides the legend panel and ``&nogui`` meshcat's
control panel (for screenshots). The legend panel holds a time slider and a play button.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import NamedTuple

import meshcat

__all__ = ["LegendEntry", "page_html"]

_VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"


class LegendEntry(NamedTuple):
    """One labelled colour of the legend.

    Attributes:
        label: the text shown, e.g. "with NDO".
        color: "#rrggbb".
        kind: "path", "robot", "arrow" or "marker" (the swatch's shape), or "note": a line
            of text without a swatch (the arrows' scale).
    """

    label: str
    color: str
    kind: str


# The legend is a column beside the 3D pane, not over it, so it never hides the arm.
_STYLE = """
body { margin: 0; overflow: hidden; font-family: system-ui, sans-serif; display: flex;
  height: 100vh; }
#meshcat-pane { flex: 1 1 auto; min-width: 0; height: 100vh; overflow: hidden;
  position: relative; background: linear-gradient(NDO_TOP, NDO_BOTTOM); }
#ndo-legend { flex: 0 0 auto; width: 230px; box-sizing: border-box; overflow-y: auto;
  background: #f6f7f9; border-right: 1px solid #d5d9df; padding: 12px 14px;
  font-size: 14px; line-height: 1.6; }
#ndo-legend .title { font-weight: 600; margin-bottom: 6px; line-height: 1.3; }
.ndo-swatch { display: inline-block; width: 30px; height: 7px; margin-right: 8px;
  vertical-align: middle; border-radius: 3px; }
.ndo-swatch.robot { height: 14px; width: 14px; margin: 0 24px 0 0; border-radius: 2px; }
.ndo-swatch.arrow { height: 3px; }
#ndo-legend .note { font-size: 12px; color: #555; line-height: 1.3; margin-top: 4px; }
#ndo-clock { margin-top: 8px; display: flex; flex-wrap: wrap; align-items: center; gap: 6px; }
#ndo-clock input { width: 120px; }
"""

_SCRIPT = """
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {
  for (const b64 of NDO_SCENE) {
    const raw = atob(b64);
    const bytes = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }
  if (NDO_CAMERA) {
    // meshcat turns its scene root by -90 deg about x (z up) and the camera's parent back,
    // so the camera and the orbit target live in three.js coordinates: (x, y, z) -> (x, z, -y).
    const [px, py, pz] = NDO_CAMERA.position;
    const [tx, ty, tz] = NDO_CAMERA.target;
    viewer.camera.position.set(px, pz, -py);
    viewer.controls.target.set(tx, tz, -ty);
    viewer.controls.update();
    viewer.set_dirty();
  }
  const flags = location.hash.slice(1).split("&");
  if (flags.includes("nogui")) viewer.gui.domElement.style.display = "none";
  const panel = document.getElementById("ndo-legend");
  if (flags.includes("nolegend") && panel) {
    panel.style.display = "none";
    viewer.set_3d_pane_size();  // the pane just got wider
  }
  const anim = viewer.animator;
  const clock = document.getElementById("ndo-clock");
  if (!clock) return;
  const slider = document.getElementById("ndo-slider");
  const label = document.getElementById("ndo-time");
  const button = document.getElementById("ndo-play");
  slider.max = anim.duration;
  function seek(t) { anim.pause(); anim.seek(t); anim.display_progress(t); slider.value = t; }
  slider.addEventListener("input", () => seek(parseFloat(slider.value)));
  button.addEventListener("click", () => { if (anim.playing) anim.pause(); else anim.play(); });
  function tick() {
    label.textContent = "t = " + (NDO_T0 + anim.time).toFixed(2) + " s";
    button.textContent = anim.playing ? "pause" : "play";
    if (anim.playing) slider.value = anim.time;
    requestAnimationFrame(tick);
  }
  const asked = /(?:^|[#&?])t=([0-9.eE+-]+)/.exec(location.hash + "&" + location.search);
  if (asked) {
    seek(Math.max(0, Math.min(anim.duration, parseFloat(asked[1]))));
    if (flags.includes("play")) anim.play();
  }
  tick();
})();
"""


def _legend_html(title: str, legend: list[LegendEntry], animated: bool) -> str:
    rows = [f'<div class="title">{html.escape(title)}</div>']
    for entry in legend:
        if entry.kind == "note":
            rows.append(f'<div class="note">{html.escape(entry.label)}</div>')
            continue
        rows.append(
            f'<div><span class="ndo-swatch {entry.kind}" style="background:{entry.color}">'
            f"</span>{html.escape(entry.label)}</div>"
        )
    if animated:
        rows.append(
            '<div id="ndo-clock"><button id="ndo-play" type="button">pause</button>'
            '<input id="ndo-slider" type="range" min="0" max="1" step="0.001" value="0">'
            '<span id="ndo-time"></span></div>'
        )
    return '<div id="ndo-legend">' + "".join(rows) + "</div>"


def page_html(
    commands: list[bytes],
    *,
    title: str,
    legend: list[LegendEntry],
    camera: tuple[list[float], list[float]] | None,
    t0: float = 0.0,
    animated: bool = False,
    background: tuple[str, str] = ("#ffffff", "#cfd5de"),
) -> str:
    """Assemble the page.

    Args:
        commands: packed meshcat commands, in replay order.
        title: page title and legend heading.
        legend: labelled colours, in display order.
        camera: (position, target) in world coordinates [m], or None for meshcat's default.
        t0: simulation time of the animation's first frame [s] (for the clock's label).
        animated: whether the scene holds an animation (adds the clock and slider).
        background: (top, bottom) "#rrggbb" colours of the page behind the transparent canvas.

    Returns:
        The HTML document as a string (UTF-8 when written).
    """
    scene = json.dumps([base64.b64encode(c).decode("ascii") for c in commands])
    camera_js = "null"
    if camera is not None:
        camera_js = json.dumps({"position": list(camera[0]), "target": list(camera[1])})
    style = _STYLE.replace("NDO_TOP", background[0]).replace("NDO_BOTTOM", background[1])
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{style}</style></head><body>"
        f'{_legend_html(title, legend, animated)}<div id="meshcat-pane"></div>'
        f"<script>{_VIEWER_JS.read_text(encoding='utf-8')}</script>"
        f"<script>const NDO_SCENE = {scene};\nconst NDO_CAMERA = {camera_js};\n"
        f"const NDO_T0 = {float(t0)!r};\n{_SCRIPT}</script></body></html>\n"
    )
