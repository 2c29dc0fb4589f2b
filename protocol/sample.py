"""The bundled sample cartoon: a neutral face drawn on the mean landmark shape.

It is made from `MEAN_FACE` by code, so it is reproducible, and shipped as
`data/sample.toon.json` for development, tests and the demo before a photo is cartoonized.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

from . import mouth as m
from .cartoon import Cartoon, Line, Part, loads

SIZE = 512
SCALE = 120.0  # pixels per inter-ocular distance
CENTRE = np.array([256.0, 250.0])


def build_sample() -> Cartoon:
    """Draw the sample cartoon from the mean face (the shipped JSON is this, saved)."""
    lm = m.MEAN_FACE * SCALE + CENTRE
    lip = m.MouthFrame.of(lm[48:68]).from_canonical(m.NEUTRAL_LIP)

    def eye(idx: slice, name: str) -> Part:
        p = lm[idx]
        centre = p.mean(axis=0)
        radius = 0.42 * np.ptp(p[:, 1]) + 0.1 * np.ptp(p[:, 0]) * 0.5
        ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
        iris = centre + radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        return Part(name, [
            Line("upper_lid", p[[0, 1, 2, 3]], width=3.2, taper=(0.25, 0.35)),
            Line("lower_lid", p[[3, 4, 5, 0]], width=1.8, taper=(0.35, 0.35)),
            Line("iris", iris, width=2.2, closed=True),
        ])

    def brow(idx: slice, name: str, start_thick: bool) -> Part:
        taper = (0.15, 0.6) if start_thick else (0.6, 0.15)
        return Part(name, [Line("brow", lm[idx], width=5.0, taper=taper)])

    nose = lm[27:36]
    wing_l = np.array([nose[4] + [-6, -14], nose[4] + [-12, -2], nose[4] + [-4, 6]])
    wing_r = np.array([nose[8] + [6, -14], nose[8] + [12, -2], nose[8] + [4, 6]])

    jaw = lm[0:17]
    top = lm[19:25].mean(axis=0)[1] - 0.45 * SCALE
    head_w = (jaw[16, 0] - jaw[0, 0]) / 2
    cx = (jaw[16, 0] + jaw[0, 0]) / 2
    ang = np.linspace(np.pi * 1.08, -0.08 * np.pi, 11)
    crown_cy = lm[27, 1] - 0.05 * SCALE
    back = np.stack([cx + 1.12 * head_w * np.cos(ang),
                     crown_cy - (crown_cy - top + 0.35 * SCALE) * np.sin(ang)], axis=1)
    fringe = np.array([jaw[0] + [4, -18], [cx - 0.45 * head_w, top + 0.2 * SCALE],
                       [cx + 0.1 * head_w, top + 0.08 * SCALE],
                       [cx + 0.6 * head_w, top + 0.28 * SCALE], jaw[16] + [-4, -18]])

    parts = {
        "hair": Part("hair", [Line("back", back, width=4.0, taper=(0.4, 0.4), splits=(5,)),
                              Line("fringe", fringe, width=3.0, taper=(0.3, 0.3))], fill="hair"),
        "face": Part("face", [Line("contour", jaw, width=4.0, taper=(0.25, 0.25),
                                   splits=(5, 11))], fill="skin"),
        "brow_left": brow(slice(17, 22), "brow_left", start_thick=False),
        "brow_right": brow(slice(22, 27), "brow_right", start_thick=True),
        "eye_left": eye(slice(36, 42), "eye_left"),
        "eye_right": eye(slice(42, 48), "eye_right"),
        "nose": Part("nose", [
            Line("tip", nose[[4, 5, 6, 7, 8]], width=2.6, taper=(0.4, 0.4)),
            Line("wing_left", wing_l, width=2.4, taper=(0.3, 0.5)),
            Line("wing_right", wing_r, width=2.4, taper=(0.3, 0.5)),
        ]),
        "mouth": Part("mouth", [
            Line("upper_lip", lip[list(m.OUTER_UPPER)], width=1.6, taper=(0.4, 0.4),
                 lip_indices=m.OUTER_UPPER),
            Line("lower_lip", lip[list(m.OUTER_LOWER)], width=2.4, taper=(0.4, 0.4),
                 lip_indices=m.OUTER_LOWER),
            Line("inner_upper", lip[[0, *m.INNER_UPPER_LINE, 6]], width=3.0, taper=(0.3, 0.3),
                 lip_indices=(0, *m.INNER_UPPER_LINE, 6)),
            Line("inner_lower", lip[[6, 16, 17, 18, 19, 12, 0]], width=2.0, taper=(0.3, 0.3),
                 lip_indices=(6, 16, 17, 18, 19, 12, 0)),
        ], lip=lip, fill="lips"),
    }
    return Cartoon(SIZE, SIZE, parts, landmarks=lm, style="sample",
                   generator="pictoon.protocol.sample", meta={"title": "pictoon sample"})


def sample_cartoon() -> Cartoon:
    """The shipped sample cartoon, read from the package."""
    text = resources.files("pictoon.protocol").joinpath("data/sample.toon.json").read_text()
    return loads(text)
