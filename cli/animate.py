"""The paper's cartoon animation sequence, offline: a cartoon, a voice and expression keys in,
a talking video out.

Audio → the lip model's 40 ms frames (the same streaming processor the daemon runs) → the
renderer's mouth motion → per video frame: base cartoon → expression key frames (a `Timeline`)
→ life's blinks and brows (`protocol/life.py`, fed the lip frames' scalars) → the lip frame
laid onto the resulting mouth → life's head motion (`render.pose.Pose`) → pixels → MP4 (H.264
with the input audio as AAC), GIF or PNG frames.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from pictoon.editor.expressions import Timeline
from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.life import Life, LifeState
from pictoon.protocol.wire import FRAME_SECONDS
from pictoon.render.sinks import GifSink, PngSink, VideoSink

VIDEO = (".mp4", ".mkv", ".mov")


@dataclass
class LipTrack:
    """Canonical lips of a recording, one every 40 ms from time 0, their named scalars (the
    voice and prosody life follows), and the recording's length."""

    times: np.ndarray
    points: np.ndarray  # (n, 20, 2)
    duration: float
    scalars: list[dict[str, float]] | None = None


def lip_track(audio: str | os.PathLike, model_path: str | os.PathLike | None = None) -> LipTrack:
    """The lip track of the sound file `audio` (any format ffmpeg reads) by the lip model at
    `model_path` (default: the shipped one)."""
    from pictoon.daemon.audio import read_audio
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    samples, rate = read_audio(Path(audio))
    sync = LipSync(LipModel.load(model_path), rate)
    frames = sync.push(samples) + sync.flush()
    if not frames:
        raise PictoonError(f"{audio}: too short for one lip frame")
    return LipTrack(np.array([f.t for f in frames]), np.stack([f.points for f in frames]),
                    len(samples) / rate, [dict(f.scalars) for f in frames])


def make_sink(out: str | os.PathLike, size: tuple[int, int], fps: float, audio):
    """The sink the output name `out` asks for: a video (muxed with the sound file `audio`), a GIF,
    or a folder of PNG frames, of `size` (W, H) at `fps`."""
    low = str(out).lower()
    if low.endswith(VIDEO):
        return VideoSink(Path(out), size, fps, audio)
    if low.endswith(".gif"):
        return GifSink(out, fps)
    if Path(out).suffix and not Path(out).is_dir():
        raise PictoonError(f"{out}: write a video (.mp4, .mkv, .mov), a .gif or a folder for PNGs")
    return PngSink(out)


def animate(cartoon: Cartoon, audio: str | os.PathLike, out: str | os.PathLike,
            timeline: Timeline | None = None, size: tuple[int, int] | int | None = None,
            fps: float = 25.0, strokes: str = "ink", theme: str = "paper",
            model: str | os.PathLike | None = None, track: LipTrack | None = None,
            progress: bool = True, life: Life | None = None,
            watch: Callable[[float, Cartoon, LifeState | None], None] | None = None) -> int:
    """Render `cartoon` talking for the whole sound file `audio` into `out` (`make_sink`: a video
    with the sound, a GIF or PNG frames); returns the number of frames.

    `timeline` adds expressions over time, `life` blinks and head motion; `size`, `fps`, the look
    `strokes` and `theme` shape the picture. The lips come from `track` if given, else from the lip
    model at `model` (default: the shipped one); `progress` shows a bar. `watch(t, cartoon, state)`
    sees each frame's posed cartoon and life state (for measuring)."""
    from tqdm import tqdm

    from pictoon.render import Renderer, output_size
    from pictoon.render.lips import LipMotion
    from pictoon.render.pose import Pose

    if not (math.isfinite(fps) and 1 <= fps <= 120):
        raise PictoonError(f"--fps: expected 1..120, got {fps:g}")
    track = track or lip_track(audio, model)
    size = output_size(cartoon, size)
    pose = Pose(cartoon, timeline, life=life)
    motion = LipMotion()
    # Each lip frame is fed one frame early, so the mouth has finished gliding to it at its
    # own time: video frame k at k/fps shows the lip of the audio under it.
    feed = track.times - FRAME_SECONDS
    count = max(1, math.ceil(track.duration * fps - 1e-6))
    fed = 0
    with Renderer(size, strokes, theme) as renderer, make_sink(out, size, fps, audio) as sink:
        for k in tqdm(range(count), desc="animate", unit="frame", disable=not progress,
                      leave=False):
            t = k / fps
            while fed < len(feed) and feed[fed] <= t + 1e-9:
                motion.push(track.points[fed], feed[fed])
                if track.scalars is not None:
                    pose.feed(feed[fed], track.scalars[fed])
                fed += 1
            posed = pose.pose(t, motion.at(t))
            if watch is not None:
                watch(t, posed, pose.state)
            sink.write(renderer.render(posed))
    return count
