"""`pictoon serve` without a browser: the outline messages, the HTTP routes and the token rule,
/lips from a real lipsyncd, and a server that neither dies from nor waits for a bad client."""

from __future__ import annotations

import json
import socket
import subprocess
import threading
import time
import urllib.error
import urllib.request
from contextlib import ExitStack

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from pictoon.protocol import look, outlines
from pictoon.protocol.client import LipPublisher
from pictoon.protocol.errors import PictoonError, ProtocolError
from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP
from pictoon.protocol.svg import to_svg
from pictoon.protocol.wire import SCALAR_NAMES, TOPIC_LIP, LipFrame
from pictoon.render.web.channel import MAX_IN_FLIGHT
from pictoon.render.web.query import page_look
from serve_fixtures import BIN, SAMPLE, Daemon, InProcess, Server, endpoint, wait_until


def get(url: str) -> tuple[int, str]:
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read().decode()


def ws_url(server: Server, path: str, **params: str) -> str:
    return server.page(**params).replace("http://", "ws://").replace(f":{server.port}/",
                                                                     f":{server.port}{path}")


# -- the outline messages -------------------------------------------------------------------
def test_outline_layers_are_the_svg_paths_and_survive_the_wire(sample):
    drawing = look.resolve(sample, "ink", fills=True)
    theme = look.theme("colour")
    layers = outlines.layers(drawing, theme)
    svg = to_svg(sample, "colour", "ink")
    assert len(layers) == svg.count("<path ")
    assert len({ly.id for ly in layers}) == len(layers)
    assert [ly.kind for ly in layers][-len(drawing.lines):] == ["line"] * len(drawing.lines)
    header, got = outlines.decode(outlines.encode({"type": "scene"}, layers))
    assert header["type"] == "scene" and list(got) == [ly.id for ly in layers]
    for ly in layers:
        assert len(got[ly.id]) == len(ly.polys)
        for a, b in zip(got[ly.id], ly.polys):
            assert np.abs(a - b).max() < 1e-3  # f32 on the wire
    data = outlines.encode({"type": "frame"}, layers[:2])
    for broken in (data[:-4], data[:3], b"\xff\xff\xff\x00" + data[4:], data + b"\0\0\0\0"):
        with pytest.raises(ProtocolError):
            outlines.decode(broken)


def test_a_frame_message_is_its_header_and_layers_as_json_writes_them(sample):
    """A frame's header is written without the JSON encoder's per-layer dicts: the bytes are
    still exactly `json.dumps` of the header with its layers' ids and sizes (ids that need
    escaping, an empty header and an empty frame included)."""
    drawing = look.resolve(sample, "ink", fills=True)
    body = outlines.layers(drawing, look.theme("colour"))[:5]
    body[1] = outlines.Layer('odd "id" \\ é', "x", "line", body[1].polys)
    for header in ({"type": "frame", "seq": 7, "t_wall": 1766025600.123456, "glide": 0.04,
                    "head": [1.0, 0.00123, -0.00123, 1.0, 0.5, -0.25]}, {}):
        for layers in (body, []):
            data = outlines.encode(header, layers)
            (n,) = np.frombuffer(data[:4], "<u4")
            text = json.dumps({**header, "layers": [{"id": ly.id, "sizes": ly.sizes}
                                                    for ly in layers]}, separators=(",", ":"))
            assert data[4:4 + n].rstrip(b" ") == text.encode() and n % 4 == 0
            got_header, got = outlines.decode(data)
            assert list(got) == [ly.id for ly in layers]


def test_a_repeated_lip_frame_poses_nothing_again(sample):
    """Silence repeats one lip frame: on the same expressed cartoon the pose is the very same
    object (nothing posed again, and the server sees the mouth unchanged by identity, so the
    pages get an empty frame); a different lip, or a different gain, poses anew."""
    from pictoon.render.pose import Pose
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.server import _same_part

    pose = Pose(sample)
    first = pose.pose(0.0, talking_lip(3))
    assert pose.pose(0.04, talking_lip(3)) is first
    assert pose.pose(0.08, talking_lip(3).astype(np.float32).astype(np.float64)) is not first
    other = pose.pose(0.12, talking_lip(4))
    assert other is not first and not _same_part(other.mouth, first.mouth)
    again = pose.pose(0.16, talking_lip(4))
    assert again is other
    pose.lip_gain = 1.5
    bolder = pose.pose(0.2, talking_lip(4))
    assert bolder is not other and not _same_part(bolder.mouth, other.mouth)
    lk = page_look({"size": ["128"]})
    channel = Channel(lk, lk.picture(bolder, None), bolder)
    moved = {n for n, part in pose.pose(0.24, talking_lip(4)).parts.items()
             if not _same_part(part, bolder.parts[n])}
    header, got = outlines.decode(channel.update(bolder, moved, {"seq": 1}))
    assert not moved and header["type"] == "frame" and not got


@pytest.fixture(scope="module")
def teeth_cartoon():
    """A cartoon whose mouth has teeth: a held-out portrait smiling with them (as in
    tests/test_gen_teeth.py), made at run time."""
    from gen_b_fixtures import cartoon_of

    cartoon = cartoon_of("A000361")
    assert cartoon.meta["photo_mouth"]["teeth"] is True
    return cartoon


@pytest.mark.parametrize("which", ["sample", "teeth"])
def test_frames_bring_the_pages_to_the_whole_pose_resolved_afresh(which, request):
    """A look's frames carry only the parts that moved, some of them layers kept from an
    earlier frame (life's brows at a weight seen before), and a line a blink switches off as
    an empty layer (no scene): layers updated frame by frame must be, to float noise, what
    resolving the whole posed cartoon from nothing gives. The mouth alone is resolved on a
    lip frame: on every frame its layers (lips, the opening, the teeth and their line) are
    the whole cartoon's to 1e-9 px (the batch a stroke is sampled in moves its last bits), on
    the sample and on a cartoon with teeth."""
    sample = request.getfixturevalue("sample" if which == "sample" else "teeth_cartoon")
    from pictoon.editor.expressions import make_life
    from pictoon.render.pose import Pose
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.server import _same_part

    pose = Pose(sample, life=make_life(seed=3))
    lk = page_look({"size": ["256"], "theme": ["colour"]})
    shown = pose.pose(0.0, None, move_head=False)
    channel = Channel(lk, lk.picture(shown, None), shown)
    pages = {ly.id: ly.polys for ly in channel.layers.values()}
    kept = frames = switched_off = teeth = scenes = 0
    for k in range(150):
        t = 0.04 * (k + 1)
        pose.feed(t, {"voice": 1.0, "voiced": 1.0, "accent": float(k % 20 < 4),
                      "pitch": 6.0 * np.sin(k / 7)})
        cartoon = pose.pose(t, talking_lip(k), move_head=False)
        moved = {n for n, p in cartoon.parts.items() if not _same_part(p, shown.parts[n])}
        kept += len(channel._kept)
        had = set(channel.layers)
        header, got = outlines.decode(channel.update(cartoon, moved, {"seq": k}))
        if header["type"] == "scene" and set(channel.layers) - had == {"mouth/teeth"}:
            # the teeth line, hidden as drawn, shows the first time: its layer's one scene
            scenes += 1
            pages = {ly.id: ly.polys for ly in channel.layers.values()}
            shown = cartoon
            continue
        assert header["type"] == "frame", "a scene where only known layers came and went"
        frames += 1
        off = sum(not polys and bool(pages[key]) for key, polys in got.items())
        switched_off += off
        pages.update(got)
        shown = cartoon
        whole = outlines.layers(look.resolve(cartoon, lk.strokes, spacing=channel.spacing,
                                             fills=channel.fills), lk.theme)
        for ly in whole:
            if ly.part == "mouth":
                mine = channel.layers[ly.id].polys
                assert len(mine) == len(ly.polys) and all(
                    np.abs(a - b).max() < 1e-9 for a, b in zip(mine, ly.polys)), ly.id
                teeth += ly.id.endswith("teeth") and bool(ly.polys)
        if k % 10 == 9 or off:
            assert [key for key, polys in pages.items() if polys] == [ly.id for ly in whole]
            for ly in whole:
                assert len(pages[ly.id]) == len(ly.polys)
                for a, b in zip(pages[ly.id], ly.polys):
                    assert np.abs(a - b).max() < 1e-3  # f32 on the wire
    assert scenes <= 1 and kept and frames + scenes == 150, "no part's layers were kept to send again"
    assert switched_off, "no blink switched a line off: the test saw no layer go"
    assert (teeth > 10) == (which == "teeth"), f"teeth showed on {teeth} frames"
    assert not [p for p, _ in channel._kept.values() if p.lip is not None], \
        "the mouth, posed anew every frame, was kept: it only pushes the brows' layers out"


def test_a_face_that_moves_without_its_hair_keeps_the_skin_under_the_hair(sample):
    """The skin's fill is closed over by the hair's outline (`look.self_contained`): a frame
    where the face moved (a jaw drop) and the hair did not must still give the skin the pages
    would get from the whole cartoon resolved, not the face's own dome."""
    from dataclasses import replace

    from pictoon.render.web.channel import Channel

    lk = page_look({"size": ["256"], "theme": ["colour"]})
    channel = Channel(lk, lk.picture(sample, None), sample)
    face = sample.parts["face"].copy()
    face.lines[0].points[8:, 1] += 6.0  # the jaw drops; the hair stays where it was
    cartoon = replace(sample, parts={**sample.parts, "face": face})
    header, got = outlines.decode(channel.update(cartoon, {"face"}, {"seq": 1}))
    whole = outlines.layers(look.resolve(cartoon, lk.strokes, spacing=channel.spacing,
                                         fills=channel.fills), lk.theme)
    skins = [ly for ly in whole if ly.part == "face" and ly.kind == "skin"]
    assert skins and header["type"] == "frame"
    for ly in skins:
        assert len(got[ly.id]) == len(ly.polys)
        for a, b in zip(got[ly.id], ly.polys):
            assert a.shape == b.shape and np.abs(a - b).max() < 1e-3


def test_a_line_the_pages_never_had_brings_a_scene_that_keeps_the_switched_off_ones(sample):
    """A page that connected mid-blink has no iris: when the eyes open the server sends a
    scene in painting order, which keeps (empty) the layers switched off since, in their
    place; switched off and on again later, they need no scene."""
    from dataclasses import replace

    from pictoon.render.web.channel import Channel

    def eyes(open_: bool, lids: bool = True):
        parts = dict(sample.parts)
        for name in ("eye_left", "eye_right"):
            part = parts[name].copy()
            for ln in part.lines:
                ln.on = open_ if ln.name == "iris" else lids if ln.name == "lower_lid" else True
            parts[name] = part
        return replace(sample, parts=parts)

    def drawn(pages: dict) -> list[str]:
        return [key for key, polys in pages.items() if polys]

    def whole(cartoon) -> list[str]:
        return [ly.id for ly in outlines.layers(look.resolve(
            cartoon, lk.strokes, spacing=channel.spacing, fills=channel.fills), lk.theme)]

    lk = page_look({"size": ["256"], "theme": ["colour"]})
    shut = eyes(False)
    channel = Channel(lk, lk.picture(shut, None), shut)
    pages = outlines.decode(channel.scene({"seq": None}))[1]
    assert "eye_left/iris" not in pages
    steps = [(eyes(True, lids=False), "scene"), (eyes(False), "frame"), (eyes(True), "frame"),
             (eyes(False, lids=False), "frame"), (eyes(True), "frame")]
    for cartoon, kind in steps:
        header, got = outlines.decode(channel.update(cartoon, {"eye_left", "eye_right"}, {}))
        assert header["type"] == kind
        pages = got if kind == "scene" else {**pages, **got}
        assert drawn(pages) == whole(cartoon)


def test_a_page_that_lagged_catches_up_with_one_frame_of_what_it_lacks(sample, monkeypatch):
    """A page skipped while the mouth talked gets, once it has taken what it was sent, one
    frame of the layers that changed since its last message (no scene): after it, it shows
    exactly what a page joining now would; where a scene went out while it was skipped (a
    layer it never had appeared) it gets the scene."""
    from dataclasses import replace

    from pictoon.render.pose import Pose
    from pictoon.render.web import channel as channel_module
    from pictoon.render.web.channel import Channel

    got: list[bytes] = []
    monkeypatch.setattr(channel_module, "write", lambda clients, message, frame: got.extend(
        message for _ in clients))
    monkeypatch.setattr(channel_module, "queued", lambda ws: 0)

    def shown(messages: list[bytes]) -> dict:  # what a page draws after taking `messages`
        layers: dict = {}
        for message in messages:
            header, polys = outlines.decode(message)
            layers = dict(polys) if header["type"] == "scene" else {**layers, **polys}
        return layers

    def same(a: dict, b: dict) -> bool:
        return list(a) == list(b) and all(len(a[k]) == len(b[k]) and all(
            np.array_equal(x, y) for x, y in zip(a[k], b[k])) for k in a)

    parts = dict(sample.parts)
    parts["nose"] = parts["nose"].copy()
    parts["nose"].lines[0].on = False  # the tip: a layer the page will never have had
    no_tip = replace(sample, parts=parts)
    pose = Pose(no_tip)
    lk = page_look({"size": ["256"]})
    ch = Channel(lk, lk.picture(no_tip, None), no_tip)
    page = object()
    ch.add(page)  # type: ignore[arg-type]
    for k in range(MAX_IN_FLIGHT + 20):  # the page takes nothing: skipped after MAX_IN_FLIGHT
        ch.send(ch.update(pose.pose(0.04 * k, talking_lip(k)), {"mouth"}, {"seq": k}))
    assert len(got) == MAX_IN_FLIGHT + 1 and page in ch.stale
    ch.resync()
    assert len(got) == MAX_IN_FLIGHT + 1, "caught up before it said it took what it was sent"
    assert ch.acked(page, len(got))  # type: ignore[arg-type]
    ch.resync()
    header, polys = outlines.decode(got[-1])
    assert (header["type"], header["seq"], header["glide"]) == ("frame", None, 0)
    assert {ly.part for ly in ch.layers.values() if ly.id in polys} == {"mouth"}
    assert same(shown(got), shown([ch.scene({"seq": None})]))
    assert len(got[-1]) < len(ch.scene({"seq": None})) / 2
    # skipped again, and while it is, a line it never had appears: the catch-up is a scene
    for k in range(MAX_IN_FLIGHT + 5):
        ch.send(ch.update(pose.pose(0.04 * k, talking_lip(k)), {"mouth"}, {"seq": 100 + k}))
    assert page in ch.stale
    ch.send(ch.update(replace(no_tip, parts={**no_tip.parts, "nose": sample.parts["nose"]}),
                      {"nose"}, {"seq": 200}))
    assert ch.acked(page, len(got))  # type: ignore[arg-type]
    ch.resync()
    assert outlines.decode(got[-1])[0]["type"] == "scene"
    assert same(shown(got), shown([ch.scene({"seq": None})]))


def test_page_look_reads_the_url_and_refuses_bad_values():
    pl = page_look({"strokes": ["pencil"], "theme": ["night"], "fill": ["0"], "size": ["320x240"],
                    "bg": ["transparent"]})
    assert (pl.strokes.name, pl.theme.name, pl.fills, pl.size, pl.background) == \
        ("pencil", "night", False, (320, 240), None)
    assert page_look({}).background == look.theme("paper").paper
    for bad in ({"strokes": ["crayon"]}, {"theme": ["neon"]}, {"fill": ["maybe"]},
                {"size": ["0"]}, {"bg": ["red"]}):
        with pytest.raises(PictoonError):
            page_look(bad)


# -- the command line -----------------------------------------------------------------------
def run_serve(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "pictoon"), "serve", *args], capture_output=True, text=True,
                          timeout=60)


def test_user_errors_exit_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toon.json"
    bad.write_text("{}")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        cases = [
            ([str(SAMPLE), "--bind", "0.0.0.0"], "--token"),
            ([str(SAMPLE), "--bind", "192.0.2.1", "--token", " "], "--token"),
            ([str(bad)], "bad.toon.json"),
            ([str(SAMPLE), "--port", "70000"], "--port"),
            ([str(SAMPLE), "--port", str(port), "--connect", endpoint()], f"{port}"),
        ]
        for args, says in cases:
            r = run_serve(*args)
            assert r.returncode == 2, (args, r.stderr)
            lines = r.stderr.strip().splitlines()
            assert len(lines) == 1 and says in lines[0], (args, r.stderr)


# -- routes and the token rule --------------------------------------------------------------
def test_routes_and_the_token_rule():
    with Server("--token", "s3cret") as server:
        assert "token=s3cret" in server.url
        for path in ("/", "/cartoon.svg", "/cartoon.toon.json", "/nothing"):
            assert get(server.base.rstrip("/") + path)[0] == 401
            assert get(server.base.rstrip("/") + path + "?token=wrong")[0] == 401
        status, html = get(server.page())
        assert status == 200 and "<svg" in html and "new WebSocket" in html  # script inlined
        assert "src=" not in html.split("<script>")[1]  # nothing fetched from elsewhere
        status, svg = get(server.page().replace("/?", "/cartoon.svg?") + "&theme=colour")
        assert status == 200 and svg.startswith("<?xml") and 'data-fill="skin"' in svg
        status, doc = get(server.page().replace("/?", "/cartoon.toon.json?"))
        assert status == 200 and json.loads(doc)["schema"] == "pictoon.cartoon"
        assert get(server.page(strokes="crayon"))[0] == 400
        assert get(server.page().replace("/?", "/nothing?"))[0] == 404
        for path in ("/ws", "/lips"):
            with pytest.raises(InvalidStatus) as refused:
                connect(ws_url(server, path).split("?")[0], open_timeout=10)
            assert refused.value.response.status_code == 401
            with connect(ws_url(server, path), open_timeout=10):
                pass
        assert server.process.poll() is None


def test_loopback_needs_no_token():
    with Server() as server:
        assert "token" not in server.url
        assert get(server.url)[0] == 200


# -- /lips from a real daemon ---------------------------------------------------------------
def test_lips_websocket_carries_the_listen_fields(tmp_path):
    from daemon_fixtures import speak
    wav = speak(tmp_path, "Hello there, how are you?", 0.2)
    with Server() as server, connect(ws_url(server, "/lips"), open_timeout=10) as ws:
        with Daemon(wav, server.connect, "--wait-subscriber"):
            frames = [json.loads(ws.recv(timeout=30)) for _ in range(20)]
    expected = set(LipFrame(0, 0.0, NEUTRAL_LIP, dict.fromkeys(SCALAR_NAMES, 0.0), np.zeros(3))
                   .received_json(time.time()))  # every scalar lipsyncd sends, prosody included
    assert all(set(f) == expected for f in frames)
    assert [f["seq"] for f in frames] == list(range(frames[0]["seq"], frames[0]["seq"] + 20))
    assert all(len(f["points"]) == 20 and 0 <= f["latency_ms"] < 1000 for f in frames)


# -- bad and slow clients -------------------------------------------------------------------
def talking_lip(k: int) -> np.ndarray:
    lip = NEUTRAL_LIP.copy()
    lip[list(INNER_LOWER), 1] += 0.15 * abs(np.sin(k * 0.3)) + 0.01
    return lip


FAST = 400  # lip frames at 100 Hz


def test_bad_and_slow_clients_hold_up_nobody():
    publisher = LipPublisher(endpoint())
    with publisher, Server("--still", connect=publisher.endpoint) as server:  # mouth frames
        # garbage of every kind on the page socket: ignored, logged, the server goes on
        with connect(ws_url(server, "/ws", size="128"), open_timeout=10) as bad:
            bad.recv(timeout=10)  # the scene
            for junk in ("not json", '{"key": "1"}', '{"key": 12}', "[" * 3000, '{"key": true}',
                         b"\x00\x01binary", '{"got": -1}', '{"key": 1, "got": 1}'):
                bad.send(junk)
        with connect(ws_url(server, "/ws", size="128"), open_timeout=10) as ws:
            ws.recv(timeout=10)
            ws.send("x" * 10000)  # over the size limit: this connection is closed, not the server
            with pytest.raises(ConnectionClosed) as closed:
                ws.recv(timeout=10)
            assert closed.value.rcvd.code == 1009
        with socket.create_connection(("127.0.0.1", server.port)) as raw:
            raw.sendall(b"\x16\x03\x01 not http at all\r\n\r\n")
        wait_until(lambda: sum("ignored a message" in ln for ln in server.lines) >= 8)

        # a page that stops reading while another keeps up; frames come fast
        stalled = socket.socket()
        stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        stalled.connect(("127.0.0.1", server.port))
        with connect(ws_url(server, "/ws", size="512"), sock=stalled, open_timeout=10,
                     max_queue=1) as slow, \
                connect(ws_url(server, "/ws", size="512"), open_timeout=10) as good:
            header, _ = outlines.decode(good.recv(timeout=10))
            assert header["type"] == "scene"
            assert publisher.wait_for_subscriber(10)
            seqs: list[int] = []

            def take() -> None:  # like the page: take each message, say so every five
                taken = 1
                while len(seqs) < FAST:
                    h, _ = outlines.decode(good.recv(timeout=10))
                    taken += 1
                    if taken % 5 == 0:
                        good.send(json.dumps({"got": taken}))
                    if h.get("seq") is not None:
                        seqs.append(h["seq"])

            reader = threading.Thread(target=take)
            reader.start()
            for k in range(FAST):
                publisher.send(LipFrame(k, k * 0.04, talking_lip(k), {"open": 0.1}, [1.0],
                                        t_wall=time.time()))
                time.sleep(0.01)
            reader.join(30)
            assert seqs == list(range(FAST)), "the page that keeps up missed frames"
            # the stalled page was skipped, not waited for: it was sent MAX_IN_FLIGHT frames at most
            kinds = []
            while True:
                try:
                    kinds.append(outlines.decode(slow.recv(timeout=2))[0]["type"])
                except TimeoutError:
                    break
            assert kinds[0] == "scene" and len(kinds) <= MAX_IN_FLIGHT + 2
            # having taken them it says so, and catches up with one frame of the newest mouth
            slow.send(json.dumps({"got": len(kinds)}))
            header, _ = outlines.decode(slow.recv(timeout=5))
            assert (header["type"], header["seq"], header["glide"]) == ("frame", None, 0)
            assert {ly["id"].split("/")[0].split(":")[0] for ly in header["layers"]} == {"mouth"}
            slow.send(json.dumps({"got": len(kinds) + 5}))  # more than it was sent: ignored
        assert server.process.poll() is None
        assert get(server.url)[0] == 200


# -- no page, no work; many pages, one message ----------------------------------------------
def unsubscribed(publisher: LipPublisher, timeout: float = 10.0) -> bool:
    """Whether the publisher hears its last subscriber leave the lip topic."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if publisher.socket.poll(100) and publisher.socket.recv() == b"\x00" + TOPIC_LIP:
            return True
    return False


def test_no_page_means_no_stream_and_pages_share_each_message(sample, monkeypatch):
    """With no page connected the server is not even subscribed (the daemon sends it nothing,
    so it does nothing per frame); three pages of one look get every frame as the very same
    bytes, encoded and framed once for all three; when they leave it unsubscribes again."""
    from pictoon.render.lips import LipMotion
    from pictoon.render.pose import Pose
    from pictoon.render.web import channel
    from pictoon.render.web.server import WebServer

    encoded, framed = [], []
    encode, frame = outlines.encode, channel.framed
    monkeypatch.setattr(outlines, "encode", lambda *a: encoded.append(1) or encode(*a))
    monkeypatch.setattr(channel, "framed", lambda m: framed.append(1) or frame(m))
    slow = []  # websockets' own broadcast, for a connection mid-way through something else
    monkeypatch.setattr(channel, "broadcast", lambda *a: slow.append(1))
    publisher = LipPublisher(endpoint())
    # the mouth holds its last pose (no easing shut mid-test): every message is a lip frame's
    server = WebServer(Pose(sample), publisher.endpoint, LipMotion(hold=60.0), port=0)
    with publisher, InProcess(server) as running:
        assert not publisher.wait_for_subscriber(1.0), "subscribed with no page connected"
        assert server.frames == 0
        with ExitStack() as opened:
            pages = [opened.enter_context(connect(running.ws("/ws", size="128"), open_timeout=10))
                     for _ in range(3)]
            scenes = [page.recv(timeout=10) for page in pages]
            assert len(set(scenes)) == 1, "pages of one look got different scenes"
            assert len(encoded) == 1, "the scene was encoded again for each page that joined"
            assert publisher.wait_for_subscriber(10), "a page connected, yet no subscription"
            encoded.clear()
            framed.clear()
            count = 20
            for k in range(count):
                publisher.send(LipFrame(k, k * 0.04, talking_lip(k), {"open": 0.1}, [1.0],
                                        t_wall=time.time()))
                time.sleep(0.01)
            got = [[page.recv(timeout=10) for _ in range(count)] for page in pages]
        seqs = [outlines.decode(m)[0]["seq"] for m in got[0]]
        assert seqs == list(range(count))
        assert got[1] == got[0] and got[2] == got[0], "pages got different bytes"
        assert len(encoded) == count, f"{len(encoded)} encodings for {count} frames, 3 pages"
        assert len(framed) == count, f"{len(framed)} WebSocket framings for {count} frames"
        assert not slow, "frames went through websockets' broadcast, framed once per page"
        assert unsubscribed(publisher), "still subscribed after the last page left"
        for k in range(count, count + 10):  # nobody watches: the server never sees these
            publisher.send(LipFrame(k, k * 0.04, talking_lip(k), {"open": 0.1}, [1.0]))
        time.sleep(0.3)
        assert server.frames == count


def test_a_subscriber_takes_what_is_waiting_without_waiting():
    """`recv(timeout=0)`, the server's take when its descriptor fires, tries the socket once
    with no poll before: None when nothing waits, else the next valid message in order, a
    malformed one skipped and counted."""
    from pictoon.protocol.client import LipSubscriber

    publisher = LipPublisher(endpoint())
    with publisher, LipSubscriber(publisher.endpoint, status=False) as sub:
        assert publisher.wait_for_subscriber(10)
        assert sub.recv(timeout=0) is None
        publisher.socket.send(TOPIC_LIP + b"not a lip frame")
        for k in range(3):
            publisher.send(LipFrame(k, k * 0.04, talking_lip(k), {"open": 0.1}, [1.0]))
        wait_until(sub.pending, "nothing arrived", 10.0)
        time.sleep(0.2)  # all four in
        got = [sub.recv(timeout=0) for _ in range(4)]
        assert [m.seq for m in got[:3]] == [0, 1, 2] and got[3] is None
        assert sub.bad_messages == 1
