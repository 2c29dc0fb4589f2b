"""Where frames go: PNG files, an animated GIF, an MP4 through ffmpeg, raw RGB on a pipe, a
virtual camera.

Every sink takes (H, W, 3) uint8 RGB frames with `write` and finishes with `close`; files
appear atomically (a reader never sees half a PNG or a video without its index).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import cv2
import numpy as np

from pictoon.protocol.atomic import atomic_path, write_atomic
from pictoon.protocol.errors import PictoonError

if TYPE_CHECKING:
    from PIL import Image


def png_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 3) RGB or (H, W) grey uint8 image as PNG bytes (the project's one encoder)."""
    image = np.ascontiguousarray(image if image.ndim == 2 else image[..., ::-1])
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise PictoonError(f"cannot encode a {image.shape} image as PNG")
    return data.tobytes()


def save_png(image: np.ndarray, path: str | os.PathLike) -> None:
    """Write `image`, (H, W, 3) RGB or (H, W) grey uint8, to a PNG file at `path`, atomically."""
    write_atomic(path, png_bytes(image))


class Sink:
    """Where rendered frames go: `write` each (H, W, 3) uint8 RGB frame in order, then `close` (or
    `abort` on an error, which leaves no file)."""

    def write(self, image: np.ndarray) -> None:
        """Take one frame `image` (H, W, 3) uint8 RGB."""
        raise NotImplementedError

    def close(self) -> None:
        """Finish: files appear (atomically) only now."""
        pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None or issubclass(exc_type, KeyboardInterrupt):
            self.close()
        else:
            self.abort()

    def abort(self) -> None:
        """Give up after an error: leave no half-made output behind."""
        self.close()


class PngSink(Sink):
    """`frame_00000.png`, `frame_00001.png`, ... in a folder."""

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PictoonError(f"cannot make folder {folder}: {exc.strerror}") from None
        self.count = 0

    def write(self, image: np.ndarray) -> None:
        """Write `image` (H, W, 3) uint8 RGB as the next numbered PNG."""
        save_png(image, self.folder / f"frame_{self.count:05d}.png")
        self.count += 1


def ffmpeg() -> str:
    """The ffmpeg executable's path; a `PictoonError` when ffmpeg is not installed."""
    exe = shutil.which("ffmpeg")
    if exe is None:
        raise PictoonError("ffmpeg is not installed (needed for video output)")
    return exe


class GifSink(Sink):
    """Frames into an animated GIF, written atomically when closed."""

    def __init__(self, path: str | os.PathLike, fps: float):
        self.path, self.fps = Path(path), fps
        self.frames: list[Image.Image] = []

    def write(self, image: np.ndarray) -> None:
        """Keep `image` (H, W, 3) uint8 RGB as the next GIF frame (64 colours)."""
        from PIL import Image
        self.frames.append(Image.fromarray(image).convert("P", palette=Image.Palette.ADAPTIVE,
                                                          colors=64))

    def close(self) -> None:
        """Write the kept frames as a looping GIF, atomically (nothing when there are none)."""
        if not self.frames:
            return
        with atomic_path(self.path) as tmp:
            self.frames[0].save(tmp, format="GIF", save_all=True, append_images=self.frames[1:],
                                duration=round(1000 / self.fps), loop=0, disposal=1)

    def abort(self) -> None:
        """Drop the kept frames: no file is written."""
        self.frames = []


class VideoSink(Sink):
    """An H.264 MP4 through ffmpeg; with `audio`, muxed with that sound file at `audio_offset`
    seconds (the video time at which the sound's time 0 falls)."""

    def __init__(self, path: str | os.PathLike, size: tuple[int, int], fps: float,
                 audio: str | os.PathLike | None = None):
        self.path, self.size, self.fps, self.audio = Path(path), size, fps, audio
        self.audio_offset = 0.0
        if audio is not None and not Path(audio).is_file():
            raise PictoonError(f"--audio: no such file {audio}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._video = self.path.with_name(f".{self.path.name}.{os.getpid()}.video.mp4")
        w, h = size
        self._proc = subprocess.Popen(
            [ffmpeg(), "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
             "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-",
             "-vf", "crop=floor(iw/2)*2:floor(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast",
             "-pix_fmt", "yuv420p", "-movflags", "+faststart", str(self._video)],
            stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        assert self._proc.stdin is not None and self._proc.stderr is not None  # piped just above
        self._stdin, self._stderr = self._proc.stdin, self._proc.stderr
        self.count = 0

    def write(self, image: np.ndarray) -> None:
        """Pipe `image` (H, W, 3) uint8 RGB to ffmpeg; a `PictoonError` with ffmpeg's last message
        if it has stopped."""
        try:
            self._stdin.write(np.ascontiguousarray(image).tobytes())
        except BrokenPipeError:
            self._fail()
        self.count += 1

    def _fail(self) -> None:
        err = self._stderr.read().decode(errors="replace").strip().splitlines()
        self._video.unlink(missing_ok=True)
        raise PictoonError(f"ffmpeg failed: {err[-1] if err else 'no message'}")

    def close(self) -> None:
        """Finish the video (and mux the audio, if any) into the target path, atomically."""
        if self._stdin.closed:
            return
        self._stdin.close()
        if self._proc.wait() != 0:
            self._fail()
        try:
            with atomic_path(self.path) as tmp:
                if self.audio is None:
                    os.replace(self._video, tmp)
                else:
                    self._mux(tmp)
        finally:
            self._video.unlink(missing_ok=True)

    def _mux(self, out: Path) -> None:
        offset = ["-itsoffset", f"{self.audio_offset:.3f}"] if self.audio_offset > 0 else []
        trim = ["-ss", f"{-self.audio_offset:.3f}"] if self.audio_offset < 0 else []
        run = subprocess.run(
            [ffmpeg(), "-hide_banner", "-loglevel", "error", "-y", "-i", str(self._video),
             *offset, *trim, "-i", str(self.audio), "-map", "0:v", "-map", "1:a", "-c:v", "copy",
             "-c:a", "aac", "-movflags", "+faststart", str(out)],
            capture_output=True)
        if run.returncode != 0:
            lines = run.stderr.decode(errors="replace").strip().splitlines()
            raise PictoonError(f"ffmpeg could not add {self.audio}: {lines[-1] if lines else '?'}")

    def abort(self) -> None:
        """Stop ffmpeg and remove the half-made video."""
        if not self._stdin.closed:
            self._stdin.close()
        self._proc.kill()
        self._proc.wait()
        self._video.unlink(missing_ok=True)


class RawSink(Sink):
    """Raw RGB24 frames, back to back, on a stream (stdout for `--rawvideo -`)."""

    def __init__(self, stream: BinaryIO | None = None):
        self.stream = stream or sys.stdout.buffer
        self.count = 0

    def write(self, image: np.ndarray) -> None:
        """Write `image` (H, W, 3) uint8 RGB to the stream as raw bytes (rgb24)."""
        self.stream.write(np.ascontiguousarray(image).tobytes())
        self.stream.flush()
        self.count += 1


class CameraSink(Sink):
    """A virtual webcam through pyvirtualcam (v4l2loopback on Linux), for video calls."""

    def __init__(self, size: tuple[int, int], fps: float, device: str | None = None):
        try:
            import pyvirtualcam
        except ImportError:
            raise PictoonError("--virtual-cam needs pyvirtualcam: "
                               "pip install 'pictoon[virtualcam]'") from None
        try:
            self.cam = pyvirtualcam.Camera(width=size[0], height=size[1], fps=fps, device=device)
        except RuntimeError as exc:
            raise PictoonError(f"no virtual camera: {exc}") from None
        self.device = self.cam.device
        self.count = 0

    def write(self, image: np.ndarray) -> None:
        """Send `image` (H, W, 3) uint8 RGB to the virtual camera."""
        self.cam.send(np.ascontiguousarray(image))
        self.count += 1

    def close(self) -> None:
        """Close the virtual camera."""
        self.cam.close()
