"""Learning a style from photo/drawing pairs (`pictoon train-style`).

A pair is a photo `NAME.jpg|jpeg|png` and its drawing: `NAME.toon.json` (vector, preferred:
a cartoon in the photo's pixel frame) or `NAME.drawing.png|jpg` (a raster line drawing, dark lines
on light paper, in the photo's pixel frame; its ink is read past the paper's grain by
`drawing_ink`, and the line template is fitted to it). Training finds the
landmarks, the mean shape, warps photos and drawings to it, learns the template priors and
the hair model, calibrates the on/off decisions on leave-one-out expected sketches, fits the
hair strands to the raster drawings' hair strokes (`strand_fit`), and writes a style file
and a report image.
"""

from __future__ import annotations

import datetime
import logging
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.cartoon import load as load_cartoon
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.face import interocular

from . import align, draw, line_template, sampling, strand_fit
from .drawing_ink import drawing_ink
from .landmarks import LandmarkDetector
from .photo import load_photo
from .style import Style

log = logging.getLogger(__name__)
PHOTO_SUFFIXES = (".jpg", ".jpeg", ".png")
RASTER_SUFFIXES = (".drawing.png", ".drawing.jpg", ".drawing.jpeg")
MIN_PAIRS = 3


class TrainingError(PictoonError):
    """Training pairs that cannot make a style."""


@dataclass
class Pair:
    """One training pair as found on disk."""

    name: str
    photo_path: Path
    drawing_path: Path


@dataclass
class ReadPair:
    """A training pair read: the photo, its landmarks, and the drawing as vector parts or as
    a raster of ink (one of the two)."""

    name: str
    photo: np.ndarray  # (H, W, 3) RGB
    landmarks: np.ndarray  # (68, 2), photo frame
    parts: dict[str, Part] | None = None  # photo frame (vector drawings)
    raster: np.ndarray | None = None  # (H, W) photo frame ink in [0, 1] (raster drawings)


def find_pairs(pairs_dir: str | os.PathLike, photos_dir: str | os.PathLike | None = None
               ) -> list[Pair]:
    """Every drawing in `pairs_dir` with its photo (same name, in `photos_dir` or beside it)."""
    pdir = Path(pairs_dir)
    if not pdir.is_dir():
        raise TrainingError(f"{pdir}: no such directory")
    look = [Path(photos_dir)] if photos_dir else []
    look.append(pdir)
    pairs = []
    for drawing in sorted(pdir.iterdir()):
        name = drawing.name
        if name.endswith(".toon.json"):
            stem = name[: -len(".toon.json")]
        elif name.endswith(RASTER_SUFFIXES):
            stem = name[: name.rindex(".drawing.")]
        else:
            continue
        photo = next((d / f"{stem}{s}" for d in look for s in PHOTO_SUFFIXES
                      if (d / f"{stem}{s}").is_file()), None)
        if photo is None:
            raise TrainingError(f"{drawing}: no photo {stem}.jpg/.png beside it"
                                + (f" or in {photos_dir}" if photos_dir else ""))
        pairs.append(Pair(stem, photo, drawing))
    if len(pairs) < MIN_PAIRS:
        raise TrainingError(f"{pdir}: found {len(pairs)} photo/drawing pairs, need at least "
                            f"{MIN_PAIRS} (drawings: NAME.toon.json or NAME.drawing.png/.jpg)")
    return pairs


def read_pair(pair: Pair, detector: LandmarkDetector) -> ReadPair:
    """Load the photo and drawing of `pair`; landmarks from the drawing's file if it keeps them,
    else found on the photo by `detector`."""
    photo, scale = load_photo(pair.photo_path, max_side=None)
    h, w = photo.shape[:2]
    parts = raster = landmarks = None
    if pair.drawing_path.name.endswith(".toon.json"):
        toon: Cartoon = load_cartoon(pair.drawing_path)
        if (toon.width, toon.height) != (w, h):
            raise TrainingError(f"{pair.drawing_path}: canvas {toon.width}x{toon.height} is not "
                                f"the photo's {w}x{h}")
        parts, landmarks = toon.parts, toon.landmarks
    else:
        drawn, _ = load_photo(pair.drawing_path, max_side=None)
        if drawn.shape[:2] != (h, w):
            raise TrainingError(f"{pair.drawing_path}: {drawn.shape[1]}x{drawn.shape[0]} is not"
                                f" the photo's {w}x{h}")
        raster = drawing_ink(drawn)
    if landmarks is None:
        try:
            landmarks = detector.find(photo).points
        except PictoonError as exc:
            raise TrainingError(f"{pair.photo_path}: {exc}") from None
    return ReadPair(pair.name, photo, landmarks, parts, raster)


def train_style(pairs: list[Pair], name: str, detector: LandmarkDetector | None = None,
                progress: Callable[[Iterable, str, int], Iterable] | None = None,
                calibrate: bool = True) -> Style:
    """Learn a style called `name` from `pairs` (see the module docstring), landmarks by `detector`
    where a drawing has none; `progress(items, what, total)` wraps each step's loop; `calibrate`
    tunes the priors by leave-one-out when there are pairs enough."""
    from . import matching

    bar = progress or (lambda it, desc, total: it)
    detector = detector or LandmarkDetector()
    read = [read_pair(p, detector) for p in bar(pairs, "reading pairs", len(pairs))]
    mean = align.mean_shape(np.stack([p.landmarks for p in read]))
    aligner = align.Aligner(mean)
    photos, inks, drawings = [], [], []
    default = line_template.default_priors(mean)
    for p in bar(read, "aligning", len(read)):
        photos.append(sampling.to_gray(aligner.to_aligned(p.photo, p.landmarks)))
        if p.parts is not None:
            scale = align.IOD / interocular(p.landmarks)
            face = {k: v for k, v in p.parts.items() if k != "hair"}
            to_aligned = partial(aligner.points_to_aligned, landmarks=p.landmarks)
            aligned = line_template.warp_parts(face, to_aligned, scale)
            ink = draw.ink(aligned, (align.SIZE, align.SIZE))
        else:
            assert p.raster is not None  # read_pair keeps parts or a raster
            ink = np.clip(aligner.to_aligned(p.raster, p.landmarks), 0.0, 1.0)
            aligned = matching.match_template(ink, default)  # a raster drawing is a sharp T'
        inks.append(np.round(ink * 255).astype(np.uint8))
        drawings.append(aligned)
    priors = line_template.fit_priors(drawings, mean)
    style = Style(name, mean, np.stack(photos), np.stack(inks), priors.to_dict(), None,
                  {}, {"pairs": [p.name for p in read],
                       "drawings": sorted({"vector" if p.parts is not None else "raster"
                                           for p in read}),
                       "trained": datetime.date.today().isoformat()})
    if calibrate and len(pairs) >= 2 * MIN_PAIRS:
        sampler = style.sampler
        queries = [sampling.normalise(ph, style.face_mask) for ph in style.photos]
        loo = [(sampler.without(i).expected_sketch(queries[i]), drawings[i])
               for i in bar(range(len(pairs)), "calibrating", len(pairs))]
        priors = matching.calibrate(priors, loo)
    style.priors = priors.to_dict()
    style.hair = _hair_model(read)
    style.strokes = stroke_look(priors)
    fit = _fit_strands(read, style.hair, bar)
    style.strands = None if fit is None else fit.params.to_dict()
    style.info["strands"] = ("hand-set: no raster drawing shows hair strokes to fit them to"
                             if fit is None else fit.summary())
    return style


def _fit_strands(pairs: list[ReadPair], hair_dict: dict | None,
                 bar: Callable[[Iterable, str, int], Iterable]) -> strand_fit.StrandFit | None:
    """The hair strands fitted to the raster `pairs`' drawings (at most
    `strand_fit.MAX_PAIRS` of them, evenly spread) with the hair model `hair_dict`; None
    without raster drawings of hair that holds strands (vector drawings carry the
    generator's own strands: `strand_fit`'s docstring)."""
    from . import hair_model

    model = None if hair_dict is None else hair_model.HairModel.from_dict(hair_dict)
    raster = strand_fit.spread([p for p in pairs if p.raster is not None])
    samples = [strand_fit.sample(p.photo, p.landmarks, p.raster, model)
               for p in bar(raster, "reading hair strokes", len(raster))]
    kept = [s for s in samples if s is not None]
    return strand_fit.fit_strands(kept, progress=bar) if kept else None


def _hair_model(pairs: list[ReadPair]) -> dict | None:
    from . import hair_model

    lms = [p.landmarks for p in pairs]
    parts = [None if p.parts is None else p.parts.get("hair") for p in pairs]
    return hair_model.fit_hair_model(lms, parts).to_dict()


def stroke_look(priors: line_template.TemplatePriors) -> dict[str, dict]:
    """Each line's stroke in inter-ocular units from the fitted `priors`, so `--strokes` can carry
    it to any face."""
    iod = priors.iod
    return {lp.key: {"width": round(lp.width / iod, 5), "taper": list(lp.taper),
                     "splits": list(lp.splits)} for lp in priors.lines}
