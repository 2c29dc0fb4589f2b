"""VMC blendshapes over OSC: the vowel mapping, and real datagrams into a python-osc server."""

from __future__ import annotations

import pytest

from daemon_fixtures import VmcReceiver
from pictoon.daemon.osc import VOWELS, VmcSender, parse_target, vowel_weights
from pictoon.protocol.errors import PictoonError


@pytest.fixture
def receiver():
    r = VmcReceiver()
    yield r
    r.close()


def test_a_closed_mouth_sends_all_vowels_at_zero():
    w = vowel_weights({"open": 0.0, "width": 1.0, "round": 0.0})
    assert set(w) == set(VOWELS) and all(v == 0 for v in w.values())


def test_vowel_shapes_pick_their_clip():
    assert max(vowel_weights({"open": 0.35, "width": 1.0, "round": 0.0}).items(),
               key=lambda kv: kv[1])[0] == "A"
    assert max(vowel_weights({"open": 0.13, "width": 0.9, "round": 0.3}).items(),
               key=lambda kv: kv[1])[0] == "O"
    assert max(vowel_weights({"open": 0.05, "width": 1.08, "round": 0.0}).items(),
               key=lambda kv: kv[1])[0] == "I"
    wide = sum(vowel_weights({"open": 0.3, "width": 1.0, "round": 0.0}).values())
    slight = sum(vowel_weights({"open": 0.05, "width": 1.0, "round": 0.0}).values())
    assert 0 < slight < wide <= 1.0


def test_garbage_scalars_give_valid_weights():
    w = vowel_weights({"open": float("nan"), "width": float("inf"), "round": -3.0})
    assert all(0.0 <= v <= 1.0 for v in w.values())
    assert vowel_weights({}) == {v: 0.0 for v in VOWELS}


def test_targets_are_parsed_or_refused():
    assert parse_target("127.0.0.1:39539") == ("127.0.0.1", 39539)
    assert parse_target("[::1]:9000") == ("::1", 9000)
    for bad in ("localhost", ":9000", "host:0", "host:99999", "host:port"):
        with pytest.raises(PictoonError, match="HOST:PORT"):
            parse_target(bad)


def test_a_real_osc_server_receives_five_values_then_apply(receiver):
    sender = VmcSender(receiver.target)
    sender.send({"open": 0.35, "width": 1.0, "round": 0.0})
    sender.send({"open": 0.0, "width": 1.0, "round": 0.0})
    frames = receiver.wait(2)
    sender.close()
    assert len(frames) == 2 and not receiver.other
    assert set(frames[0]) == set(VOWELS)
    assert frames[0]["A"] > 0.5 and all(v == 0 for v in frames[1].values())


def test_a_missing_receiver_costs_nothing(receiver):
    port = receiver.server.server_address[1]
    receiver.close()  # nobody listens on the port any more
    sender = VmcSender(f"127.0.0.1:{port}")
    for _ in range(50):
        sender.send({"open": 0.2, "width": 1.0, "round": 0.0})
    sender.close()
    assert sender.sent + sender.failed == 50
