"""Face detection and the 68 iBUG landmarks.

MediaPipe's BlazeFace (`blazeface.py`, milliseconds) finds the face; its box is mapped onto
the box dlib's HOG frontal-face detector would give (`BOX_FROM_EYES`), and dlib's 68-point
shape predictor (shipped by the `face-recognition-models` package, trained on iBUG 300-W —
non-commercial terms) places the landmarks in that box, its weights memory-mapped and its
cascade run in NumPy (`predictor.py`: dlib's own numbers, without dlib's half-second parse).
BlazeFace looks at the whole photo, then, for faces too small for that, in overlapping squares
of it (`blazeface.detect_tiled`). When it finds no frontal face (odd photos) dlib's HOG detector is built
(a third of a second) and asked, as before, so no photo that dlib finds is refused. A
`LandmarkDetector` is made once and reused (per photo, per video frame); `find_landmarks`
keeps one for the process.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from pictoon.protocol.face import eye_centres, interocular

from .errors import FaceError, NoFaceError
from .predictor import model_path  # noqa: F401  (where the models are: callers ask here)

BOX_FROM_EYES = (-0.006, 0.467, 2.294)
"""dlib's HOG box from BlazeFace's eye keypoints, in the face's frame and in eye distances:
the box centre's offset from the eyes' midpoint along the eye axis and across it (down the
face), and the box side. Fitted on the default style's 41 training portraits (never the test ones) by
`fit_box_map`: the mean of the HOG boxes so expressed (a box term or the mouth keypoint
did not fit the held-out boxes better; HOG's boxes come in scale steps of 1.2)."""
AGREEMENT = 0.25
"""BlazeFace's eye and nose-tip keypoints and the landmarks placed in its box must lie within
this many eye distances of each other (eye centres, landmark 30), or the face is left to
dlib's HOG detector. Two separately trained models agreeing means a face is there: on 355
real frontal faces (the training, unreviewed and glasses portraits; every third FS2K photo
flagged frontal) the largest gap was 0.20; scikit-image's cameraman (a profile behind a
camera, which HOG does not take for a face) gives 0.40, the predictor drawing a mean-like
face where there is none."""
PASSES = ((640, 0), (640, 1), (640, 2))
"""Detector passes (long side the photo is scaled to, upsampling), tried until one finds a
face: HOG time grows with area, and most photos need only the first."""
COMPARABLE = 0.5
"""Faces under this fraction of the largest's eye distance are not counted among the faces the
user is told of: no one takes them for the subject (a face in the background of a group, or a
heavily compressed photo's blocks taken for a tiny face, as on a development photo at JPEG
quality 15)."""
FEATURES = np.r_[17:68]
"""Brows, eyes, nose and mouth: they must lie inside the photo to be drawn."""
MIN_INTEROCULAR = 12.0
"""Eye centres closer than this many pixels: too few pixels to draw a face from."""


@dataclass(frozen=True)
class Face:
    """One detected face: 68 landmarks (x, y pixels, iBUG order), its box, faces in the photo."""

    points: np.ndarray
    box: tuple[float, float, float, float]  # left, top, right, bottom
    n_faces: int = 1  # faces at least COMPARABLE times its size, itself included

    @property
    def eye_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres of the image-left (36-41) and image-right (42-47) eyes."""
        return eye_centres(self.points)

    @property
    def interocular(self) -> float:
        """Pixels between the eye centres: the face's own unit of length."""
        return interocular(self.points)


class LandmarkDetector:
    """The face detectors and the 68-point predictor, loaded once; `find` per image.

    `light=False` keeps to dlib's HOG detector alone: the path before BlazeFace, which the
    tools that remake committed data (`make drawings`, `make shape-model`) keep so that
    their output stays the same, and the benchmark's baseline. `dlib_predictor=True` runs
    the predictor in dlib instead of NumPy (the same landmarks; 0.5 s more to load)."""

    def __init__(self, light: bool = True, dlib_predictor: bool = False):
        self.light = light
        self._predictor = _dlib_predictor() if dlib_predictor else _numpy_predictor()
        self._hog: Callable | None = None
        self.last_detector = ""  # "blazeface" or "hog": which one found the last faces

    def find_all(self, image: np.ndarray) -> list[Face]:
        """Every face in an RGB (or gray) uint8 image (h, w[, 3]), largest first: by the
        landmarks' eye distance, not the box (HOG's boxes come in steps of 1.2, so in a group
        shot two faces of different sizes tied and either could be drawn). Each face's
        `n_faces` counts the faces at least `COMPARABLE` times the largest's size."""
        gray = _gray(image)
        faces, passed_over = self._light_faces(image, gray) if self.light else ([], 0.0)
        self.last_detector = "blazeface" if faces else "hog"
        if not faces or passed_over > max(f.interocular for f in faces):
            # none, or a larger face BlazeFace's box drew badly (a turned head beside a
            # frontal one): dlib's detector draws it from its own box, as it would alone
            boxes = self._detect(gray)
            hog = [Face(self._predict(gray, box), box) for box in boxes]
            faces += [f for f in hog if not any(_inside(f.points[30], g.box) for g in faces)]
        faces = sorted(faces, key=lambda f: -f.interocular)
        n = sum(f.interocular >= COMPARABLE * faces[0].interocular for f in faces) if faces else 0
        return [replace(f, n_faces=n) for f in faces]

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

    def _light_faces(self, image: np.ndarray, gray: np.ndarray) -> tuple[list[Face], float]:
        """BlazeFace's faces, each given the dlib-convention box (`BOX_FROM_EYES`) and its
        landmarks, kept where the two agree (`AGREEMENT`) and the landmarks form a frontal
        face by the shape model's test; and the largest eye distance (BlazeFace's) of those
        passed over (0 for none).

        BlazeFace also finds profiles and the odd face-like thing, which dlib's frontal
        detector never returned: those are left to dlib's detector to find or not, so what
        is refused, and how it is said, stays as it was."""
        from . import blazeface
        from .shape_model import default_shape_model

        rgb = np.asarray(image)
        if rgb.ndim == 2:
            rgb = np.repeat(rgb[..., None], 3, axis=2)
        model, faces, passed_over = default_shape_model(), [], 0.0
        for found in blazeface.detect(rgb) or blazeface.detect_tiled(rgb):
            box = box_from_eyes(found.keypoints)
            points = self._predict(gray, box)
            try:
                if keypoint_gap(found.keypoints, points) > AGREEMENT:
                    raise FaceError("the detectors disagree")
                model.check(points)
            except FaceError:
                passed_over = max(passed_over, _eye_frame(found.keypoints)[2])
                continue
            faces.append(Face(points, box))
        return faces, passed_over

    def _detect(self, gray: np.ndarray, passes: tuple[tuple[int, int], ...] | None = None
                ) -> list[tuple[float, float, float, float]]:
        """dlib's HOG boxes in image pixels. The detector runs on a copy scaled to at most
        `side` pixels, first as is, then upsampled (faces under ~80 px) while it finds
        nothing. It is built on first use (unpacking its weights takes a third of a second)."""
        if self._hog is None:
            import dlib

            self._hog = dlib.get_frontal_face_detector()
        h, w = gray.shape
        for side, upsample in passes or PASSES:
            scale = min(1.0, side / max(h, w))
            small = gray if scale == 1.0 else _resize(gray, scale)
            if upsample and max(small.shape) * 2 ** upsample > 2600:
                continue  # would be slow; the faces it could find are too small to draw
            rects = self._hog(small, upsample)
            if len(rects):
                return [(r.left() / scale, r.top() / scale, r.right() / scale, r.bottom() / scale)
                        for r in rects]
        return []

    def _predict(self, gray: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
        left, top, right, bottom = (int(round(v)) for v in box)
        return self._predictor(gray, (left, top, right, bottom))


def box_from_eyes(keypoints: np.ndarray, coefficients: tuple[float, float, float] = BOX_FROM_EYES
                  ) -> tuple[float, float, float, float]:
    """The dlib-convention box (left, top, right, bottom) for BlazeFace's keypoints: its
    centre `coefficients[:2]` eye distances from the eyes' midpoint along and across the eye
    axis, its side `coefficients[2]` eye distances (axis-aligned and square, as HOG's)."""
    mid, along, iod = _eye_frame(keypoints)
    u, v, side = coefficients
    centre = mid + iod * (u * along + v * _across(along))
    half = side * iod / 2
    return (centre[0] - half, centre[1] - half, centre[0] + half, centre[1] + half)


def keypoint_gap(keypoints: np.ndarray, points: np.ndarray) -> float:
    """The largest distance, in the landmarks' eye distances, between BlazeFace's eyes and
    nose tip and the same places among the 68 landmarks."""
    from .blazeface import EYE_L, EYE_R, NOSE

    right, left = eye_centres(points)  # image left, image right: the person's right, left
    gaps = (keypoints[[EYE_R, EYE_L, NOSE]] - np.array([right, left, points[30]]))
    return float(np.hypot(*gaps.T).max() / interocular(points))


def _eye_frame(keypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The eyes' midpoint, the unit vector from the right eye to the left (image left to
    right for an upright face) and the eye distance."""
    from .blazeface import EYE_L, EYE_R

    right, left = keypoints[EYE_R], keypoints[EYE_L]
    iod = float(np.hypot(*(left - right)))
    return (right + left) / 2, (left - right) / max(iod, 1e-9), iod


def _across(along: np.ndarray) -> np.ndarray:
    """The face's down direction (the eye axis turned a quarter, image down when upright)."""
    return np.array([-along[1], along[0]])


def fit_box_map(detector: LandmarkDetector, photos: list[np.ndarray]) -> tuple[float, float, float]:
    """`BOX_FROM_EYES` refitted: the mean, over `photos` where both detectors find one face,
    of dlib's HOG box in BlazeFace's eye frame."""
    from . import blazeface

    rows = []
    for rgb in photos:
        boxes, found = detector._detect(_gray(rgb)), blazeface.detect(rgb)
        if len(boxes) != 1 or len(found) != 1:
            continue
        mid, along, iod = _eye_frame(found[0].keypoints)
        box = np.asarray(boxes[0])
        offset = ((box[:2] + box[2:]) / 2 - mid) / iod
        side = (box[2] - box[0] + box[3] - box[1]) / 2 / iod
        rows.append((offset @ along, offset @ _across(along), side))
    u, v, side = np.mean(rows, axis=0)
    return float(u), float(v), float(side)


def _numpy_predictor() -> Callable[[np.ndarray, tuple[int, int, int, int]], np.ndarray]:
    """dlib's predictor run in NumPy (`predictor.py`); dlib's own where the converted copy
    cannot be written (a read-only home), so the model still works, only slower to load."""
    from .predictor import ShapePredictor

    try:
        return ShapePredictor.load(model_path())
    except OSError:
        return _dlib_predictor()


def _dlib_predictor() -> Callable[[np.ndarray, tuple[int, int, int, int]], np.ndarray]:
    """dlib's `shape_predictor` itself, as a function of a grey image and a box."""
    import dlib

    predictor = dlib.shape_predictor(str(model_path()))

    def predict(gray: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
        shape = predictor(gray, dlib.rectangle(*box))
        return np.array([(p.x, p.y) for p in shape.parts()], dtype=np.float64)

    return predict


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


def _inside(point: np.ndarray, box: tuple[float, float, float, float]) -> bool:
    """Whether `point` (x, y) lies in `box` (left, top, right, bottom)."""
    return box[0] <= point[0] <= box[2] and box[1] <= point[1] <= box[3]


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
