"""Real portraits for the generator's tests, and the bad photos made from them.

Every bad input is a real photo damaged the way users' files are: cut short, turned by an
EXIF tag, saved as CMYK, made tiny inside a big canvas, cropped through the face...
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
SPLIT = json.loads((ROOT / "generator" / "training" / "default" / "portraits.json").read_text())
HELD_OUT = SPLIT["test"]
TRAIN = SPLIT["train"]


FS2K_PAIRS = ("image0112", "image0113", "image0114", "image0116")
"""The FS2K photo/pencil-drawing pairs the train-style tests learn from (`pencil_style`;
research use: read at run time, nothing kept)."""

def portrait(name: str) -> Path:
    return PORTRAITS / f"{name}.jpg"


def rgb(name: str) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(portrait(name)).convert("RGB"))


def save(img: np.ndarray, path: Path, **kw) -> Path:
    from PIL import Image
    Image.fromarray(img).save(path, **kw)
    return path


def make_bad_inputs(tmp: Path) -> dict[str, Path]:
    """name → file, for every bad input the generator must survive."""
    from PIL import Image

    a, b = rgb(HELD_OUT[0]), rgb(HELD_OUT[1])
    out: dict[str, Path] = {}
    (tmp / "notes.jpg").write_text("this is not a picture\n")
    out["not_an_image"] = tmp / "notes.jpg"
    whole = save(a, tmp / "whole.jpg", quality=92).read_bytes()
    (tmp / "truncated.jpg").write_bytes(whole[: len(whole) // 3])
    out["truncated"] = tmp / "truncated.jpg"
    out["grayscale"] = save(np.asarray(Image.fromarray(a).convert("L")), tmp / "gray.png")
    rgba = np.dstack([a, np.full(a.shape[:2], 255, np.uint8)])
    rgba[:20, :, 3] = 0  # a transparent band, as cut-outs have
    out["rgba"] = save(rgba, tmp / "rgba.png")
    Image.fromarray(a).convert("CMYK").save(tmp / "cmyk.jpg", quality=92)
    out["cmyk"] = tmp / "cmyk.jpg"
    exif = Image.Exif()
    exif[0x0112] = 6  # "rotate 90 CW to view": the pixels lie on their side
    Image.fromarray(np.rot90(a, 1).copy()).save(tmp / "exif.jpg", exif=exif, quality=92)
    out["exif_rotated"] = tmp / "exif.jpg"
    # two people: a big and a smaller portrait side by side
    small = np.asarray(Image.fromarray(b).resize((b.shape[1] * 3 // 4, b.shape[0] * 3 // 4)))
    two = np.full((a.shape[0], a.shape[1] + small.shape[1], 3), 240, np.uint8)
    two[:, :a.shape[1]] = a
    two[:small.shape[0], a.shape[1]:] = small
    out["two_faces"] = save(two, tmp / "two.jpg", quality=92)
    tiny = np.full((600, 600, 3), 235, np.uint8)
    t = np.asarray(Image.fromarray(a).resize((28, 34), Image.Resampling.LANCZOS))
    tiny[300:334, 300:328] = t
    out["tiny_face"] = save(tiny, tmp / "tiny.jpg", quality=92)
    from pictoon.generator.landmarks import default_detector
    right_eye = default_detector().find(a).points[42:48].mean(axis=0)
    cut = a[:, : int(right_eye[0])].copy()  # the border runs through the right eye
    out["cut_by_border"] = save(cut, tmp / "cut.jpg", quality=92)
    return out


def side_view(tmp: Path) -> Path:
    """A real side view: scikit-image's cameraman, in profile at his camera."""
    from skimage import data
    return save(data.camera(), tmp / "side.png")


def no_face(tmp: Path) -> Path:
    """A real photo without a face: scikit-image's cup of coffee."""
    from skimage import data
    return save(data.coffee(), tmp / "coffee.jpg", quality=90)
