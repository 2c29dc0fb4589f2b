"""Pictures for looking at a style: its training report and the generator's contact sheets."""

from __future__ import annotations

import os

import numpy as np

from . import align, draw
from .style import Style


def style_report(style: Style, path: str | os.PathLike, pairs: int = 6) -> None:
    """A PNG at `path` with the mean shape and the template priors of `style` (each line's mean, its
    control points' 2-sigma ellipses, and p(on) as the line's opacity) beside `pairs` training
    pairs (aligned photo over its drawing)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    from pictoon.protocol.atomic import atomic_path

    priors = style.template_priors
    n = min(pairs, style.n_pairs)
    fig = plt.figure(figsize=(4 + 1.6 * n, 4.6), dpi=110)
    ax = fig.add_axes((0.01, 0.0, 3.9 / (4 + 1.6 * n), 0.9))
    ax.set_title(f"style '{style.name}': {style.n_pairs} pairs\nmean shape (blue), line priors: "
                 "mean, 2-sigma points (red), opacity = p(on)", fontsize=7, loc="left")
    ax.imshow(np.full((align.SIZE, align.SIZE), 255, np.uint8), cmap="gray", vmin=0, vmax=255)
    ax.plot(*style.mean_shape.T, ".", color="#3070c0", ms=2.5)
    from pictoon.protocol.geometry import catmull_rom

    for lp in priors.lines:
        curve = catmull_rom(lp.mean, lp.closed)
        ax.plot(*curve.T, color="black", lw=1.2, alpha=0.15 + 0.85 * lp.p_on)
        if lp.lip_indices is not None:
            continue
        for j, pt in enumerate(lp.mean):
            c = lp.cov[2 * j:2 * j + 2, 2 * j:2 * j + 2]
            vals, vecs = np.linalg.eigh(c)
            ang = np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1]))
            ax.add_patch(Ellipse(pt, 4 * np.sqrt(max(vals[1], 0)), 4 * np.sqrt(max(vals[0], 0)),
                                 angle=ang, fill=False, color="#d04020", lw=0.5))
    y0, y1, x0, x1 = align.face_box(style.mean_shape)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y1, y0)
    ax.set_axis_off()
    for i in range(n):
        sub = fig.add_axes(((4 + 1.6 * i) / (4 + 1.6 * n), 0.0, 1.6 / (4 + 1.6 * n), 0.92))
        photo = style.photos[i]
        ink = style.drawings[i].astype(np.float32) / 255
        both = np.vstack([photo, np.round(255 * (1 - ink)).astype(np.uint8)])
        sub.imshow(both, cmap="gray", vmin=0, vmax=255)
        sub.set_title(str(style.info.get("pairs", [""] * n)[i]), fontsize=6)
        sub.set_axis_off()
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def contact_row(photo: np.ndarray, t_prime: np.ndarray, cartoon_rgb: np.ndarray,
                height: int = 200) -> np.ndarray:
    """`photo` | expected sketch `t_prime` | `cartoon_rgb`, each scaled to `height` rows, side by
    side (uint8 RGB)."""
    import cv2

    def fit(img: np.ndarray) -> np.ndarray:
        img = img if img.ndim == 3 else np.repeat(img[..., None], 3, axis=2)
        h, w = img.shape[:2]
        return cv2.resize(img, (max(1, round(w * height / h)), height), interpolation=cv2.INTER_AREA)

    sketch = np.round(255 * (1 - np.clip(t_prime, 0, 1))).astype(np.uint8)
    gap = np.full((height, 4, 3), 255, np.uint8)
    return np.hstack([fit(photo), gap, fit(sketch), gap, fit(cartoon_rgb)])


def ink_picture(parts, shape: tuple[int, int]) -> np.ndarray:
    """Black lines of `parts` on white, an (H, W, 3) uint8 picture of `shape` (H, W), CPU only
    (for sheets where OpenGL is not wanted)."""
    a = draw.ink(parts, shape)
    return np.repeat(np.round(255 * (1 - a)).astype(np.uint8)[..., None], 3, axis=2)


def pipeline_strip(photo: np.ndarray, result, cartoon_rgb: np.ndarray, height: int = 240
                   ) -> np.ndarray:
    """The paper's steps for one face, each `height` rows: `photo` with landmarks | aligned photo |
    expected sketch T' | lines matched on T' (aligned frame) | `cartoon_rgb`, from the
    cartoonizer's `result`."""
    import cv2

    marked = photo.copy()
    for x, y in result.face.points:
        cv2.circle(marked, (int(round(x)), int(round(y))), max(1, photo.shape[0] // 200),
                   (255, 60, 0), -1, cv2.LINE_AA)
    t = np.round(255 * (1 - np.clip(result.t_prime, 0, 1))).astype(np.uint8)
    matched = draw.overlay(np.repeat(t[..., None], 3, axis=2), result.aligned_parts,
                           (220, 40, 0), 0.85)
    panels = [marked, result.aligned, np.repeat(t[..., None], 3, axis=2), matched, cartoon_rgb]
    out = []
    for img in panels:
        h, w = img.shape[:2]
        out.append(cv2.resize(img, (max(1, round(w * height / h)), height),
                              interpolation=cv2.INTER_AREA))
        out.append(np.full((height, 6, 3), 255, np.uint8))
    return np.hstack(out[:-1])
