"""What protocol/README.md promises an outside client, checked against the code: reserved
fields, point counts, scalar names, text and numbers that are refused, one version for every
topic, the neutral mouth's numbers, the basic shapes in the status, the CONFLATE pattern and
the rounding of `pictoon listen --jsonl`."""

from __future__ import annotations

import json
import re
import tempfile
import uuid
from pathlib import Path

import numpy as np
import pytest

from pictoon.protocol import LipFrame, ProtocolError, Status, decode, encode_lip, encode_status
from pictoon.protocol.client import LipPublisher, LipSubscriber
from pictoon.protocol.mouth import NEUTRAL_LIP
from pictoon.protocol.wire import VERSION, ExpressionCue, encode_expression
from polling import wait_until

SPEC = Path(__file__).resolve().parent.parent / "protocol" / "README.md"
POINTS_AT = 45 + len(b"m1")  # offset of the points for a frame whose model id is "m1"


def frame(**kw) -> LipFrame:
    base = dict(seq=3, t=0.12, points=NEUTRAL_LIP, scalars={"open": 0.1, "voice": 0.5},
                weights=[0.25, 0.75], t_wall=1.7e9, model_id="m1", stream_id=9)
    return LipFrame(**{**base, **kw})


def test_reserved_fields_and_flags_are_ignored():
    msg = bytearray(encode_lip(frame()))
    msg[5], msg[6:8], msg[44 + 2] = 0xFF, b"\xff\xff", 0xFF  # flags, reserved u16, reserved u8
    got = decode(bytes(msg))
    assert got.seq == 3 and got.scalars["open"] == pytest.approx(0.1)
    status = bytearray(encode_status(Status(1, 2.0, 3, {"a": 1})))
    status[5], status[6:8] = 0xFF, b"\xff\xff"
    assert decode(bytes(status)).info == {"a": 1}


def test_any_point_count_decodes_and_the_renderer_takes_only_20():
    from pictoon.render.lips import valid_lip

    got = decode(encode_lip(frame(points=np.zeros((7, 2)))))
    assert got.points.shape == (7, 2)
    assert valid_lip(got.points) is None and valid_lip(NEUTRAL_LIP) is not None


def test_scalars_are_named_any_set_but_never_twice():
    assert decode(encode_lip(frame(scalars={}))).scalars == {}
    msg = encode_lip(frame(scalars={"open": 0.1, "opeN": 0.2}))
    with pytest.raises(ProtocolError, match="repeated scalar name"):
        decode(msg.replace(b"opeN", b"open"))


def test_invalid_utf8_and_non_finite_numbers_are_refused():
    msg = encode_lip(frame())
    with pytest.raises(ProtocolError, match="UTF-8"):
        decode(msg.replace(b"m1", b"\xff1", 1))
    nan = np.float32("nan").tobytes()
    for at in (POINTS_AT, len(msg) - 4):  # the first point, the last weight
        with pytest.raises(ProtocolError, match="finite"):
            decode(msg[:at] + nan + msg[at + 4:])
    with pytest.raises(ProtocolError, match="finite"):
        encode_lip(frame(scalars={"open": float("inf")}))
    for body in (b"NaN", b'{"a": Infinity}', b"[1, 2]", b'"text"', b"\xff{}"):
        status = encode_status(Status(1, 2.0, 3, {}))[:-2]  # the header without "{}"
        status = status[:28] + len(body).to_bytes(4, "little") + body
        with pytest.raises(ProtocolError):
            decode(status)
    with pytest.raises(ProtocolError):
        encode_status(Status(1, 2.0, 3, {"level": float("nan")}))


def test_one_version_for_every_topic():
    messages = [encode_lip(frame()), encode_status(Status(1, 2.0, 3, {})),
                encode_expression(ExpressionCue("smile", 0.5))]
    assert {m[4] for m in messages} == {VERSION} == {1}
    for m in messages:
        with pytest.raises(ProtocolError, match="unknown protocol version"):
            decode(m[:4] + bytes([VERSION + 1]) + m[5:])


def test_the_specs_neutral_mouth_is_the_codes():
    table = SPEC.read_text().split("<!-- neutral-lip:")[1].split("\n\n")[0]
    rows = re.findall(r"^\| (\d+) \| ([+-][\d.]+) \| ([+-][\d.]+) \|$", table, re.M)
    assert [int(r[0]) for r in rows] == list(range(48, 68))
    np.testing.assert_allclose(np.array([[float(r[1]), float(r[2])] for r in rows]),
                               NEUTRAL_LIP, atol=6e-6)


def test_the_status_shapes_are_what_the_weights_mix():
    """A frame's points are Σ weights[i] · shapes[i].points, the shapes as the status lists."""
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    model = LipModel.load()
    shapes = model.basic_shapes()
    assert len(shapes) == model.n_classes and sum(s["rest"] for s in shapes) == 1
    assert json.loads(json.dumps(shapes, allow_nan=False)) == shapes  # plain JSON
    t = np.arange(16000 * 2) / 16000
    audio = (0.3 * np.sin(2 * np.pi * 180 * t) * (np.sin(2 * np.pi * 2 * t) > 0)).astype(np.float32)
    lipsync = LipSync(model, 16000)
    frames = [decode(encode_lip(f)) for f in lipsync.push(audio) + lipsync.flush()]
    mix = np.array([s["points"] for s in shapes])
    for f in frames:
        np.testing.assert_allclose(f.weights @ mix, f.points.ravel(), atol=1e-4)


def test_conflate_on_the_lip_frames_only_and_heartbeats_on_a_second_socket():
    endpoint = f"ipc://{tempfile.gettempdir()}/pictoon-spec-{uuid.uuid4().hex[:12]}"
    with LipPublisher(endpoint) as pub, LipSubscriber(endpoint, conflate=True) as lips, \
            LipSubscriber(endpoint) as beats:
        assert pub.wait_for_subscriber(10.0)
        got_lips, got_beats = [], []

        def both_heard() -> bool:
            pub.send(frame())
            pub.send(Status(1, 2.0, 9, {"state": "running"}))
            got_lips.extend(m for m in [lips.recv(timeout=0.05)] if m is not None)
            got_beats.extend(m for m in [beats.recv(timeout=0.05)] if m is not None)
            return any(isinstance(m, Status) for m in got_beats) and bool(got_lips)

        wait_until(both_heard, "a subscriber heard nothing", 10.0)
        assert all(isinstance(m, LipFrame) for m in got_lips)  # the conflated one: frames only


def test_listen_jsonl_rounds_as_the_spec_says():
    f = decode(encode_lip(frame(t=0.123456789, points=NEUTRAL_LIP + 1e-7, weights=[1 / 3, 2 / 3])))
    d = f.received_json(f.t_wall + 0.0123456)
    assert d["t"] == 0.123457 and d["weights"] == [0.33333, 0.66667]
    assert d["points"][0] == [round(float(np.float32(NEUTRAL_LIP[0, 0] + 1e-7)), 5), 0.0]
    assert d["open"] == float(np.float32(0.1)) and d["t_wall"] == f.t_wall  # exact
    assert d["latency_ms"] == 12.346


def test_a_subscriber_drops_an_expression_cue_as_not_a_lip_stream_message():
    endpoint = f"ipc://{tempfile.gettempdir()}/pictoon-spec-{uuid.uuid4().hex[:12]}"
    with LipSubscriber(endpoint) as sub:
        assert sub._accept(encode_expression(ExpressionCue("smile"))) is None
        assert sub.bad_messages == 1


def test_a_cue_is_a_json_object_with_a_name_and_a_finite_saliency():
    assert decode(b"pexp\x01" + b'{"name": "smile"}') == ExpressionCue("smile", 1.0)
    for body in (b'{"name": "smile", "saliency": NaN}', b'{"saliency": 1}', b'["smile"]',
                 b'{"name": 3}', b"\xff", b'{"name": "a", "saliency": true}'):
        with pytest.raises(ProtocolError, match="expression cue"):
            decode(b"pexp\x01" + body)
    from pictoon.editor.templates import MAX_SALIENCY
    assert MAX_SALIENCY == 3.0 and "outside 0 to 3" in " ".join(SPEC.read_text().split())
