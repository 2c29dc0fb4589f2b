"""The lip stream as VMC blendshapes over OSC, for VTuber apps (VSeeFace, VNyan, Warudo).

The Virtual Motion Capture protocol sets a model's blendshape clips with
`/VMC/Ext/Blend/Val (string name, float value)` and applies them together with
`/VMC/Ext/Blend/Apply`. The mouth clips every VRM model has are the five Japanese vowels
A, I, U, E, O; we send one OSC bundle per 40 ms frame holding all five values and the apply,
so a receiver never shows half a frame. UDP never blocks and a missing receiver costs nothing.

With a `Life` (`protocol/life.py`, the renderer's own blinks and head motion) the same bundle
carries `Blink_L`/`Blink_R` and the head bone, `/VMC/Ext/Bone/Pos "Head" px py pz qx qy qz qw`
(local position 0 — receivers take a humanoid bone's rotation — and the nod, tilt and sway as
a quaternion), so a VRM avatar blinks and nods with the voice as the cartoon does.
"""

from __future__ import annotations

import logging
import math
import socket

from pythonosc.osc_bundle_builder import IMMEDIATELY, OscBundleBuilder
from pythonosc.osc_message_builder import OscMessageBuilder

from pictoon.protocol.errors import PictoonError
from pictoon.protocol.life import Life, LifeState

from .logs import event

VOWELS = ("A", "I", "U", "E", "O")
# Each vowel's mouth as (opening, spread, rounding), each 0…1, from the scalars below.
PROTOTYPES = {"A": (0.9, 0.5, 0.0), "I": (0.25, 1.0, 0.0), "U": (0.2, 0.0, 1.0),
              "E": (0.5, 0.8, 0.0), "O": (0.6, 0.0, 0.8)}
# The ranges follow what the shipped lip model produces on real speech (its `open` rarely
# passes 0.25 mouth widths, `width` stays within about ±7% of neutral).
SHARPNESS = 6.0            # how decisively the nearest vowel wins (a softmax over -distance²)
OPEN_WIDE = 0.22           # `open` (inner-lip gap in neutral mouth widths) of a wide-open A
OPEN_RANGE = (0.02, 0.14)  # `open` from which the clips start to show, and reach full strength
SPREAD_RANGE = (0.93, 1.05)  # `width` (1 = neutral) from pursed to fully spread
ROUND_FULL = 0.3           # `round` of fully rounded lips


def _clip(x: float) -> float:
    return 0.0 if not math.isfinite(x) else min(1.0, max(0.0, x))


def _ramp(x: float, lo_hi: tuple[float, float]) -> float:
    lo, hi = lo_hi
    return _clip((x - lo) / (hi - lo))


def vowel_weights(scalars: dict[str, float]) -> dict[str, float]:
    """Blend the five vowel clips from a frame's `open`, `width` and `round` scalars.

    The vowel shapes nearest the mouth (in opening/spread/rounding space) share the weight,
    and the total follows how far the mouth is open, so a closed mouth sends zeros.
    """
    opening = _clip(scalars.get("open", 0.0) / OPEN_WIDE)
    spread = _ramp(scalars.get("width", 1.0), SPREAD_RANGE)
    rounding = _clip(scalars.get("round", 0.0) / ROUND_FULL)
    score = {v: -SHARPNESS * ((opening - po) ** 2 + (spread - ps) ** 2 + (rounding - pr) ** 2)
             for v, (po, ps, pr) in PROTOTYPES.items()}
    top = max(score.values())
    expo = {v: math.exp(x - top) for v, x in score.items()}
    total = sum(expo.values())
    amount = _ramp(scalars.get("open", 0.0), OPEN_RANGE)
    return {v: round(amount * expo[v] / total, 4) for v in VOWELS}


def parse_target(text: str) -> tuple[str, int]:
    """`text` as `HOST:PORT` (IPv6 as `[::1]:39539`) → (host, port), refusing anything else."""
    host, sep, port = text.rpartition(":")
    host = host.strip("[]")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise PictoonError(f"--osc {text!r}: expected HOST:PORT, e.g. 127.0.0.1:39539")
    return host, int(port)


class VmcSender:
    """Send each lip frame's vowel blendshapes (and, with `life`, blinks and the head) to one
    VMC receiver."""

    def __init__(self, target: str, life: Life | None = None):
        host, port = parse_target(target)
        try:
            family, _, _, _, addr = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)[0]
        except socket.gaierror as exc:
            raise PictoonError(f"--osc {target!r}: cannot resolve {host}: {exc}") from None
        self.addr = addr
        self.sock = socket.socket(family, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sent = self.failed = 0
        self.life = life

    @staticmethod
    def packet(weights: dict[str, float], life: LifeState | None = None) -> bytes:
        """One VMC bundle: the blend shape `weights` by name, and with `life` its blinks and the
        head bone's rotation, then Apply."""
        bundle = OscBundleBuilder(IMMEDIATELY)
        if life is not None:
            weights = {**weights, **life.vmc_blendshapes()}
            msg = OscMessageBuilder("/VMC/Ext/Bone/Pos")
            msg.add_arg("Head", "s")
            for value in (0.0, 0.0, 0.0, *life.head_quaternion()):
                msg.add_arg(float(value), "f")
            bundle.add_content(msg.build())
        for name, value in weights.items():
            msg = OscMessageBuilder("/VMC/Ext/Blend/Val")
            msg.add_arg(name, "s")
            msg.add_arg(float(value), "f")
            bundle.add_content(msg.build())
        bundle.add_content(OscMessageBuilder("/VMC/Ext/Blend/Apply").build())
        return bundle.build().dgram

    def send(self, scalars: dict[str, float], t: float = 0.0) -> None:
        """Send one frame's clips, from the lip frame's `scalars`; `t` is its stream time (life's
        clock)."""
        state = None
        if self.life is not None:
            self.life.feed(t, scalars)
            state = self.life.at(t)
        try:
            self.sock.sendto(self.packet(vowel_weights(scalars), state), self.addr)
            self.sent += 1
        except OSError as exc:  # e.g. no route, or a full socket buffer: skip this frame
            self.failed += 1
            if self.failed == 1 or self.failed % 1000 == 0:
                event(logging.WARNING, "osc send failed", target=self.addr, error=str(exc),
                      failed=self.failed)

    def close(self) -> None:
        """Close the UDP socket."""
        self.sock.close()
