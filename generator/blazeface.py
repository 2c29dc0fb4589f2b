"""MediaPipe's short-range face detector (BlazeFace), a few milliseconds a photo.

dlib's HOG detector costs a third of a second just to build (its weights are unpacked on every
start) and tens of milliseconds a photo; BlazeFace (`data/face_detection_short_range.tflite`,
Apache-2.0, from the npm package `@mediapipe/face_detection`) runs on the `ai-edge-litert`
runtime the person segmentation already loads. It sees the photo letterboxed into 128 x 128
RGB in [-1, 1] and scores 896 fixed anchors; each gives a box and six keypoints (the eyes, the
nose tip, the mouth, the ear tragions). Decoding follows MediaPipe's graph for this model
(`face_detection_short_range.pbtxt`: SSD anchors of strides 8, 16, 16, 16, two per cell and
layer, fixed size; offsets / 128; sigmoid scores clipped at ±100, kept from 0.5; weighted
non-maximum suppression at IoU 0.3). It was trained on faces within about 2 m of a phone
camera, so a face under a tenth of the photo's side is not found on the whole photo:
`detect_tiled` then looks in overlapping squares a third of the photo's short side (a group
shot's faces), and `landmarks.py` asks dlib's HOG detector where neither finds one.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

SIZE = 128
"""The model's input side."""
MIN_SCORE = 0.5
NMS_IOU = 0.3
CLIP = 100.0
EYE_R, EYE_L, NOSE, MOUTH, EAR_R, EAR_L = range(6)
"""Keypoint order: the person's right eye (the image's left), left eye, nose tip, mouth
centre, right and left ear tragion."""


@dataclass(frozen=True)
class Detection:
    """One face: box (left, top, right, bottom), keypoints (6 x 2), both in photo pixels."""

    box: tuple[float, float, float, float]
    keypoints: np.ndarray
    score: float


@lru_cache(maxsize=1)
def _anchors() -> np.ndarray:
    """The 896 anchor centres (x, y) in [0, 1], in the model's output order."""
    rows = []
    for stride, per_cell in ((8, 2), (16, 6)):  # layers of one stride share their grid
        n = SIZE // stride
        y, x = np.mgrid[0:n, 0:n]
        cells = np.stack([(x.ravel() + 0.5) / n, (y.ravel() + 0.5) / n], axis=1)
        rows.append(np.repeat(cells, per_cell, axis=0))
    return np.concatenate(rows)


@lru_cache(maxsize=1)
def _model():
    from .tflite import TfliteModel

    return TfliteModel("face_detection_short_range.tflite")


def detect(rgb: np.ndarray) -> list[Detection]:
    """Faces in an RGB uint8 photo, highest score first."""
    import cv2

    h, w = rgb.shape[:2]
    side = max(h, w)
    k = SIZE / side
    sw, sh = max(1, round(w * k)), max(1, round(h * k))
    small = cv2.resize(np.ascontiguousarray(rgb[..., :3]), (sw, sh), interpolation=cv2.INTER_AREA)
    x0, y0 = (SIZE - sw) // 2, (SIZE - sh) // 2  # letterboxed in the middle, black around
    square = np.zeros((SIZE, SIZE, 3), np.float32) - 1.0
    square[y0:y0 + sh, x0:x0 + sw] = small / np.float32(127.5) - 1.0
    out = _model()(square[None])
    raw, logits = out["regressors"][0], out["classificators"][0, :, 0]
    score = 1 / (1 + np.exp(-np.clip(logits.astype(np.float64), -CLIP, CLIP)))
    keep = score >= MIN_SCORE
    if not keep.any():
        return []
    a = _anchors()[keep]
    r = raw[keep] / SIZE
    centre, size = a + r[:, 0:2], r[:, 2:4]
    boxes = np.concatenate([centre - size / 2, centre + size / 2], axis=1)
    points = a[:, None] + r[:, 4:16].reshape(-1, 6, 2)
    # from the letterboxed square's unit frame to photo pixels
    to_px = np.array([side / SIZE, side / SIZE])
    shift = np.array([x0, y0]) / SIZE
    boxes = ((boxes.reshape(-1, 2, 2) - shift) * SIZE * to_px).reshape(-1, 4)
    points = (points - shift) * SIZE * to_px
    return _weighted_nms(boxes, points, score[keep])


TILES = 3
"""`detect_tiled`'s squares are the photo's short side over this: in 1920 x 1080 group-like
shots of three training portraits (30 pixels between the eyes, bench_variants.py's
`group-wide`, 11 of the 41) the whole photo finds no face; squares of a half of the short side
find 30 of the 33 faces, of a third all 33 (a quarter too, with twice the squares)."""


def detect_tiled(rgb: np.ndarray) -> list[Detection]:
    """Faces too small for the whole photo (h, w, 3) uint8, found in overlapping squares of a
    `TILES`-th of its short side (each face of under half a square lies whole in one);
    detections touching a square's inner edge (a face cut there) are dropped, the rest merged
    as `detect` merges its own. Nothing for photos whose squares would be under `SIZE`."""
    h, w = rgb.shape[:2]
    side = min(h, w) // TILES
    if side < SIZE:
        return []
    step = side // 2
    boxes, points, scores = [], [], []
    for y in sorted({*range(0, h - side, step), h - side}):
        for x in sorted({*range(0, w - side, step), w - side}):
            for d in detect(rgb[y:y + side, x:x + side]):
                b = np.asarray(d.box)
                inner = [(x > 0, b[0]), (y > 0, b[1]), (x + side < w, side - b[2]),
                         (y + side < h, side - b[3])]
                if any(cut and gap < 2 for cut, gap in inner):
                    continue
                boxes.append(b + [x, y, x, y])
                points.append(d.keypoints + [x, y])
                scores.append(d.score)
    if not boxes:
        return []
    return _weighted_nms(np.array(boxes), np.array(points), np.array(scores))


def _weighted_nms(boxes: np.ndarray, points: np.ndarray, scores: np.ndarray) -> list[Detection]:
    """MediaPipe's weighted suppression: the best remaining box takes every box overlapping
    it by IoU > `NMS_IOU`, and their score-weighted mean is the detection."""
    order = list(np.argsort(-scores))
    found = []
    while order:
        best = order[0]
        ious = _iou(boxes[best], boxes[order])
        group = [i for i, v in zip(order, ious) if v > NMS_IOU]
        order = [i for i, v in zip(order, ious) if v <= NMS_IOU]
        wts = scores[group][:, None]
        box = (boxes[group] * wts).sum(axis=0) / wts.sum()
        kp = (points[group] * wts[:, :, None]).sum(axis=0) / wts.sum()
        left, top, right, bottom = (float(v) for v in box)
        found.append(Detection((left, top, right, bottom), kp, float(scores[best])))
    return found


def _iou(box: np.ndarray, others: np.ndarray) -> np.ndarray:
    lo = np.maximum(box[:2], others[:, :2])
    hi = np.minimum(box[2:], others[:, 2:])
    inter = np.prod(np.clip(hi - lo, 0, None), axis=1)
    area = np.prod(box[2:] - box[:2]) + np.prod(others[:, 2:] - others[:, :2], axis=1)
    return inter / np.maximum(area - inter, 1e-12)
