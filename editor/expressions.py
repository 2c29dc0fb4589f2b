"""Expressions over time: key frames with smooth ramps, for the animator and the live renderer.

Both are the renderer's *expressions hook*, a callable `(cartoon, t) -> cartoon` it runs on the
base cartoon each frame before the lip frame is laid onto the resulting mouth — so the lips
move within a smiling mouth instead of fighting it.

- `Timeline`: fixed key frames, `smile:0.8@0-2.5` = smile at saliency 0.8 from 0 s to 2.5 s,
  easing in and out over `ramp` seconds.
- `LiveExpressions`: a palette the live renderer switches between (keys 1-9, or a control
  message); each switch ramps the old expression out and the new one in.

A key frame may also be a saved cartoon (an edit of the same face): it acts as a change
template of every part it changed, so edited cartoons serve as animation key frames.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.geometry import smoothstep
from pictoon.protocol.life import Life

from .templates import (
    Template,
    TemplateError,
    apply_all,
    builtin_dir,
    check_saliency,
    find_template,
    library,
    load_template,
    template_from_edit,
)

DEFAULT_RAMP = 0.35  # seconds


@dataclass
class Key:
    """One expression key frame: a template at a saliency from `start` to `end` seconds."""

    template: Template
    saliency: float
    start: float
    end: float
    ramp: float = DEFAULT_RAMP

    def weight(self, t: float) -> float:
        """0 outside the key, 1 inside, easing over `ramp` at each end (shorter keys ramp
        over half their length)."""
        ramp = min(self.ramp, (self.end - self.start) / 2)
        if ramp <= 0:
            return float(self.start <= t < self.end)
        return smoothstep((t - self.start) / ramp) * smoothstep((self.end - t) / ramp)


def key_template(spec: str, base: Cartoon, lib: dict[str, Template] | None = None) -> Template:
    """The template `spec` names in `lib` (default: the library), or a template file; a
    `*.toon.json` key frame becomes the change it made to `base`."""
    if spec.endswith(".toon.json"):
        from pictoon.protocol.cartoon import load
        return template_from_edit(base, load(spec), Path(spec).name.split(".")[0] or "key",
                                  "change")
    return find_template(spec, lib)


def parse_key(text: str, base: Cartoon, lib: dict[str, Template] | None = None,
              ramp: float = DEFAULT_RAMP) -> Key:
    """`text` as `NAME[:SALIENCY]@START-END` (seconds) -> a Key ramping in and out over `ramp`
    seconds; NAME may be a template in `lib` or a key frame of `base`."""
    head, at, span = text.rpartition("@")
    if not at:
        raise TemplateError(f"--expr {text!r}: expected NAME[:SALIENCY]@START-END")
    try:
        start, end = (float(v) for v in span.split("-", 1))
    except ValueError:
        raise TemplateError(f"--expr {text!r}: times must read START-END in seconds") from None
    if not (math.isfinite(start) and math.isfinite(end) and 0 <= start < end):
        raise TemplateError(f"--expr {text!r}: need 0 <= START < END")
    name, colon, value = head.rpartition(":") if ":" in head else (head, "", "1")
    try:
        saliency = check_saliency(float(value))
    except ValueError:
        raise TemplateError(f"--expr {text!r}: saliency {value!r} is not a number") from None
    return Key(key_template(name, base, lib), saliency, start, end, ramp)


@dataclass
class Timeline:
    """Expression key frames over time: the animator's expressions hook."""

    keys: list[Key] = field(default_factory=list)

    def uses(self, t: float) -> list[tuple[Template, float]]:
        """The (template, saliency) pairs in effect at time `t` (seconds), each key's saliency times
        its ramp weight; keys at weight 0 are left out."""
        out = []
        for k in self.keys:
            w = k.weight(t)
            if w > 0:
                out.append((k.template, k.saliency * w))
        return out

    def __call__(self, cartoon: Cartoon, t: float) -> Cartoon:
        return apply_all(cartoon, self.uses(t))


class LiveExpressions:
    """A palette of expressions switched live, each switch a ramp (thread-safe).

    `select(i)` ramps to palette entry i (0 = neutral, 1..9 = the templates) while whatever
    was showing ramps out, so a switch in the middle of a ramp stays smooth; `select_name`
    does the same by template name at any saliency (what a control message asks for). As a
    hook it runs on its own clock (`time.monotonic` unless given), not the frame time.
    """

    def __init__(self, palette: list[Template], ramp: float = DEFAULT_RAMP,
                 clock=time.monotonic):
        self.palette = list(palette)
        self.ramp = ramp
        self.clock = clock
        self._lock = threading.Lock()
        self._target: tuple[Template, float] | None = None
        self._leaving: list[tuple[Template, float]] = []
        self._since = -math.inf

    def select(self, index: int, saliency: float = 1.0) -> None:
        """Ramp to palette entry `index` (0 neutral, 1..9 the templates) at `saliency`; an index
        past the palette does nothing."""
        if index == 0:
            self._switch(None)
        elif 1 <= index <= len(self.palette):
            self._switch((self.palette[index - 1], check_saliency(saliency)))

    def select_name(self, name: str, saliency: float = 1.0) -> None:
        """Ramp to the template `name` at `saliency` (neutral for '' or 'neutral')."""
        if name in ("", "neutral", "none"):
            self._switch(None)
            return
        mine = {p.name: p for p in self.palette}
        self._switch((mine.get(name) or find_template(name), check_saliency(saliency)))

    def _switch(self, target: tuple[Template, float] | None) -> None:
        with self._lock:
            t = self.clock()
            self._leaving = self._uses_locked(t)
            self._target, self._since = target, t

    def _uses_locked(self, t: float) -> list[tuple[Template, float]]:
        w = smoothstep((t - self._since) / self.ramp) if self.ramp > 0 else 1.0
        out = [(tp, s * (1.0 - w)) for tp, s in self._leaving if w < 1.0]
        if self._target is not None:
            out.append((self._target[0], self._target[1] * w))
        return [(tp, s) for tp, s in out if s > 0]

    def uses(self) -> list[tuple[Template, float]]:
        """The (template, saliency) pairs showing now on the hook's clock: the chosen one ramping
        in, the ones left ramping out."""
        with self._lock:
            return self._uses_locked(self.clock())

    def __call__(self, cartoon: Cartoon, t: float | None = None) -> Cartoon:
        return apply_all(cartoon, self.uses())


class CueListener:
    """A PULL socket bound at `endpoint` that turns expression cues into `select_name` calls
    on a `LiveExpressions`, on its own thread; bad messages are logged and dropped."""

    def __init__(self, live: LiveExpressions, endpoint: str):
        import zmq

        from pictoon.protocol.client import bound_socket

        self.live, self.endpoint = live, endpoint
        self.socket = bound_socket(zmq.PULL, endpoint)
        self.received = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="expression-cues", daemon=True)
        self._thread.start()

    @property
    def bound_endpoint(self) -> str:
        """The endpoint the socket is bound at (with the port the system chose for `tcp://*:0`)."""
        import zmq
        return self.socket.getsockopt_string(zmq.LAST_ENDPOINT)

    def _run(self) -> None:
        import logging

        import zmq

        from pictoon.protocol.errors import PictoonError
        from pictoon.protocol.wire import ExpressionCue, decode

        log = logging.getLogger("pictoon.editor")
        poller = zmq.Poller()
        poller.register(self.socket, zmq.POLLIN)
        while not self._stop.is_set():
            if not poller.poll(100):
                continue
            try:
                cue = decode(self.socket.recv(zmq.NOBLOCK))
                if not isinstance(cue, ExpressionCue):
                    raise PictoonError(f"not an expression cue: {type(cue).__name__}")
                self.live.select_name(cue.name, cue.saliency)
                self.received += 1
                log.info("expression %s at %.2f", cue.name or "neutral", cue.saliency)
            except zmq.Again:
                continue
            except PictoonError as exc:
                log.warning("ignored a control message: %s", exc)

    def close(self) -> None:
        """Stop the listening thread and close the socket."""
        self._stop.set()
        self._thread.join(2)
        self.socket.close()


def live_palette(names: str | None, control: str | None, ramp: float = DEFAULT_RAMP
                 ) -> tuple[LiveExpressions | None, CueListener | None]:
    """The live renderers' palette: templates named comma-separated in `names` on keys 1-9, switched
    in `ramp` seconds, and a cue socket bound at `control` (None: none); (None, None) when
    neither is asked."""
    if not (names or control):
        return None, None
    lib = library()
    palette = [find_template(n.strip(), lib) for n in (names or "").split(",") if n.strip()]
    live = LiveExpressions(palette, ramp=max(ramp, 0.0))
    return live, CueListener(live, control) if control else None


def send_cue(endpoint: str, name: str, saliency: float = 1.0, timeout: float = 2.0) -> None:
    """Tell the live renderer listening at `endpoint` to ease to expression `name` at
    `saliency`; a `PictoonError` when the cue cannot be sent within `timeout` seconds."""
    import zmq

    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.wire import ExpressionCue, encode_expression

    sock: zmq.Socket = zmq.Context.instance().socket(zmq.PUSH)
    sock.setsockopt(zmq.LINGER, int(timeout * 1000))
    sock.setsockopt(zmq.SNDTIMEO, int(timeout * 1000))
    try:
        sock.connect(endpoint)
        sock.send(encode_expression(ExpressionCue(name, check_saliency(saliency))))
    except zmq.ZMQError as exc:
        raise PictoonError(f"cannot send to {endpoint}: {exc}") from None
    finally:
        sock.close()


def life_template(name: str) -> Template:
    """The template `name` of those life moves the face with (`data/life/`, made by
    `tools/build_templates.py`)."""
    return load_template(builtin_dir().parent / "life" / f"{name}.json")


def make_life(seed: int = 0, still: bool = False) -> Life | None:
    """Life for the moving outputs (`protocol/life.py`), its randomness from `seed`: blinks shut the
    eyes with the `blink` template (the wink's lids on both eyes), the brows rise with
    `brows_up`; None when `still`."""
    if still:
        return None
    return Life(seed, shut=life_template("blink").apply,
                raise_brows=life_template("brows_up").apply)
