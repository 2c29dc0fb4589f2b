"""Reading a user's photo into an upright RGB array, refusing what is not a usable picture.

Phones write EXIF orientation instead of turning the pixels, print shops write CMYK JPEGs and
scanners write grayscale, so every photo goes through here: turned upright, made RGB (alpha
composited on white), capped in size, and any unreadable file becomes one clear `PhotoError`.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError

MAX_PIXELS = 80_000_000
"""Refuse decompression bombs; an 8000 x 8000 photo (64 Mpx) is still read."""
WORK_SIDE = 1600
"""Larger photos are scaled down to this long side: landmarks gain nothing from more pixels."""


class PhotoError(PictoonError):
    """The file is not a photo pictoon can read."""


def load_photo(path: str | os.PathLike, max_side: int | None = WORK_SIDE) -> tuple[np.ndarray, float]:
    """Read `path` as an upright H x W x 3 uint8 RGB array.

    Returns the image and the scale applied to it (1.0 unless it was larger than `max_side`),
    so callers can give coordinates in the original photo's pixel frame.
    """
    from PIL import Image, ImageOps, UnidentifiedImageError

    p = Path(path)
    if p.is_dir():
        raise PhotoError(f"{p}: a folder, not a photo")
    if not p.is_file():
        raise PhotoError(f"{p}: no such file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            Image.MAX_IMAGE_PIXELS = MAX_PIXELS
            with Image.open(p) as im:
                full_side = max(im.size)
                if max_side is not None and im.format == "JPEG":
                    im.draft(im.mode, (max_side, max_side))  # decode big JPEGs at 1/2..1/8
                im.load()
                rgb = _to_rgb(ImageOps.exif_transpose(im))
    except UnidentifiedImageError:
        raise PhotoError(f"{p}: not an image (unknown format)") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise PhotoError(f"{p}: image too large (more than {MAX_PIXELS // 1_000_000} Mpx)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        raise PhotoError(f"{p}: the image data is damaged or cut short ({_short(exc)})") from None
    if max_side is not None and max(rgb.size) > max_side:
        k = max_side / max(rgb.size)
        rgb = rgb.resize((max(1, round(rgb.width * k)), max(1, round(rgb.height * k))),
                         Image.Resampling.LANCZOS)
    scale = max(rgb.size) / full_side
    arr = np.asarray(rgb, dtype=np.uint8)
    if arr.shape[0] < 32 or arr.shape[1] < 32:
        raise PhotoError(f"{p}: image too small ({arr.shape[1]}x{arr.shape[0]} pixels)")
    return np.ascontiguousarray(arr), scale


def _to_rgb(im):
    """Any PIL mode → RGB; transparency is laid on white, as a viewer would show it."""
    from PIL import Image

    if im.mode in ("RGBA", "LA", "PA") or (im.mode == "P" and "transparency" in im.info):
        im = im.convert("RGBA")
        white = Image.new("RGBA", im.size, (255, 255, 255, 255))
        return Image.alpha_composite(white, im).convert("RGB")
    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        a = np.asarray(im, dtype=np.float64)
        a = 255 * (a - a.min()) / max(np.ptp(a), 1)
        return Image.fromarray(a.astype(np.uint8)).convert("RGB")
    return im.convert("RGB")


def _short(exc: Exception) -> str:
    return str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
