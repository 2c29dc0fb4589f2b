"""`pictoon serve` in real headless Chromium (Debian's, over CDP): the page looks like
`pictoon render --png`, its background can be truly transparent, its mouth follows a real
`lipsyncd --wav`, it reconnects by itself, twenty pages get every frame, keys switch
expressions, and the token rule holds for the browser too."""

from __future__ import annotations

import re
import subprocess
import time

import numpy as np
import pytest
from scipy.ndimage import binary_erosion
from skimage.io import imread, imsave

from cdp import Browser
from pictoon.protocol import look
from serve_fixtures import BIN, SAMPLE, Daemon, Server, endpoint, free_port, wait_until

pytestmark = pytest.mark.slow
MOUTH_256 = (85, 135, 86, 40)  # x, y, w, h of the sample's mouth at 256 px
DRAWN = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


@pytest.fixture(scope="module")
def browser():
    with Browser() as b:
        yield b


@pytest.fixture(scope="module")
def speech(shared, tmp_path_factory):
    """A GRID sentence (real speech, about 3 s, 16 kHz mono) and one second of silence."""
    out = tmp_path_factory.mktemp("speech") / "speech.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-i", str(shared / "data/grid/sbia1a.mpg"),
                    "-af", "apad=pad_dur=1", "-ac", "1", "-ar", "16000", str(out)], check=True)
    return out


def opened(browser, url: str, size: int, transparent: bool = False):
    page = browser.page(url, size, size, transparent)
    page.wait_for("window.pictoon && pictoon.scenes > 0", 30)
    page.evaluate(DRAWN)
    return page


def test_page_matches_render_png_is_transparent_and_needs_its_token(browser, tmp_path):
    # They differ on stroke edges only (the still is drawn 2x and box-filtered over 4x MSAA,
    # the browser's coverage is exact): 99.3 % of pixels agree within 8/255 at 512 px, 99.0 % at
    # 384, 98.5 % at 256 (docs/obs.md).
    size = 512
    ref_png = tmp_path / "render.png"
    subprocess.run([str(BIN / "pictoon"), "render", str(SAMPLE), "--png", str(ref_png), "--size",
                    str(size), "--theme", "colour"], check=True, capture_output=True, timeout=60)
    ref = imread(ref_png)[..., :3].astype(int)
    with Server("--token", "t0ken", "--still") as server:  # compared with a still PNG
        page = opened(browser, server.page(theme="colour", size=str(size)), size)
        shot = page.screenshot()
        clear = opened(browser, server.page(theme="colour", size=str(size), bg="transparent"),
                       size, transparent=True)
        overlay = clear.screenshot()
        # the token rule, for the browser too: the page and its socket carry it, or get 401
        refused = browser.page(server.base + "?theme=colour", 200, 200)
        assert "token" in refused.wait_for("document.body && document.body.innerText", 20)
        assert refused.evaluate("window.pictoon === undefined")
        assert page.evaluate("pictoon.connected")
        for p in (page, clear, refused):
            p.close()
    imsave(tmp_path / "page.png", shot)
    imsave(tmp_path / "overlay.png", overlay)
    assert shot.shape == (size, size, 4)
    close = (np.abs(shot[..., :3].astype(int) - ref).max(axis=2) <= 8).mean()
    assert close >= 0.99, f"only {close:.4f} of pixels within 8/255 of render --png"
    # transparent: the paper is gone (alpha 0 well away from the drawing), the face is opaque
    paper = np.array([int(c * 255 + 0.5) for c in look.rgb(look.theme("colour").paper)])
    blank = binary_erosion((ref == paper).all(axis=2), iterations=2)
    assert blank.mean() > 0.3
    assert (overlay[..., 3][blank] == 0).all(), "the background is not transparent"
    inside = binary_erosion((np.abs(ref - paper).sum(axis=2) > 60), iterations=2)
    assert (overlay[..., 3][inside] == 255).mean() > 0.99
    # and laid over the paper it is the opaque page again
    alpha = overlay[..., 3:] / 255.0
    laid = overlay[..., :3] * alpha + paper * (1 - alpha)
    assert (np.abs(laid - shot[..., :3]).max(axis=2) <= 8).mean() > 0.999


def test_mouth_follows_lipsyncd_and_rests_after(browser, speech, tmp_path):
    with Server("--still") as server:  # the mouth alone, against the closed mouth
        page = opened(browser, server.page(size="256"), 256)
        closed = page.screenshot(MOUTH_256).astype(float)
        shots = []
        with Daemon(speech, server.connect, "--wait-subscriber") as daemon:
            while daemon.process.poll() is None and len(shots) < 200:
                shots.append(page.screenshot(MOUTH_256).astype(float))
                time.sleep(0.05)
            assert daemon.wait() == 0
        # held 0.3 s, eased shut over 0.4 s: wait for the closed mouth, then see that it stays
        wait_until(lambda: np.abs(page.screenshot(MOUTH_256) - closed).mean() < 0.05,
                   "the mouth did not rest shut after the speech", 10.0)
        rest = [page.screenshot(MOUTH_256).astype(float) for _ in range(3)]
        frames = page.evaluate("pictoon.frames")
    change = np.array([np.abs(s - closed).mean() for s in shots])
    imsave(tmp_path / "widest.png", shots[int(change.argmax())].astype(np.uint8))
    assert frames > 50
    assert change.max() > 8, f"the mouth hardly moved (at most {change.max():.2f})"
    speaking = [s for s, c in zip(shots, change) if c > 0.4 * change.max()]
    assert len(speaking) >= 5
    assert np.std(speaking, axis=0).mean() > 2, "an open mouth that does not follow the speech"
    for r in rest:
        assert np.abs(r - closed).mean() < 0.05, "the mouth did not rest shut after the speech"


def test_page_reconnects_after_the_server_restarts(browser, speech):
    port, bind = free_port(), endpoint()
    with Daemon(speech, bind, "--loop"):
        with Server(port=port, connect=bind) as first:
            page = browser.page(first.page(size="128"), 128, 128)
            page.wait_for("window.pictoon && pictoon.frames > 5", 40)
        page.wait_for("!pictoon.connected", 10)
        seen = page.evaluate("pictoon.frames")
        with Server(port=port, connect=bind):
            page.wait_for("pictoon.connected && pictoon.connects >= 2", 20)
            page.wait_for(f"pictoon.frames > {seen + 10}", 20)
            assert page.evaluate("pictoon.scenes") >= 2
        page.close()


def test_twenty_pages_get_every_frame(speech):
    # a browser of its own, below the server and daemon in priority: twenty pages drawing at
    # 60 fps would take both cores and starve what is being measured
    with Browser(idle=True) as browser, Server() as server:
        pages = [browser.page(server.page(size="96"), 96, 96) for _ in range(20)]
        for page in pages:
            page.wait_for("window.pictoon && pictoon.scenes > 0", 60)
        with Daemon(speech, server.connect, "--wait-subscriber") as daemon:
            assert daemon.wait(60) == 0
        counts, deadline = None, time.monotonic() + 20
        while time.monotonic() < deadline:  # until every page has taken what was sent
            now = [page.evaluate("pictoon.frames") for page in pages]
            if now == counts:
                break
            counts = now
            time.sleep(1.0)
        got = [page.evaluate("pictoon.applied.map(a => a[1])") for page in pages]
        for page in pages:
            page.close()
    wait_until(lambda: any("stopped after" in line for line in server.lines), 10)
    told = "".join(server.lines)
    # the server leaves frames out only when it says so: starved of CPU for over two seconds
    # (twenty pages drawing can do that on two cores); then it says how many, and no page loses
    # more. How many is a speed figure: bench/bench_serve.py measures it, this test does not.
    left_out = re.search(r"\((\d+) not shown", told)
    left_out = int(left_out.group(1)) if left_out else 0
    sent = 4.0 / 0.04  # the sentence (3 s) and its second of silence
    for g in got:
        assert g == sorted(set(g)) and g[0] == 0, "frames out of order or repeated"
        missing = len(set(range(g[-1] + 1)) - set(g))
        assert missing <= left_out, f"a page lost {missing} frames the server sent; {told}"
    assert len(got[0]) + left_out >= sent - 2, f"{len(got[0])} frames; {told}"
    assert all(g == got[0] for g in got), "some page missed frames the others got"


def settled(page, away_from: np.ndarray | None = None, timeout: float = 10.0) -> np.ndarray:
    """The page once an expression ramp is over: two screenshots a few frames apart agree (and,
    with `away_from`, differ from that picture: the key has been taken)."""
    last: list[np.ndarray] = []

    def still() -> bool:
        page.evaluate(DRAWN)
        last.append(page.screenshot().astype(float))
        moved = away_from is None or np.abs(last[-1] - away_from).mean() > 0.5
        return moved and len(last) > 1 and np.abs(last[-1] - last[-2]).mean() < 0.01

    wait_until(still, "the page never came to rest", timeout, interval=0.1)
    return last[-1]


def test_keys_switch_expressions(browser):
    with Server("--expressions", "smile,surprise", "--ramp", "0.1", "--still") as server:
        page = opened(browser, server.page(size="256"), 256)
        neutral = page.screenshot().astype(float)
        page.key("2")
        surprised = settled(page, away_from=neutral)
        page.key("0")
        wait_until(lambda: np.abs(page.screenshot().astype(float) - neutral).mean() < 0.05,
                   "key 0 did not ease back to neutral", 10.0)
        back = page.screenshot().astype(float)
        page.close()
    assert np.abs(surprised - neutral).mean() > 0.5, "key 2 changed nothing"
    assert np.abs(back - neutral).mean() < 0.05, "key 0 did not ease back to neutral"


def test_the_page_moves_the_whole_head_by_lifes_transform(browser):
    """Alive (no --still), with no lip stream at all: the page puts the server's head
    transform on the drawing as a whole and it keeps swaying, a few degrees at most."""
    with Server() as server:
        page = opened(browser, server.page(size="256"), 256)
        read = "document.querySelector('#cartoon > g').getAttribute('transform')"
        wait_until(lambda: page.evaluate(read) not in (None, "matrix(1 0 0 1 0 0)"), 10)
        first = page.evaluate(read)
        wait_until(lambda: page.evaluate(read) != first, 10)
        values = [float(v) for v in re.findall(r"-?[\d.]+(?:e-?\d+)?", page.evaluate(read))]
        page.close()
    a, b = values[0], values[1]
    assert len(values) == 6 and abs(np.degrees(np.arctan2(b, a))) <= 4.0
    assert abs(np.hypot(a, b) - 1) < 1e-3  # a rotation and a shift, never a scale
