"""A style file: everything `cartoonize` needs to draw like one artist (`*.style.npz`).

It holds the mean shape of the training faces (the aligned frame), the aligned training
photos and their rasterised drawings (the samples of the non-parametric sampler), the line
template priors and the hair model (JSON, from `line_template.py` and `hair_model.py`), the stroke
look per line, and the hair strands' parameters (`strands.StrandParams`; a file without them,
written before they were learnt, draws the hand-set ones). One numpy `.npz` (no pickles):
arrays plus a JSON header with a schema name and version; `load_style` checks every piece and
names what is wrong.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from pictoon.protocol.atomic import write_atomic
from pictoon.protocol.errors import PictoonError

from . import align

SCHEMA = "pictoon.style"
VERSION = 1
DEFAULT_NAME = "default"


class StyleError(PictoonError):
    """A style file that is missing, not a style, or damaged."""


@dataclass
class Style:
    """A learned cartoon style (see the module docstring); frames are `align`'s."""

    name: str
    mean_shape: np.ndarray  # (68, 2) aligned frame
    photos: np.ndarray  # (N, SIZE, SIZE) uint8 aligned gray training photos
    drawings: np.ndarray  # (N, SIZE, SIZE) uint8 aligned ink of their drawings, 255 = line
    priors: dict[str, Any]  # line_template.TemplatePriors.to_dict()
    hair: dict[str, Any] | None = None  # hair_model.HairModel.to_dict()
    strokes: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Stroke look per line key 'part.name': width in inter-ocular distances, taper, splits."""
    info: dict[str, Any] = field(default_factory=dict)  # training pairs, date, pictoon version
    strands: dict[str, Any] | None = None
    """The hair strands' parameters (`StrandParams.to_dict()`); None: the hand-set defaults."""
    setup_key: str | None = field(default=None, compare=False, repr=False)
    """`setup_cache.style_key` of the file it was read from (None: made in this process), under
    which its aligner's and sampler's tables are kept."""

    @property
    def n_pairs(self) -> int:
        """The number of training pairs."""
        return len(self.photos)

    @cached_property
    def aligner(self) -> align.Aligner:
        """The aligner into this style's frame (its mean shape); its warp tables are kept on
        disk for a style read from a file (`setup_cache`)."""
        from . import setup_cache
        return setup_cache.kept(self.setup_key, "aligner", lambda: align.Aligner(self.mean_shape),
                                align.Aligner.grid_tables,
                                lambda t: align.Aligner(self.mean_shape, tables=t))

    @cached_property
    def sampler(self):
        """The training pairs laid out for the non-parametric sampler, once per loaded style
        (and kept on disk for a style read from a file, `setup_cache`)."""
        from . import setup_cache
        from .sampling import Sampler, normalise

        roi = align.face_box(self.mean_shape)

        def build() -> Sampler:
            return Sampler(np.stack([normalise(p, self.face_mask) for p in self.photos]),
                           self.drawings, roi=roi)

        return setup_cache.kept(
            self.setup_key, "sampler", build,
            lambda s: {"photos": s._photos_full, **s.layout()},
            lambda t: Sampler(t["photos"], self.drawings, roi=roi, layout=t))

    @cached_property
    def face_mask(self) -> np.ndarray:
        """Aligned-frame pixels inside the mean face (jaw and a forehead band)."""
        import cv2

        pts = self.mean_shape
        brow_top = pts[17:27, 1].min() - 0.3 * align.IOD
        hull = np.vstack([pts[0:17], [[pts[26, 0], brow_top], [pts[17, 0], brow_top]]])
        mask = np.zeros((align.SIZE, align.SIZE), np.uint8)
        cv2.fillPoly(mask, [np.round(hull).astype(np.int32)], 1)
        return mask.astype(bool)

    @cached_property
    def template_priors(self):
        """The line template's priors, parsed once from `priors`."""
        from .line_template import TemplatePriors
        return TemplatePriors.from_dict(self.priors)

    @cached_property
    def hair_model(self):
        """The hair model, parsed once from `hair` (None for a style without one)."""
        if self.hair is None:
            return None
        from .hair_model import HairModel
        return HairModel.from_dict(self.hair)

    @cached_property
    def strand_params(self):
        """The hair strands' parameters, parsed once from `strands` (the defaults without)."""
        from .strands import DEFAULT, StrandParams
        return DEFAULT if self.strands is None else StrandParams.from_dict(self.strands)

    # -- file ------------------------------------------------------------------------------
    def header(self) -> dict[str, Any]:
        """The style file's JSON header (everything but the image arrays)."""
        return {"schema": SCHEMA, "version": VERSION, "name": self.name,
                "mean_shape": np.round(self.mean_shape, 4).tolist(), "priors": self.priors,
                "hair": self.hair, "strokes": self.strokes, "info": self.info,
                "strands": self.strands, "size": align.SIZE, "iod": align.IOD}

    def save(self, path: str | os.PathLike) -> None:
        """Write the style to `path` atomically."""
        buf = io.BytesIO()
        np.savez_compressed(buf, header=np.array(json.dumps(self.header())),
                            photos=self.photos, drawings=self.drawings)
        write_atomic(path, buf.getvalue())


def load_style(path: str | os.PathLike) -> Style:
    """Read and validate the style file at `path`; anything wrong raises `StyleError` naming it."""
    p = Path(path)
    if not p.is_file():
        raise StyleError(f"{p}: no such style file")
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # zip, npy and pickle refusals all mean: not a style file
        raise StyleError(f"{p}: not a pictoon style file ({type(exc).__name__})") from None
    try:
        style = _from_arrays(arrays)
    except StyleError as exc:
        raise StyleError(f"{p}: {exc}") from None
    from .setup_cache import style_key
    style.setup_key = style_key(p)
    return style


def _from_arrays(arrays: dict[str, np.ndarray]) -> Style:
    for key in ("header", "photos", "drawings"):
        if key not in arrays:
            raise StyleError(f"missing '{key}' (not a pictoon style file?)")
    try:
        head = json.loads(str(arrays["header"]))
    except (json.JSONDecodeError, ValueError):
        raise StyleError("header: not JSON") from None
    if not isinstance(head, dict) or head.get("schema") != SCHEMA:
        raise StyleError(f"header.schema: expected {SCHEMA!r}")
    if head.get("version") != VERSION:
        raise StyleError(f"header.version: unknown version {head.get('version')!r} "
                         f"(this pictoon reads {VERSION})")
    if head.get("size") != align.SIZE or head.get("iod") != align.IOD:
        raise StyleError(f"header: made for a {head.get('size')} px aligned frame, this pictoon "
                         f"uses {align.SIZE} (retrain the style)")
    photos, drawings = arrays["photos"], arrays["drawings"]
    shape = (align.SIZE, align.SIZE)
    for key, a in (("photos", photos), ("drawings", drawings)):
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[1:] != shape or len(a) < 1:
            raise StyleError(f"{key}: expected N x {align.SIZE} x {align.SIZE} uint8 images, "
                             f"got {a.shape} {a.dtype}")
    if len(photos) != len(drawings):
        raise StyleError(f"photos and drawings differ in number ({len(photos)} vs {len(drawings)})")
    try:
        mean = np.array(head["mean_shape"], dtype=np.float64)
    except (KeyError, ValueError, TypeError):
        raise StyleError("header.mean_shape: expected 68 [x, y] pairs") from None
    if mean.shape != (68, 2) or not np.isfinite(mean).all():
        raise StyleError("header.mean_shape: expected 68 [x, y] pairs")
    for key, kind in (("name", str), ("priors", dict), ("strokes", dict), ("info", dict)):
        if not isinstance(head.get(key), kind):
            raise StyleError(f"header.{key}: expected {'a string' if kind is str else 'an object'}")
    if head.get("hair") is not None and not isinstance(head["hair"], dict):
        raise StyleError("header.hair: expected an object or null")
    if head.get("strands") is not None and not isinstance(head["strands"], dict):
        raise StyleError("header.strands: expected an object or null")
    style = Style(head["name"], mean, photos, drawings, head["priors"], head.get("hair"),
                  head["strokes"], head["info"], head.get("strands"))
    try:  # parsed now: a damaged header fails here
        _ = style.template_priors, style.hair_model, style.strand_params
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
        raise StyleError(f"header: damaged priors, hair model or strands ({type(exc).__name__}: "
                         f"{exc})") from None
    return style


def default_style_path() -> Path:
    """The shipped default style's file inside the installed package."""
    return Path(str(resources.files("pictoon.generator").joinpath(f"data/{DEFAULT_NAME}.style.npz")))


def resolve_style(name_or_path: str | os.PathLike | None) -> Style:
    """`name_or_path` `None` or 'default' → the shipped style; anything else is a path."""
    if name_or_path is None or str(name_or_path) == DEFAULT_NAME:
        path = default_style_path()
        if not path.is_file():
            raise StyleError("the default style is not installed (generator/data/default.style.npz)")
        return load_style(path)
    return load_style(name_or_path)
