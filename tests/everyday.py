"""The everyday test photos (`tests/data/everyday/`): real photos of people that come with the
registries' packages (matplotlib, scikit-image) or are frames of the GRID clips kept beside this
file, the synthetic variants made from them (a rolled head, a phone crop, a busy backdrop, low
light), and each one's expected head mask and reference landmarks.

`photos.json` names every photo's source, licence and, for a variant, the operations that make
it; `masks.json` holds what `tests/data/everyday/make_masks.py` made (and a person checked by
eye): the person's outline, what of it is not head (the neck), a hat's outline and 68 reference
landmarks, as polygons and points in the real photo's pixels. A variant's masks and landmarks
are the real photo's, moved by the same operations, so they stay exact."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "everyday"


@dataclass(frozen=True)
class Sample:
    """One everyday photo and what is expected of it, in its own pixels: `rgb` (h, w, 3) uint8,
    `person` (h, w) bool (the whole person the photo shows), `not_head` (h, w) bool (person that
    is not head or hair: the neck), `hat` (h, w) bool or None, `landmarks` (68, 2) reference
    points checked by eye; `synthetic` says how a variant was made ("" for a real photo)."""

    name: str
    rgb: np.ndarray
    person: np.ndarray
    not_head: np.ndarray
    hat: np.ndarray | None
    landmarks: np.ndarray
    synthetic: str = ""

    def head(self) -> np.ndarray:
        """The expected silhouette (h, w) bool: head and hair (a hat included) above the chin, the
        cut running across the reference chin along the face's own up direction."""
        from gen_b_fixtures import above_chin

        return self.person & ~self.not_head & above_chin(self.person.shape, self.landmarks)


@lru_cache(maxsize=1)
def manifest() -> dict:
    """`photos.json`: {"photos": [...], "variants": [...]} (sources, licences, operations)."""
    return json.loads((DATA / "photos.json").read_text())


def names() -> list[str]:
    """Every photo's name, the real ones first, then the variants."""
    m = manifest()
    return [p["name"] for p in m["photos"]] + [v["name"] for v in m["variants"]]


def has_hat(name: str) -> bool:
    """Whether the photo `name` (real or a variant) has a hat's outline in `masks.json` (cheap:
    no photo is read)."""
    variant = next((v for v in manifest()["variants"] if v["name"] == name), None)
    return bool(_masks()[variant["of"] if variant else name].get("hat"))


def source_file(entry: dict) -> Path:
    """The file a real photo `entry` (of `photos.json`) is read from: inside an installed package
    (`package`, `path` below the package's folder) or beside this data (`file`)."""
    if "file" in entry:
        return DATA / entry["file"]
    import importlib.util

    spec = importlib.util.find_spec(entry["package"])
    assert spec is not None and spec.origin is not None, entry["package"]
    return Path(spec.origin).parent / entry["path"]


def read_photo(entry: dict) -> np.ndarray:
    """The real photo `entry` as (h, w, 3) uint8 RGB, after checking its file's sha256 against the
    one the masks were drawn on (a package that changed its picture fails here, not in a mask)."""
    from pictoon.generator.photo import load_photo

    path = source_file(entry)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    assert digest == entry["sha256"], f"{path}: not the photo the masks were made for"
    return load_photo(path)[0]


@lru_cache(maxsize=1)
def _masks() -> dict:
    return json.loads((DATA / "masks.json").read_text())


def polygons_mask(shape: tuple[int, int], polygons: list) -> np.ndarray:
    """The (h, w) bool mask `shape` filled by `polygons` (lists of [x, y] photo pixels; a polygon
    inside another's outline is filled too: holes are written as polygons of `not_head`)."""
    import cv2

    out = np.zeros(shape, np.uint8)
    for poly in polygons:
        cv2.fillPoly(out, [np.round(np.asarray(poly, float)).astype(np.int32)], 1)
    return out.astype(bool)


def real(name: str) -> Sample:
    """The real photo `name` with its expected masks and landmarks (from `masks.json`)."""
    entry = next(p for p in manifest()["photos"] if p["name"] == name)
    rgb = read_photo(entry)
    m = _masks()[name]
    shape = rgb.shape[:2]
    hat = polygons_mask(shape, m["hat"]) if m.get("hat") else None
    return Sample(name, rgb, polygons_mask(shape, m["person"]), polygons_mask(shape, m["not_head"]),
                  hat, np.asarray(m["landmarks"], float))


def sample(name: str) -> Sample:
    """The photo `name`, real or a variant made by its operations (deterministic)."""
    variant = next((v for v in manifest()["variants"] if v["name"] == name), None)
    if variant is None:
        return real(name)
    out = real(variant["of"])
    for op in variant["ops"]:
        out = OPS[op[0]](out, *op[1:])
    return replace(out, name=name, synthetic=variant["synthetic"])


def _warp(s: Sample, m: np.ndarray, size: tuple[int, int]) -> Sample:
    """`s` moved by the 2 x 3 affine `m` onto a canvas `size` (w, h): the photo mirrored past its
    border (so no empty corners), the masks empty there, the landmarks moved exactly."""
    import cv2

    def mask(a: np.ndarray | None) -> np.ndarray | None:
        if a is None:
            return None
        return cv2.warpAffine(a.astype(np.uint8), m, size, flags=cv2.INTER_NEAREST) > 0

    rgb = cv2.warpAffine(s.rgb, m, size, flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT_101)
    lm = s.landmarks @ m[:, :2].T + m[:, 2]
    person, not_head = mask(s.person), mask(s.not_head)
    assert person is not None and not_head is not None
    return replace(s, rgb=rgb, person=person, not_head=not_head, hat=mask(s.hat), landmarks=lm)


def roll(s: Sample, degrees: float) -> Sample:
    """The head rolled by `degrees` (counter-clockwise on screen) about the eyes' midpoint."""
    import cv2

    mid = (s.landmarks[36:42].mean(0) + s.landmarks[42:48].mean(0)) / 2
    m = cv2.getRotationMatrix2D((float(mid[0]), float(mid[1])), degrees, 1.0)
    return _warp(s, m, s.rgb.shape[1::-1])


def crop(s: Sample, box: list[float], size: list[int]) -> Sample:
    """The photo's `box` [x0, y0, x1, y1] (pixels) scaled to `size` [w, h], as a phone's or a
    call's crop and resolution."""
    x0, y0, x1, y1 = box
    kx, ky = size[0] / (x1 - x0), size[1] / (y1 - y0)
    m = np.array([[kx, 0, -kx * x0], [0, ky, -ky * y0]])
    return _warp(s, m, (size[0], size[1]))


def jpeg(s: Sample, quality: int) -> Sample:
    """The photo saved as a JPEG of `quality` and read back (block artefacts, chroma blur)."""
    import cv2

    ok, buf = cv2.imencode(".jpg", s.rgb[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    assert ok
    return replace(s, rgb=cv2.imdecode(buf, cv2.IMREAD_COLOR)[..., ::-1].copy())


def low_light(s: Sample, gain: float, noise: float) -> Sample:
    """Under-exposed: linear light times `gain` (sRGB decoded and encoded again), then sensor noise
    of `noise` levels (seeded, so the same every run) on the dark result."""
    lin = (s.rgb / 255.0) ** 2.2 * gain
    dark = 255.0 * lin ** (1 / 2.2)
    dark += np.random.default_rng(12).normal(0.0, noise, dark.shape)
    return replace(s, rgb=np.clip(np.round(dark), 0, 255).astype(np.uint8))


def backdrop(s: Sample, package: str, path: str) -> Sample:
    """The person laid over a busy picture (a file inside an installed `package`, scaled to cover
    the photo), its edge feathered by a pixel as a phone's portrait mode does."""
    import cv2

    from pictoon.generator.photo import load_photo

    back = load_photo(source_file({"package": package, "path": path}))[0]
    h, w = s.rgb.shape[:2]
    k = max(w / back.shape[1], h / back.shape[0])
    back = cv2.resize(back, (int(np.ceil(back.shape[1] * k)), int(np.ceil(back.shape[0] * k))),
                      interpolation=cv2.INTER_AREA)[:h, :w]
    alpha = cv2.GaussianBlur(s.person.astype(np.float32), (0, 0), 1.0)[..., None]
    rgb = alpha * s.rgb + (1 - alpha) * back
    return replace(s, rgb=np.clip(np.round(rgb), 0, 255).astype(np.uint8))


OPS = {"roll": roll, "crop": crop, "jpeg": jpeg, "low_light": low_light, "backdrop": backdrop}
"""The operations `photos.json`'s variants name, each (Sample, *arguments) -> Sample."""


@dataclass(frozen=True)
class Measured:
    """What a user would check on one photo's cartoon: `head_iou` (the filled head, skin, hair and
    hat, against the expected head, above the reference chin), `eye_error` and `mouth_error`
    (inter-ocular distances: each drawn eye's lid centre from the reference eye's, each end of
    the drawn lip line from the reference mouth corner; the worse of the two each), `in_bounds`
    (every lid and lip point within 0.15 inter-ocular distances of the reference eye's and
    mouth's landmark box), `hair_on_hat` (share of the expected hat under the hair fill; None
    without a hat) and `headwear` (whether the cartoon has a `headwear` part)."""

    head_iou: float
    eye_error: float
    mouth_error: float
    in_bounds: bool
    hair_on_hat: float | None
    headwear: bool


def measure(cartoon, s: Sample) -> Measured:
    """`cartoon` (a Cartoon of `s.rgb`) measured against the expectations of `s`."""
    from gen_b_fixtures import above_chin, filled, iou
    from pictoon.protocol.face import interocular

    lm = s.landmarks
    iod = interocular(lm)
    keep = above_chin(s.person.shape, lm)
    head_iou = iou(filled(cartoon) & keep, s.head())

    def pts(part: str, names: tuple[str, ...]) -> np.ndarray:
        return np.vstack([np.asarray(ln.points, float) for ln in cartoon.parts[part].lines
                          if ln.name in names])

    def inside(p: np.ndarray, ref: np.ndarray) -> bool:
        lo, hi = ref.min(0) - 0.15 * iod, ref.max(0) + 0.15 * iod
        return bool(((p >= lo) & (p <= hi)).all())

    lids = ("upper_lid", "lower_lid")
    eyes = [pts("eye_left", lids), pts("eye_right", lids)]
    refs = [lm[36:42], lm[42:48]]
    if abs(eyes[0].mean(0)[0] - refs[0].mean(0)[0]) > abs(eyes[0].mean(0)[0] - refs[1].mean(0)[0]):
        refs = refs[::-1]  # the cartoon names the eyes from the sitter's side
    eye_error = max(float(np.hypot(*(e.mean(0) - r.mean(0)))) for e, r in zip(eyes, refs)) / iod
    lip = np.asarray(next(ln for ln in cartoon.parts["mouth"].lines if ln.name == "lip_line").points)
    ends = sorted([lip[0], lip[-1]], key=lambda p: p[0])
    mouth_error = max(float(np.hypot(*(e - lm[i]))) for e, i in zip(ends, (48, 54))) / iod
    mouth = np.vstack([np.asarray(ln.points, float) for ln in cartoon.parts["mouth"].lines])
    in_bounds = all(inside(e, r) for e, r in zip(eyes, refs)) and inside(mouth, lm[48:68])
    hair_on_hat = None
    if s.hat is not None:
        hair_on_hat = float((filled(cartoon, ("hair",)) & s.hat).sum() / max(s.hat.sum(), 1))
    return Measured(head_iou, eye_error, mouth_error, in_bounds, hair_on_hat,
                    "headwear" in cartoon.parts)
