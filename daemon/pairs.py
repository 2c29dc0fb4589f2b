"""Real paired speech: recordings with a tracked face per video frame → training pairs.

A *pairs folder* is laid out like the GRID corpus' speaker folders (`../shared/data/grid_s1`):

    audio/<clip>.flac | .wav | …   the clip's sound track (any rate, mono or not)
    landmarks.npz                  one array per clip (key = clip name): (frames, 68, 2) float
                                   pixels, iBUG/dlib numbering, NaN where no face was found;
                                   video frame i starts at i / fps seconds
    align/<clip>.align             optional word timings (`start end word`, 1/25000 s units)

`read_pairs_folder` checks all of it before anything is trained, so a bad folder fails with one
line naming the file and nothing is written. `recorded_pairs` turns recordings — from a folder
or from videos (`pictoon train-lips --video`) — into the (features, lips) pairs of `train`.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from pictoon.protocol.errors import PictoonError

from .audio import read_audio
from .features import FeatureBatch, FeatureConfig, FeatureStream
from .lipspace import canonical_track

AUDIO_SUFFIXES = (".flac", ".wav", ".ogg", ".mp3", ".m4a", ".mp4", ".mpg")
ALIGN_UNIT = 25000.0  # GRID's word timings count 1/25000 s


@dataclass
class Recording:
    """One clip: its audio, the 68 landmarks of each video frame (NaN where no face), and the
    speaker it belongs to (the lips are measured from each speaker's own rest mouth)."""

    name: str
    audio: np.ndarray
    rate: int
    faces: np.ndarray  # (frames, 68, 2)
    fps: float = 25.0
    speaker: str = ""
    words: list[tuple[float, float, str]] | None = None  # (start s, end s, word)

    @property
    def found(self) -> np.ndarray:
        """Whether each video frame's face was found, (frames,) bool: the rest carry NaNs."""
        return np.isfinite(self.faces).all(axis=(1, 2))


@dataclass
class Pair:
    """A training utterance reduced to what the audio model needs."""

    features: FeatureBatch
    lips: np.ndarray  # (frames, 20, 2), one per feature frame; NaN rows where no face
    name: str = ""

    def __len__(self) -> int:
        return len(self.lips)

    @property
    def tracked(self) -> np.ndarray:
        """The frames that have a lip to learn from (N,) bool."""
        return np.isfinite(self.lips).all(axis=(1, 2))


def read_pairs_folder(folder: str | Path, fps: float = 25.0,
                      progress: Callable[[Iterable, str, int], Iterable] | None = None,
                      ) -> list[Recording]:
    """Every clip of the pairs `folder` (video at `fps`), checked: PictoonError naming the file on
    the first missing audio, unreadable or mis-shaped landmark array, or clip shorter than a
    frame; `progress` wraps the reading in a bar."""
    folder = Path(folder)
    marks_path = folder / "landmarks.npz"
    if not folder.is_dir():
        raise PictoonError(f"{folder}: no such folder")
    if not marks_path.is_file():
        raise PictoonError(f"{marks_path}: missing (one landmark array per clip)")
    try:
        marks = np.load(marks_path, allow_pickle=False)
        names = sorted(marks.files)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise PictoonError(f"{marks_path}: not a NumPy archive ({exc})") from None
    if not names:
        raise PictoonError(f"{marks_path}: holds no clips")
    audio_files = {p.stem: p for p in sorted((folder / "audio").glob("*"))
                   if p.suffix.lower() in AUDIO_SUFFIXES}
    faces = {name: _checked_faces(marks, marks_path, name) for name in names}
    for name in names:  # every file is checked before the long work starts
        audio_path = audio_files.get(name)
        if audio_path is None:
            raise PictoonError(f"{folder / 'audio' / name}.flac: missing (landmarks.npz has "
                               f"clip {name!r})")
        _check_length(audio_path, len(faces[name]), fps)
    work: Iterable[str] = names
    if progress is not None:
        work = progress(names, "reading clips", len(names))
    out = []
    for name in work:
        audio, rate = read_audio(audio_files[name])
        if len(audio) < rate / fps:
            raise PictoonError(f"{audio_files[name]}: shorter than one {1000 / fps:.0f} ms frame")
        words = read_align(folder / "align" / f"{name}.align")
        out.append(Recording(name, audio, rate, faces[name], fps, speaker=folder.name,
                             words=words))
    return out


def _checked_faces(marks, marks_path: Path, name: str) -> np.ndarray:
    try:
        faces = np.asarray(marks[name], dtype=np.float64)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise PictoonError(f"{marks_path}: clip {name!r} unreadable ({exc})") from None
    if faces.ndim != 3 or faces.shape[1:] != (68, 2) or len(faces) < 1:
        raise PictoonError(f"{marks_path}: clip {name!r} has landmarks of shape "
                           f"{faces.shape}, expected (frames, 68, 2)")
    return faces


def _check_length(path: Path, frames: int, fps: float) -> None:
    """Refuse a clip shorter than one frame from the file's header, where libsndfile reads it
    (other formats are checked once decoded)."""
    import soundfile

    try:
        info = soundfile.info(str(path))
    except (soundfile.LibsndfileError, RuntimeError):
        return
    if info.frames < info.samplerate / fps:
        raise PictoonError(f"{path}: shorter than one {1000 / fps:.0f} ms frame")


def read_align(path: Path) -> list[tuple[float, float, str]] | None:
    """The GRID word timings (start s, end s, word) of the `.align` file at `path`, or None when the
    clip has none."""
    if not path.is_file():
        return None
    words = []
    for i, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        try:
            words.append((int(parts[0]) / ALIGN_UNIT, int(parts[1]) / ALIGN_UNIT, parts[2]))
        except (ValueError, IndexError):
            raise PictoonError(f"{path}:{i}: expected 'start end word'") from None
    return words


def canonical_lips(recordings: list[Recording]) -> list[np.ndarray]:
    """Each of `recordings`' canonical lips (frames, 20, 2), NaN where no face; measured from the
    rest mouth of each speaker over all of that speaker's clips."""
    out: list[np.ndarray] = [np.full((len(r.faces), 20, 2), np.nan) for r in recordings]
    for speaker in dict.fromkeys(r.speaker for r in recordings):
        idx = [i for i, r in enumerate(recordings) if r.speaker == speaker]
        found = [recordings[i].found for i in idx]
        faces = np.concatenate([recordings[i].faces[f] for i, f in zip(idx, found)])
        if len(faces) == 0:
            continue
        lips = canonical_track(faces)
        start = 0
        for i, f in zip(idx, found):
            out[i][f] = lips[start:start + f.sum()]
            start += f.sum()
    return out


def frame_lips(lips: np.ndarray, fps: float, n_frames: int, cfg: FeatureConfig,
               tempo: float = 1.0) -> np.ndarray:
    """The `lips` (frames, 20, 2) of a video at `fps` at each of `n_frames` 40 ms audio frames of
    `cfg`: video frame i covers [i, i+1) / fps, audio frame j covers [j, j+1) · frame; `tempo` >
    1 when the audio was played faster than recorded (an augmentation), so frame j shows the
    video at time j · frame · tempo. Linear between video frames; NaN past the video's end or
    next to a frame without a face."""
    t = (np.arange(n_frames) + 0.5) * cfg.frame * tempo * fps - 0.5
    i0 = np.floor(t).astype(int)
    frac = (t - i0)[:, None, None]
    inside = (i0 >= -1) & (i0 < len(lips))
    a = lips[np.clip(i0, 0, len(lips) - 1)]
    b = lips[np.clip(i0 + 1, 0, len(lips) - 1)]
    out = np.where(frac > 0, a + frac * (b - a), a)
    out[~inside] = np.nan
    return out


def recorded_pairs(recordings: list[Recording], cfg: FeatureConfig,
                   lips: list[np.ndarray] | None = None) -> list[Pair]:
    """The audio features (by `cfg`) of each of `recordings` per 40 ms frame beside the canonical
    lips of the video at that time (`lips`, default `canonical_lips`)."""
    lips = canonical_lips(recordings) if lips is None else lips
    out = []
    for rec, track in zip(recordings, lips):
        stream = FeatureStream(cfg, rec.rate)
        feats = stream.push(rec.audio)
        out.append(Pair(feats, frame_lips(track, rec.fps, len(feats), cfg), rec.name))
    return out


def split_names(names: Iterable[str], every: int = 10) -> tuple[list[str], list[str], list[str]]:
    """A fixed sentence-level split (train, calibration, test) of clip `names`: of every `every`
    clips, one is kept for calibrating the trained model and one for testing it."""
    names = sorted(names)
    calibration = set(names[every - 1::every])
    test = set(names[every // 2 - 1::every]) - calibration
    train = [n for n in names if n not in calibration and n not in test]
    return train, [n for n in names if n in calibration], [n for n in names if n in test]
