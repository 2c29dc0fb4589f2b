"""Face detection and the 68 iBUG landmarks, with dlib's trained models.

dlib's HOG frontal-face detector finds the face; its 68-point shape predictor (shipped by the
`face-recognition-models` package, trained on iBUG 300-W — non-commercial terms) places the
landmarks. Loading the 99 MB predictor takes a while, so a `LandmarkDetector` is made once and
reused (per photo, per video frame); `find_landmarks` keeps one for the process.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError
from pictoon.protocol.face import eye_centres, interocular

PASSES = ((640, 0), (640, 1), (640, 2))
"""Detector passes (long side the photo is scaled to, upsampling), tried until one finds a
face: HOG time grows with area, and most photos need only the first."""
FEATURES = np.r_[17:68]
"""Brows, eyes, nose and mouth: they must lie inside the photo to be drawn."""
MIN_INTEROCULAR = 12.0
"""Eye centres closer than this many pixels: too few pixels to draw a face from."""


class FaceError(PictoonError):
    """No usable face in the photo (none found, too small, cut by the border...)."""


class NoFaceError(FaceError):
    """The detector found no frontal face."""


@dataclass(frozen=True)
class Face:
    """One detected face: 68 landmarks (x, y pixels, iBUG order), its box, faces in the photo."""

    points: np.ndarray
    box: tuple[float, float, float, float]  # left, top, right, bottom
    n_faces: int = 1

    @property
    def eye_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres of the image-left (36-41) and image-right (42-47) eyes."""
        return eye_centres(self.points)

    @property
    def interocular(self) -> float:
        return interocular(self.points)


def model_path(name: str = "shape_predictor_68_face_landmarks.dat") -> Path:
    """Path of a model file inside `face_recognition_models`, found without importing it
    (its `__init__` needs `pkg_resources`, which new setuptools no longer ships)."""
    spec = importlib.util.find_spec("face_recognition_models")
    if spec is None or not spec.submodule_search_locations:
        raise PictoonError("the face-recognition-models package is not installed "
                           "(pip install face-recognition-models)")
    for root in spec.submodule_search_locations:
        path = Path(root) / "models" / name
        if path.is_file():
            return path
    raise PictoonError(f"face-recognition-models has no models/{name}")


class LandmarkDetector:
    """dlib's face detector and 68-point predictor, loaded once; `find` per image."""

    def __init__(self):
        import dlib

        self._dlib = dlib
        self._detector = dlib.get_frontal_face_detector()
        self._predictor = dlib.shape_predictor(str(model_path()))

    def find_all(self, image: np.ndarray) -> list[Face]:
        """Every face in an RGB (or gray) uint8 image, largest first."""
        gray = _gray(image)
        boxes = self._detect(gray)
        faces = [Face(self._predict(gray, box), box, len(boxes)) for box in boxes]
        return sorted(faces, key=lambda f: -(f.box[2] - f.box[0]) * (f.box[3] - f.box[1]))

    def find(self, image: np.ndarray) -> Face:
        """The largest face (its `n_faces` says how many there were).

        Raises `NoFaceError` when there is none, and `FaceError` when the face is too small
        or cut by the image border (found again on the photo with a margin added).
        """
        faces = self.find_all(image)
        if not faces:
            self._find_cut(image)
            raise NoFaceError("no frontal face found in the photo (side views, faces smaller "
                              "than about 40 pixels and hidden eyes are not found)")
        face = faces[0]
        if face.interocular < MIN_INTEROCULAR:
            raise FaceError(f"the face is too small ({face.interocular:.0f} pixels between the eyes;"
                            f" at least {MIN_INTEROCULAR:.0f} are needed)")
        check_inside(face.points, np.asarray(image).shape)
        return face

    def _find_cut(self, image: np.ndarray) -> None:
        """Look for a face with a margin around the photo: found, it is cut by the border."""
        gray = _gray(image)
        pad = max(gray.shape) // 4
        padded = np.pad(gray, pad, mode="edge")
        boxes = self._detect(padded, passes=PASSES[:2])
        for box in boxes:
            points = self._predict(padded, box) - pad
            check_inside(points, gray.shape)

    def _detect(self, gray: np.ndarray, passes: tuple[tuple[int, int], ...] | None = None
                ) -> list[tuple[float, float, float, float]]:
        """Boxes in image pixels. The detector runs on a copy scaled to at most `side`
        pixels, first as is, then upsampled (faces under ~80 px) while it finds nothing."""
        h, w = gray.shape
        for side, upsample in passes or PASSES:
            scale = min(1.0, side / max(h, w))
            small = gray if scale == 1.0 else _resize(gray, scale)
            if upsample and max(small.shape) * 2 ** upsample > 2600:
                continue  # would be slow; the faces it could find are too small to draw
            rects = self._detector(small, upsample)
            if len(rects):
                return [(r.left() / scale, r.top() / scale, r.right() / scale, r.bottom() / scale)
                        for r in rects]
        return []

    def _predict(self, gray: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
        rect = self._dlib.rectangle(*(int(round(v)) for v in box))
        shape = self._predictor(gray, rect)
        return np.array([(p.x, p.y) for p in shape.parts()], dtype=np.float64)


@lru_cache(maxsize=1)
def default_detector() -> LandmarkDetector:
    """The process's shared detector (loaded on first use)."""
    return LandmarkDetector()


def find_landmarks(image: np.ndarray) -> Face:
    """The largest face in `image` with the shared detector; see `LandmarkDetector.find`."""
    return default_detector().find(image)


def check_inside(points: np.ndarray, shape: tuple[int, ...]) -> None:
    """Refuse a face whose brows, eyes, nose or mouth fall outside the photo."""
    h, w = shape[:2]
    p = np.asarray(points)[FEATURES]
    if ((p[:, 0] < 0) | (p[:, 1] < 0) | (p[:, 0] > w - 1) | (p[:, 1] > h - 1)).any():
        raise FaceError("the face is cut by the image border (part of the eyes, brows, nose or "
                        "mouth is outside the photo); use a photo showing the whole face")


def _gray(image: np.ndarray) -> np.ndarray:
    a = np.asarray(image)
    if a.ndim == 3:
        a = (a[..., :3].astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32))
    if a.dtype != np.uint8:
        a = np.clip(np.round(a), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(a)


def _resize(gray: np.ndarray, scale: float) -> np.ndarray:
    import cv2

    h, w = gray.shape
    return cv2.resize(gray, (max(1, round(w * scale)), max(1, round(h * scale))),
                      interpolation=cv2.INTER_AREA)
