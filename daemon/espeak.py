"""Speech with phoneme timings from espeak-ng's C library (through ctypes).

`speak(text, voice, rate, pitch, range_)` returns the waveform and each phoneme's mnemonic with
its start sample, as espeak's synthesis callback reports them (phoneme events). The library is
a process-wide singleton whose state carries from one utterance to the next (the same request
twice gives slightly different samples), so `speak_fresh` speaks each request in a new process
that has never spoken: the same requests always give the same corpus.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import multiprocessing
import threading
from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from pictoon.protocol.errors import PictoonError

_EVENT_END_LIST, _EVENT_PHONEME, _EVENT_SAMPLERATE = 0, 7, 8
_SYNCHRONOUS = 2
_INIT_PHONEME_EVENTS = 0x0001
_CHARS_UTF8, _ENDPAUSE = 1, 0x1000
_RATE, _VOLUME, _PITCH, _RANGE = 1, 2, 3, 4
_POS_CHARACTER = 1


class _Id(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p),
                ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
                ("text_position", ctypes.c_int), ("length", ctypes.c_int),
                ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", _Id)]


_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                             ctypes.POINTER(_Event))


@dataclass
class Utterance:
    """Speech from espeak-ng: float32 mono samples in [-1, 1] at `rate` Hz and the phonemes with the
    sample each starts at."""

    audio: np.ndarray  # float32 mono in [-1, 1]
    rate: int
    phonemes: list[tuple[str, int]]  # (espeak mnemonic, start sample), in order


class _Engine:
    def __init__(self) -> None:
        name = ctypes.util.find_library("espeak-ng") or "libespeak-ng.so.1"
        try:
            self.lib = ctypes.CDLL(name)
        except OSError:
            raise PictoonError("espeak-ng's library (libespeak-ng1) is not installed") from None
        self.rate = self.lib.espeak_Initialize(_SYNCHRONOUS, 200, None, _INIT_PHONEME_EVENTS)
        if self.rate <= 0:
            raise PictoonError("espeak-ng failed to start (is espeak-ng-data installed?)")
        self.lib.espeak_Synth.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_uint,
                                          ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
                                          ctypes.c_void_p, ctypes.c_void_p]
        self.lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
        self.chunks: list[np.ndarray] = []
        self.events: list[tuple[str, int]] = []
        self.callback = _CALLBACK(self._on_audio)  # keep a reference: C holds the pointer
        self.lib.espeak_SetSynthCallback(self.callback)
        self.lock = threading.Lock()

    def _on_audio(self, wav, n, events) -> int:
        if n > 0:
            self.chunks.append(np.ctypeslib.as_array(wav, shape=(n,)).copy())
        i = 0
        while events[i].type != _EVENT_END_LIST:
            e = events[i]
            if e.type == _EVENT_PHONEME:
                self.events.append((e.id.string.decode("ascii", "replace"), int(e.sample)))
            i += 1
        return 0

    def speak(self, text: str, voice: str, rate: int, pitch: int, range_: int) -> Utterance:
        with self.lock:
            if self.lib.espeak_SetVoiceByName(voice.encode()) != 0:
                raise PictoonError(f"espeak-ng has no voice {voice!r}")
            for param, value in ((_RATE, rate), (_PITCH, pitch), (_RANGE, range_),
                                 (_VOLUME, 100)):
                self.lib.espeak_SetParameter(param, int(value), 0)
            self.chunks, self.events = [], []
            raw = text.encode("utf-8") + b"\0"
            err = self.lib.espeak_Synth(raw, len(raw), 0, _POS_CHARACTER, 0,
                                        _CHARS_UTF8 | _ENDPAUSE, None, None)
            if err != 0:
                raise PictoonError(f"espeak-ng could not speak (error {err})")
            audio = (np.concatenate(self.chunks) if self.chunks else np.zeros(0, np.int16))
            return Utterance(audio.astype(np.float32) / 32768.0, self.rate, self.events)


_engine: _Engine | None = None


def speak(text: str, voice: str = "en", rate: int = 175, pitch: int = 50,
          range_: int = 50) -> Utterance:
    """Synthesise `text` with the espeak-ng `voice` ("en", "de+f3", …) at `rate` words a minute,
    `pitch` and pitch range `range_` 0–100."""
    global _engine
    if _engine is None:
        _engine = _Engine()
    return _engine.speak(text, voice, rate, pitch, range_)


@dataclass(frozen=True)
class Request:
    """What to speak (`text`) and how (voice, words a minute, pitch and its range, as espeak-ng
    takes them), for `speak_fresh` to hand to its worker processes."""

    text: str
    voice: str = "en"
    rate: int = 175
    pitch: int = 50
    range_: int = 50


def _speak_request(r: Request) -> Utterance:
    return speak(r.text, r.voice, r.rate, r.pitch, r.range_)


def speak_fresh(requests: Iterable[Request], processes: int = 2) -> Iterator[Utterance]:
    """Utterances for `requests`, in order, each from a fresh espeak-ng: one process per
    request, `processes` at a time, forked from multiprocessing's fork server (a clean,
    single-threaded process, so no lock held by one of our threads can hang a child)."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([__name__])
    with ctx.Pool(processes, maxtasksperchild=1) as pool:
        yield from pool.imap(_speak_request, list(requests))
