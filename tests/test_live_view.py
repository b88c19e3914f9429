"""The live page of a running loop: the shared slot, the viewer process, the page in a browser.

The slot is tested in-process (no allocation in ``publish``, no torn read under a writer in
another thread). The viewer tests start one ``LiveView`` on franky-sim's FR3 URDF (a stick
figure: it has no visuals) and feed it from a fake 1 kHz loop; they wait on real time (about
3 s of publishing, plus the viewer's start: ~3 s idle, up to ~25 s on a loaded machine).
"""

from __future__ import annotations

import itertools
import signal
import subprocess
import sys
import threading
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from _procs import children as _children
from _procs import gone as _gone

from ndo_pin.errors import InvalidInputError
from ndo_pin.live.slot import SharedSlot
from ndo_pin.live.view import LiveView, Watched, end_frame
from ndo_pin.viz.browser import find_chromium, screenshot

franky_sim = pytest.importorskip("franky_sim", reason="franky-sim (the FR3 URDF) is not installed")
FR3 = Path(franky_sim.__file__).parent / "assets" / "fr3_clean.urdf"
Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # franky-sim's start pose [rad]


def _traced_peak(function, calls: int = 10_000) -> int:
    """Bytes allocated at the peak of ``calls`` calls, above what was allocated before."""
    for _ in range(100):
        function()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        for _ in itertools.repeat(None, calls):  # a range would allocate its ints
            function()
        return tracemalloc.get_traced_memory()[1] - before
    finally:
        tracemalloc.stop()


def test_publish_allocates_nothing():
    slot = SharedSlot(7, 7)
    try:
        q, f_hat = np.linspace(-1.0, 1.0, 7), np.arange(7.0)

        def publish():
            slot.publish(0.25, q, f_hat)

        def nothing():
            pass

        # tracemalloc's own bookkeeping costs the same in both; one small array would add
        # ≥ 100 B, a Python int 28 B.
        assert _traced_peak(publish) == _traced_peak(nothing)
        sample = slot.read()
        assert sample.seq == 10_100 and sample.t == 0.25
        np.testing.assert_array_equal(sample.q, q)
        np.testing.assert_array_equal(sample.f_hat, f_hat)
    finally:
        slot.close()
    assert not slot.path.exists()


def test_a_reader_never_sees_a_torn_sample():
    slot = SharedSlot(7, 7)
    reader = SharedSlot(7, 7, slot.path)
    stop = threading.Event()

    def write():
        q, f_hat = np.zeros(7), np.zeros(7)
        for k in itertools.count(1):
            if stop.is_set():
                return
            q[:], f_hat[:] = k, -k
            slot.publish(float(k), q, f_hat)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)  # switch threads often: inside publish() too, as in copies
    writer = threading.Thread(target=write)
    writer.start()
    try:
        seen = []
        deadline = time.monotonic() + 5.0
        while len({s.seq for s in seen}) < 100 and time.monotonic() < deadline:
            sample = reader.read()
            if sample is not None:
                seen.append(sample)
    finally:
        stop.set()
        writer.join()
        sys.setswitchinterval(interval)
        reader.close()
        slot.close()
    assert len({s.seq for s in seen}) >= 50
    for sample in seen:  # every field from the same publish
        np.testing.assert_array_equal(sample.q, np.full(7, sample.t))
        np.testing.assert_array_equal(sample.f_hat, np.full(7, -sample.t))
    assert [s.seq for s in seen] == sorted(s.seq for s in seen)


def test_bad_input_is_named():
    with pytest.raises(InvalidInputError, match="expected nq as an integer >= 1, got 0"):
        SharedSlot(0, 7)
    slot = SharedSlot(7, 7)
    try:
        with pytest.raises(InvalidInputError, match=r"expected q \(7,\) and f_hat \(7,\)"):
            slot.publish(0.0, np.zeros(6), np.zeros(7))
        with pytest.raises(InvalidInputError, match="slot file of 152 bytes for nq = 6, nv = 7"):
            SharedSlot(6, 7, slot.path)
    finally:
        slot.close()
    with pytest.raises(InvalidInputError, match="expected rate in"):
        LiveView(str(FR3), rate=500.0)
    with pytest.raises(InvalidInputError, match="expected a frame of 'fr3', got 'hand'"):
        LiveView(str(FR3), frame="hand")


def test_a_watched_estimator_publishes_each_step_and_is_the_estimator_otherwise():
    import ndo_pin
    from ndo_pin.live import LiveEstimator

    model = ndo_pin.load_model("arm3r")
    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 20.0), capacity=100)
    slot = SharedSlot(3, 3)
    try:
        watched = Watched(estimator, slot.publish)
        q, dq, tau = np.array([0.1, 0.5, -1.0]), np.zeros(3), np.array([1.0, 30.0, 5.0])
        with watched.running():
            for k in range(5):
                f_hat = watched.step(0.001 * k, q, dq, tau)
        sample = slot.read()
        assert (sample.seq, sample.t) == (5, 0.004)
        np.testing.assert_array_equal(sample.q, q)
        np.testing.assert_array_equal(sample.f_hat, f_hat)
        assert len(watched.finish().log) == 5  # finish() is the estimator's
    finally:
        slot.close()


def test_the_default_frame_is_the_flange():
    from ndo_pin import load_model

    assert end_frame(load_model(FR3)) == "link8"
    assert end_frame(load_model("arm3r")) == "tip"


@pytest.fixture(scope="module")
def view():
    with LiveView(str(FR3)) as live:
        # A fake 1 kHz loop for ~3 s: the arm waves, f̂ is Jᵀ F of 20 N along −y at the flange.
        import pinocchio as pin

        from ndo_pin import load_model

        model = load_model(FR3)
        frame = model.getFrameId(live.frame)
        J = pin.computeFrameJacobian(model, model.createData(), Q0, frame,
                                     pin.LOCAL_WORLD_ALIGNED)[:3]  # fmt: skip
        start, q, f_hat = time.monotonic(), Q0.copy(), J.T @ np.array([0.0, -20.0, 0.0])
        while (now := time.monotonic()) - start < 3.0:
            q[0] = 0.4 * np.sin(2.0 * np.pi * 0.5 * (now - start))
            live.publish(now - start, q, f_hat)
            time.sleep(0.001)
        yield live


def test_the_viewer_draws_at_20_hz_or_more(view):
    frames = view.frames()
    # Measured: 29.7 Hz (the viewer's 30 Hz grid) with a load of 14 on the 2 cores of the
    # development machine; 17 Hz there before a pose went out as one batch of commands.
    # The window is the whole ~3 s run, ≥ 50 frames.
    assert frames.frames >= 50
    assert frames.rate_hz >= 20.0
    assert frames.drawn_seq <= view._slot.published
    assert view.running


def _arm_pixels(image: np.ndarray) -> int:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(((b > r + 60) & (b > g + 30)).sum())  # the FR3's meshes, all blue (#3366cc)


def _loaded_shot(view, png) -> np.ndarray:
    """A screenshot of the live page once it shows the posed arm: the FR3's meshes (3 MB)
    reach a new page through the server, which a busy machine can make outlast the shot's
    budget (the page then shows the arm unposed, from meshcat's default camera, ~400 px)."""
    from PIL import Image

    for budget in (10_000, 15_000, 20_000, 30_000, 30_000):  # [ms] each, virtual time
        shot = screenshot(view.url, png, size=(800, 600), budget_ms=budget, timeout=120)
        image = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
        if _arm_pixels(image) > 2000:  # all the meshes in (6925 px measured)
            break
    return image


@pytest.mark.skipif(
    find_chromium() is None,
    reason="no Chromium on PATH (chromium, chromium-browser, google-chrome) or $NDO_CHROMIUM;"
    " Debian: apt-get install chromium (.ci/run does)",
)
def test_the_page_shows_the_arm_and_the_force_arrow(view, tmp_path):
    for _ in range(3):  # a busy machine: the arrow's frame may not be in the first shot
        image = _loaded_shot(view, tmp_path / "live.png")
        r, g, b = image[..., 0], image[..., 1], image[..., 2]
        arrow = int(((r > 180) & (g < 80) & (b > 80) & (b < 190)).sum())  # magenta (#e6007e)
        if arrow > 200:
            break
    arm = _arm_pixels(image)
    # Measured: 6925 arm px, 785 arrow px (with f̂ = 0 the arrow is a point: 0 px).
    assert arm > 1500, arm  # 1838-6925 seen (a busy machine: some meshes not yet in)
    assert arrow > 200, arrow


@pytest.mark.skipif(find_chromium() is None, reason="no Chromium on PATH or $NDO_CHROMIUM")
def test_a_localized_contact_is_drawn_at_its_point_while_it_lasts(view, tmp_path):
    from types import SimpleNamespace

    zeros = np.zeros(7)
    pushed = SimpleNamespace(link="fr3_link5", point=np.array([0.4, 0.0, 0.6]),
                             force=np.array([0.0, 0.0, -20.0]))  # fmt: skip
    tracker = SimpleNamespace(current=pushed)  # a LocalizingDetector's estimate
    watched = view.watch(SimpleNamespace(step=lambda *_: zeros, detector=tracker))
    orange = []
    for k, current in enumerate((pushed, None)):
        tracker.current = current
        for attempt in range(3):  # a busy machine: the viewer's frame may not be in yet
            start = time.monotonic()
            while (now := time.monotonic()) - start < 1.0:  # real time: the viewer's frames
                watched.step(100.0 + 10 * k + attempt + now - start, Q0, zeros, zeros)
                time.sleep(0.001)
            image = _loaded_shot(view, tmp_path / f"contact{k}.png")
            near = np.linalg.norm(image - np.array([255.0, 127.0, 14.0]), axis=2) < 40.0
            count = int(near.sum())  # the contact arrow's #ff7f0e
            if (count > 200) == (current is not None):
                break
        orange.append(count)
    assert orange[0] > 200 and orange[1] < 0.1 * orange[0], orange


def test_close_stops_the_viewer_and_its_server(view):
    viewer, servers = view.pid, _children(view.pid)
    assert len(servers) == 1  # the meshcat server
    slot = view._slot.path
    view.close()
    assert _gone(viewer) and _gone(servers[0])
    assert not view.running and not slot.exists()
    view.close()  # idempotent


_OWNER = """
import sys, threading
from ndo_pin.live.view import LiveView
view = LiveView(sys.argv[1])
print(view.pid, view._slot.path, flush=True)
threading.Event().wait(120)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_the_viewer_and_its_server_die_with_a_killed_owner():
    owner = subprocess.Popen(
        [sys.executable, "-c", _OWNER, str(FR3)], stdout=subprocess.PIPE, text=True
    )
    slot = None
    try:
        viewer, slot = owner.stdout.readline().split()
        viewer = int(viewer)
        servers = _children(viewer)
        assert len(servers) == 1  # the meshcat server
        owner.send_signal(signal.SIGKILL)  # no clean-up runs in the owner
        owner.wait()
        assert _gone(viewer) and _gone(servers[0])
    finally:
        if owner.poll() is None:
            owner.kill()
            owner.wait()
        if slot is not None:  # only the killed owner would have deleted it
            Path(slot).unlink(missing_ok=True)
