"""The 3D view: the scene follows the steps it is given, and a real headless Chromium shows the
arm during a 2-episode deploy with the status advancing (slow: a browser and a software GL)."""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest

from anthro_stack.types import Status
from anthro_stack.view.recording import ViewStep
from anthro_stack.view.server import ArmView, scene_spec, status_text
from tests.robots import HOME_ARM


def _step(i: int, q: np.ndarray) -> ViewStep:
    return ViewStep(
        episode=0, seed=3, step=i, measured=q, commanded=q, joint_target=q,
        hand_target=np.array([0.3, 0.0, 0.1]), cube=np.array([0.3, 0, 0.025, 0, 0, 0, 1.0]),
        goal=np.array([0.4, 0.0, 0.025]), status=Status.OK, clip_limit=0.5, success=False,
    )  # fmt: skip


def test_the_scene_draws_the_arm_at_each_step_and_the_timeline_moves_through_them():
    view = ArmView(scene_spec("push", "test", "anthro_arm"), port=0, live=True)
    try:
        home = np.array([*HOME_ARM, 0.04])
        bent = home + np.array([0.4, -0.2, 0.3, -0.5, 0.2, 0.3, 0.1, -0.02])
        for i, q in enumerate((home, bent)):
            view.add(_step(i, q))
        view.refresh()  # live and playing: the newest step
        want = view.visuals.poses(bent)
        for handle, (p, wxyz) in zip(view.arm, want, strict=True):
            np.testing.assert_allclose(handle.position, p, atol=1e-6)
            np.testing.assert_allclose(np.abs(np.dot(handle.wxyz, wxyz)), 1.0, atol=1e-6)
        assert "step **1**" in view.status.content
        view.playing, view.cursor = False, 0  # paused, stepped back
        view.refresh()
        np.testing.assert_allclose(view.arm[-1].position, view.visuals.poses(home)[-1][0])
        assert "step **0**" in view.status.content
        view.add(_step(2, home))  # paused: a new step does not move the view
        view.refresh()
        assert view.cursor == 0
    finally:
        view.server.stop()


def test_the_status_panel_says_episode_step_status_limit_success_and_fault():
    step = ViewStep(**{**_step(12, np.zeros(8)).__dict__, "fault": "joint 3 feedback NaN"})
    text = status_text(step, 12.0)
    assert "episode **0** (seed 3) · step **12** (t = 1.08 s)" in text
    assert "status **OK** · clip limit 500 mm" in text and "`joint 3 feedback NaN`" in text


@pytest.fixture(scope="module")
def chromium() -> str:
    """Debian's chromium, installed with apt-get when missing (skipped where it cannot be)."""
    path = shutil.which("chromium")
    if path is None and shutil.which("apt-get") and os.geteuid() == 0:
        env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
        subprocess.run(["apt-get", "update", "-q"], env=env, capture_output=True, timeout=600)
        subprocess.run(
            ["apt-get", "install", "-y", "-q", "chromium"], env=env, capture_output=True,
            timeout=1200,
        )  # fmt: skip
        path = shutil.which("chromium")
    if path is None:
        pytest.skip("no chromium, and apt-get could not install it here (needs root and Debian)")
    pytest.importorskip("playwright.sync_api", reason="playwright drives the browser (dev extra)")
    return path


STATUS = re.compile(r"episode (\d+) \(seed \d+\) · step (\d+)")


@pytest.mark.slow
def test_a_headless_browser_sees_the_arm_and_the_status_advance_during_a_deploy(chromium):
    from playwright.sync_api import sync_playwright

    from anthro_stack import deploy
    from anthro_stack.view.live import LiveView

    live = LiveView(scene_spec("push", "page test", "anthro_arm"), port=0)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=chromium,
                args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
            )
            page = browser.new_page(viewport={"width": 900, "height": 700})
            page.goto(live.url)
            page.wait_for_selector("canvas", timeout=60_000)
            capture = deploy.Capture(progress=False, sinks=(live,))
            agent = _Paced(deploy.make_policy("push", "expert"), 0.025)
            run = threading.Thread(
                target=deploy.run, args=("push", "expert", 2, 4_000_000, capture),
                kwargs={"agent": agent},
            )  # fmt: skip
            run.start()
            seen: list[tuple[int, int]] = []
            deadline = time.monotonic() + 120
            while (not seen or seen[-1] != (1, 149)) and time.monotonic() < deadline:
                m = STATUS.search(page.inner_text("body"))
                if m and (not seen or seen[-1] != (int(m[1]), int(m[2]))):
                    seen.append((int(m[1]), int(m[2])))
                time.sleep(0.1)
            run.join()
            assert seen[-1] == (1, 149), seen  # the last step of the second episode
            assert len(seen) >= 4 and seen == sorted(seen), seen  # it advanced, in order
            time.sleep(1.0)
            on = _pixels(page.screenshot())
            page.get_by_label("arm (measured)").click()
            page.get_by_label("ghost (commanded)").click()
            time.sleep(1.0)
            off = _pixels(page.screenshot())
            browser.close()
    finally:
        live.close()
    # the arm's pixels: what changes in the 3D canvas (left of the panel) when it is hidden
    changed = np.abs(on[:, :540] - off[:, :540]).sum(-1) > 30
    assert changed.sum() > 3000, changed.sum()
    assert live.dropped == 0 and live.sent == 300


class _Paced:
    """A policy that takes ``delay`` [s] per action (a run about as fast as a page follows)."""

    def __init__(self, agent: object, delay: float) -> None:
        self.agent, self.delay = agent, delay

    def __getattr__(self, name: str) -> object:
        return getattr(self.agent, name)

    def act_obs(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        time.sleep(self.delay)
        return self.agent.act_obs(obs)  # type: ignore[attr-defined]


def _pixels(png: bytes) -> np.ndarray:
    import imageio.v2 as imageio

    return imageio.imread(png).astype(np.int64)[..., :3]


def test_a_replay_plays_in_real_time_and_ends_on_the_last_step():
    from anthro_stack.view.recording import Recorder
    from anthro_stack.view.server import serve_recording

    home = np.array([*HOME_ARM, 0.04])
    rec = Recorder("unused.npz", {"control_hz": 240.0})
    for i in range(4):
        q = home + 0.05 * i
        step = dataclasses.replace(_step(i, q), ticks=np.linspace(q - 0.05, q, 20))
        rec.publish(step)
    recording = rec.recording()
    stop = threading.Event()
    views: list[ArmView] = []
    original = ArmView.__init__

    def keep(self: ArmView, *a: object, **k: object) -> None:
        original(self, *a, **k)  # type: ignore[arg-type]
        views.append(self)

    t0 = time.monotonic()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ArmView, "__init__", keep)
        run = threading.Thread(
            target=serve_recording, args=(recording, scene_spec("push", "t", "anthro_arm"), 0, stop)
        )
        run.start()
        while not (views and views[0].shown >= 0) and time.monotonic() - t0 < 60:
            time.sleep(0.001)  # the view is up and has drawn the first step
        t1 = time.monotonic()
        while views[0].shown != 3 and time.monotonic() - t0 < 60:
            time.sleep(0.001)
        elapsed = time.monotonic() - t1
        stop.set()
        run.join(timeout=10)
    assert views[0].shown == 3  # drawn at the last step
    assert elapsed >= 3 * 20 / 240  # three steps of 20 ticks at 240 Hz: not faster than real
    want = views[0].visuals.poses(home + 0.15)[-1][0]
    np.testing.assert_allclose(views[0].ghost[-1].position, want, atol=1e-9)
