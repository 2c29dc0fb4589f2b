"""Real mouths → canonical lip frames: from tracked 68-point faces to the model's lip vectors.

Each frame's face is brought onto `MEAN_FACE` by the similarity that best fits its stable points
(eye corners and nose), which removes head motion and scale; the lips are then measured from the
speaker's own rest mouth (the median of the track's most closed frames) and laid on
`NEUTRAL_LIP`, so a track from any face gives deformations that any cartoon can wear.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError
from pictoon.protocol.mouth import (
    INNER_LOWER,
    INNER_UPPER,
    LEFT_CORNER,
    MEAN_FACE,
    NEUTRAL_LIP,
    RIGHT_CORNER,
    MouthFrame,
)

STABLE = np.r_[27:31, 31:36, 36:48]  # nose bridge, nostrils, eye corners
LIPS = slice(48, 68)


def align_faces(faces: np.ndarray) -> np.ndarray:
    """(N, 68, 2) faces → the same faces in MEAN_FACE's frame (least-squares similarity on the
    stable points, solved in complex numbers: z ↦ a·z + b)."""
    faces = np.asarray(faces, dtype=np.float64)
    if faces.ndim != 3 or faces.shape[1:] != (68, 2):
        raise PictoonError(f"face tracks must be (frames, 68, 2), got {faces.shape}")
    z = faces[..., 0] + 1j * faces[..., 1]
    w = MEAN_FACE[:, 0] + 1j * MEAN_FACE[:, 1]
    zs, ws = z[:, STABLE], w[STABLE]
    zc, wc = zs - zs.mean(axis=1, keepdims=True), ws - ws.mean()
    a = (np.conj(zc) * wc).sum(axis=1) / np.maximum((np.abs(zc) ** 2).sum(axis=1), 1e-12)
    out = a[:, None] * (z - zs.mean(axis=1, keepdims=True)) + ws.mean()
    return np.stack((out.real, out.imag), axis=-1)


def inner_gap(lips: np.ndarray) -> np.ndarray:
    """Mean inner-lip gap per frame (N, 20, 2) → (N,), in the lips' units."""
    lips = np.asarray(lips)
    return (lips[:, list(INNER_LOWER), 1] - lips[:, list(INNER_UPPER), 1]).mean(axis=1)


def _measure_map() -> np.ndarray:
    """Flattened lips (40 numbers) → (mean inner gap, corner-to-corner x, y): the linear part
    of the measures, so a stream can fold it into the product that makes the lips."""
    m = np.zeros((2 * (LIPS.stop - LIPS.start), 3))
    for lower, upper in zip(INNER_LOWER, INNER_UPPER):
        m[2 * lower + 1, 0] += 1.0 / len(INNER_LOWER)
        m[2 * upper + 1, 0] -= 1.0 / len(INNER_UPPER)
    m[2 * RIGHT_CORNER:2 * RIGHT_CORNER + 2, 1:] += np.eye(2)
    m[2 * LEFT_CORNER:2 * LEFT_CORNER + 2, 1:] -= np.eye(2)
    return m


MEASURE_MAP = _measure_map()


def lip_measures(lips: np.ndarray) -> dict[str, np.ndarray]:
    """`protocol.mouth.lip_scalars` for many lips at once (N, 20, 2) → arrays of open, width,
    round (the tests hold the two equal); the stream needs it per batch, not per frame."""
    lips = np.asarray(lips, dtype=np.float64)
    return measures_of(lips.reshape(len(lips), -1) @ MEASURE_MAP)


ROUND_SPAN = 0.3  # width below neutral (1) at which `round` reaches 1 (protocol.mouth's rule)


def measures_of(linear: np.ndarray) -> dict[str, np.ndarray]:
    """Open, width, round from the lips' `MEASURE_MAP` values `linear` (N, 3): three arrays (N,)."""
    width = np.hypot(linear[:, 1], linear[:, 2])
    rounded = (1.0 - width) / ROUND_SPAN  # clipped to 0…1 by bare ufuncs (np.clip: dearer)
    return {"open": np.maximum(linear[:, 0], 0.0), "width": width,
            "round": np.minimum(np.maximum(rounded, 0.0, out=rounded), 1.0, out=rounded)}


def measures_one(gap: float, dx: float, dy: float) -> tuple[float, float, float]:
    """`measures_of` for one frame, in floats (the stream's step: no array calls):
    (open, width, round)."""
    width = math.hypot(dx, dy)
    return max(gap, 0.0), width, min(max((1.0 - width) / ROUND_SPAN, 0.0), 1.0)


def canonical_track(faces: np.ndarray, rest_fraction: float = 0.1) -> np.ndarray:
    """One speaker's landmark track `faces` (N, 68, 2) → canonical lips (N, 20, 2) around
    NEUTRAL_LIP; the rest mouth is measured over the `rest_fraction` most closed frames."""
    lips = align_faces(faces)[:, LIPS]
    gap = inner_gap(lips)
    closed = gap <= np.quantile(gap, rest_fraction)
    rest = np.median(lips[closed], axis=0)
    frame = MouthFrame.of(rest)
    return NEUTRAL_LIP + frame.to_canonical(lips) - frame.to_canonical(rest)


def load_tracks(path: str | Path) -> list[np.ndarray]:
    """The shared mouth-track archive at `path` (`points`, `clip_lengths`) → canonical lips (n, 20,
    2) per clip."""
    with np.load(path, allow_pickle=False) as z:
        points, lengths = z["points"].astype(np.float64), z["clip_lengths"]
    bounds = np.r_[0, np.cumsum(lengths)]
    return [canonical_track(points[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]


def tracked_opening(faces: np.ndarray) -> np.ndarray:
    """The mouth opening a video shows, (N, 68, 2) faces → (N,): `inner_gap` of the canonical
    track, NaN where no face was found (the rest mouth is measured on the found frames only, so
    a lost frame is a gap, not a closed mouth). This is the truth pictoon's `open` is scored on."""
    faces = np.asarray(faces, dtype=np.float64)
    if faces.ndim != 3 or faces.shape[1:] != (68, 2):
        raise PictoonError(f"face tracks must be (frames, 68, 2), got {faces.shape}")
    found = np.isfinite(faces).all(axis=(1, 2))
    out = np.full(len(faces), np.nan)
    if found.any():
        out[found] = inner_gap(canonical_track(faces[found]))
    return out


def lag0_r(predicted: np.ndarray, truth: np.ndarray) -> float:
    """Pearson r at lag 0 between `predicted` and `truth` (n,) over the leading frames both have and
    both are finite in (a video and its sound track rarely hold exactly the same number of 40 ms
    frames)."""
    n = min(len(predicted), len(truth))
    a, b = np.asarray(predicted[:n], dtype=np.float64), np.asarray(truth[:n], dtype=np.float64)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 or np.ptp(a[ok]) == 0 or np.ptp(b[ok]) == 0:
        return float("nan")
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


def read_landmarks(path: str | Path, key: str | None = None,
                   default_key: str | None = None) -> np.ndarray:
    """One landmark track (frames, 68, 2) from the `.npz` at `path`: the array `key`, else its only
    array, else (an archive of many, such as grid_s1's `landmarks.npz`, keyed by clip name) the
    array `default_key`. Every problem raises a PictoonError naming the file."""
    import zipfile

    path = Path(path)
    if not path.is_file():
        raise PictoonError(f"{path}: {'not a file' if path.exists() else 'no such file'}")
    try:
        z = np.load(path, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise ValueError("a bare .npy")
        with z:
            names = list(z.files)
            name = key or (names[0] if len(names) == 1 else default_key)
            if name is None:
                raise PictoonError(f"{path}: holds {len(names)} arrays; name one as "
                                   f"{path}:KEY")
            if name not in names:
                hint = "" if key else f"; name one as {path}:KEY"
                raise PictoonError(f"{path}: no array {name!r} (it holds {len(names)}: "
                                   f"{', '.join(names[:3])}{', ...' if len(names) > 3 else ''}"
                                   f"{hint})")
            faces = z[name]
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        # not an npz (text, a bare .npy), truncated, or pickled objects
        raise PictoonError(f"{path}: not a readable NumPy .npz archive of arrays") from None
    if faces.ndim != 3 or faces.shape[1:] != (68, 2) or not np.issubdtype(faces.dtype,
                                                                          np.number):
        raise PictoonError(f"{path}: array {name!r} has shape {faces.shape} ({faces.dtype}), "
                           "expected (frames, 68, 2) landmarks")
    return faces.astype(np.float64)
