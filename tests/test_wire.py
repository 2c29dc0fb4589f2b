"""The lip-stream wire format: exact round trips, clear errors, and fuzzing."""

from __future__ import annotations

import random
import struct

import numpy as np
import pytest

from pictoon.protocol import LipFrame, ProtocolError, Status, decode, encode_lip, encode_status
from pictoon.protocol.wire import MAX_MESSAGE, TOPIC_LIP


def make_frame(seq=7, n_weights=15) -> LipFrame:
    rng = np.random.default_rng(seq)
    return LipFrame(seq=seq, t=seq * 0.04, points=rng.normal(size=(20, 2)),
                    scalars={"open": 0.2, "width": 0.95, "round": 0.1, "voice": 0.9},
                    weights=rng.dirichlet(np.ones(n_weights)), t_wall=1.7e9 + seq,
                    model_id="default-1", stream_id=0xDEADBEEF)


def test_lip_round_trip_is_exact():
    f = make_frame()
    g = decode(encode_lip(f))
    assert isinstance(g, LipFrame)
    assert (g.seq, g.t, g.t_wall, g.model_id, g.stream_id) == (f.seq, f.t, f.t_wall, f.model_id, f.stream_id)
    assert g.duration == pytest.approx(0.04)
    np.testing.assert_array_equal(g.points, f.points)
    np.testing.assert_array_equal(g.weights, f.weights)
    assert g.scalars == {k: float(np.float32(v)) for k, v in f.scalars.items()}
    assert encode_lip(g) == encode_lip(f)


def test_status_round_trip():
    s = Status(seq=99, t_wall=1.7e9, stream_id=5, info={"level_db": -20.5, "dropped": 0})
    t = decode(encode_status(s))
    assert isinstance(t, Status) and t == s


@pytest.mark.parametrize("data, message", [
    (b"", "truncated"),
    (b"plip", "truncated"),
    (b"xxxx\x01" + bytes(60), "unknown topic"),
    (b"plip\x09" + bytes(60), "unknown protocol version"),
    (b"plip\x01" + bytes(10), "truncated"),
    (bytes(MAX_MESSAGE + 1), "oversized"),
])
def test_bad_messages_raise_protocol_errors(data, message):
    with pytest.raises(ProtocolError, match=message):
        decode(data)


def test_truncation_and_trailing_bytes_are_refused():
    good = encode_lip(make_frame())
    for cut in range(len(good)):
        with pytest.raises(ProtocolError):
            decode(good[:cut])
    with pytest.raises(ProtocolError, match="trailing"):
        decode(good + b"\0")


def test_fuzz_random_and_mutated_messages_only_raise_protocol_errors():
    rng = random.Random(1234)
    seeds = [encode_lip(make_frame(i, n_weights=rng.randint(0, 20))) for i in range(10)]
    seeds.append(encode_status(Status(1, 2.0, 3, {"a": [1, 2, {"b": None}]})))
    decoded = 0
    for i in range(6000):
        if i % 3 == 0:
            data = bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 300)))
            if rng.random() < 0.5:
                data = TOPIC_LIP + b"\x01" + data
        else:
            data = bytearray(rng.choice(seeds))
            for _ in range(rng.randint(1, 6)):
                op = rng.random()
                pos = rng.randrange(len(data)) if data else 0
                if op < 0.5 and data:
                    data[pos] = rng.getrandbits(8)
                elif op < 0.7:
                    data[pos:pos] = bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 8)))
                elif op < 0.9:
                    del data[pos:pos + rng.randint(1, 8)]
                else:
                    data = data[:pos]
            data = bytes(data)
        try:
            decode(data)
            decoded += 1
        except ProtocolError:
            pass
    assert decoded > 100  # byte flips inside float fields still decode


def test_encoder_refuses_what_the_format_cannot_hold():
    f = make_frame()
    f.model_id = "x" * 300
    with pytest.raises(ProtocolError):
        encode_lip(f)


def test_header_layout_matches_the_spec():
    # protocol/README.md: topic, version, flags, reserved, stream id, seq, t, t_wall, duration
    msg = encode_lip(make_frame(seq=3))
    topic, version, flags, reserved, stream, seq, t, t_wall, dur = struct.unpack_from("<4sBBHIQddf", msg)
    assert (topic, version, stream, seq) == (b"plip", 1, 0xDEADBEEF, 3)
    assert t == pytest.approx(0.12) and dur == pytest.approx(0.04)
    model_len = msg[40]
    assert msg[41:41 + model_len] == b"default-1"
    assert tuple(msg[41 + model_len:45 + model_len]) == (20, 4, 15, 0)


def test_scalar_names_read_again_from_the_same_bytes_are_the_names_parsed():
    """A stream's frames repeat their names, so the decoder keeps the bytes it last parsed
    them from: frames that alternate names (same count, other bytes; other counts; a repeat
    in one frame) must each decode to their own names, as a fresh parse gives."""
    base = make_frame()
    variants = [{"open": 0.1, "width": 1.0, "round": 0.0, "voice": 0.5},
                {"opem": 0.1, "width": 1.0, "round": 0.0, "voice": 0.5},
                {"open": 0.1, "width": 1.0},
                {},
                {"open": 0.1, "width": 1.0, "round": 0.0, "voice": 0.5, "pitch": 2.0}]
    for scalars in variants * 2 + variants[::-1]:
        f = LipFrame(base.seq, base.t, base.points, scalars, base.weights, model_id="m")
        got = decode(encode_lip(f))
        assert isinstance(got, LipFrame)
        assert got.scalars == {k: float(np.float32(v)) for k, v in scalars.items()}
    twice = bytearray(encode_lip(LipFrame(1, 0.0, base.points, {"open": 0.1, "opem": 0.2},
                                          base.weights)))
    twice[twice.index(b"opem") + 3] = ord("n")  # the second name spelled as the first
    decode(encode_lip(LipFrame(1, 0.0, base.points, {"open": 0.1, "opem": 0.2}, base.weights)))
    with pytest.raises(ProtocolError, match="repeated"):
        decode(bytes(twice))
