"""Template matching: the expected sketch T' becomes vector lines (paper, section 1).

Each line's solution lies in a small region of the aligned frame and has few control points,
so, per line: sample candidates from its Gaussian prior p(theta_i), keep the one that best
matches T', refine it by a local pattern search, and switch it on or off by comparing
p(c_i = 1) p(score | drawn) with p(c_i = 0) p(score | not drawn).

A candidate's fit is J = BETA * s - 0.5 * Mahalanobis^2, where s is the mean of T' along the
curve; all candidates of a line are scored at once (curves are a fixed basis times control
points), so matching a whole template takes a few tens of milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Mapping, Sequence

import cv2
import numpy as np

from pictoon.protocol.cartoon import Part

from .draw import ink
from .line_template import LinePrior, TemplatePriors

BETA = 40.0
"""Weight of the sketch against the prior: a mean-T' gain of 0.05 pays for one unit of
squared Mahalanobis distance."""
CANDIDATES = 192
STEPS = (2.0, 1.0, 0.5)  # local-search step sizes, aligned-frame pixels
SAMPLES = 8  # curve samples per control-point segment
MIN_SCORE_SD = 0.03


@dataclass(frozen=True)
class LineFit:
    """A matched line: control points, mean T' along it, fit J, and the switch decided."""

    points: np.ndarray
    score: float
    fit: float
    on: bool
    log_odds: float


# -- curves as a fixed linear basis -----------------------------------------------------------
@lru_cache(maxsize=64)
def curve_basis(n: int, closed: bool = False, samples: int = SAMPLES) -> np.ndarray:
    """(`samples`, n) matrix taking `n` control points to samples of their uniform Catmull-Rom
    curve, round the loop when `closed` (the drawn curve is the centripetal kind; for scoring the
    two agree within a pixel)."""
    if n < 2:
        return np.ones((1, max(n, 1)))
    u = np.linspace(0.0, 1.0, samples, endpoint=False)
    w = 0.5 * np.stack([-u ** 3 + 2 * u ** 2 - u, 3 * u ** 3 - 5 * u ** 2 + 2,
                        -3 * u ** 3 + 4 * u ** 2 + u, u ** 3 - u ** 2], axis=1)  # (s, 4)
    segments = n if closed else n - 1
    rows = []
    for seg in range(segments):
        idx = [seg - 1, seg, seg + 1, seg + 2]
        for k in range(samples):
            row = np.zeros(n)
            for j, i in enumerate(idx):
                if closed:
                    row[i % n] += w[k, j]
                elif i < 0:  # phantom end points mirror the first/last segment
                    row[0] += 2 * w[k, j]
                    row[1] -= w[k, j]
                elif i >= n:
                    row[n - 1] += 2 * w[k, j]
                    row[n - 2] -= w[k, j]
                else:
                    row[i] += w[k, j]
            rows.append(row)
    end = np.zeros(n)
    end[0 if closed else n - 1] = 1.0
    rows.append(end)
    return np.array(rows)


def bilinear(shape: tuple[int, int], pts: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Where and how much the bilinear value at `pts` (..., 2; x, y) of an image of `shape`
    (h, w) reads: four flat indices into the image padded by one zero pixel each side (so a
    point off the image reads 0) and four weights, each (...). Worked out once, it serves
    every image of that shape sampled at the same points (`gather`)."""
    h, w = shape
    x, y = pts[..., 0], pts[..., 1]
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0
    # columns x0, x0 + 1 and rows y0, y0 + 1 in the padded frame, held in the zero border
    cols = [np.minimum(np.maximum(x0 + d, 0), w + 1) for d in (1, 2)]
    rows = [np.minimum(np.maximum(y0 + d, 0), h + 1) * (w + 2) for d in (1, 2)]
    index = [rows[0] + cols[0], rows[0] + cols[1], rows[1] + cols[0], rows[1] + cols[1]]
    weights = [(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy]
    return index, weights


def gather(img: np.ndarray, where: tuple[list[np.ndarray], list[np.ndarray]]) -> np.ndarray:
    """The bilinear values of `img` (h, w) at the points `bilinear` worked out `where`, (...)."""
    h, w = img.shape
    padded = np.zeros((h + 2, w + 2), img.dtype)
    padded[1:-1, 1:-1] = img
    flat = padded.ravel()
    index, weights = where
    out = np.zeros(index[0].shape, np.float64)
    for i, wt in zip(index, weights):
        out += flat[i] * wt
    return out


def sample_image(img: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Bilinear values of `img` (h, w) at `pts` (..., 2; x, y), zero outside; (...)."""
    return gather(img, bilinear(img.shape, pts))


def curve_scores(img: np.ndarray, thetas: np.ndarray, closed: bool = False,
                 claimed: np.ndarray | None = None) -> np.ndarray:
    """Mean of `img` along each candidate's curve (round the loop when `closed`); `thetas` is (K, n,
    2), the result (K,).

    Samples on `claimed` pixels (ink of lines already matched) do not count: the mean is over the
    free samples, but over at least half of the curve, so a line lying on another's ink gains
    nothing from it."""
    basis = curve_basis(thetas.shape[1], closed)
    curves = np.einsum("mn,knd->kmd", basis, thetas)
    where = bilinear(img.shape, curves)
    values = gather(img, where)
    if claimed is None:
        return values.mean(axis=1)
    free = 1.0 - gather(claimed, where)
    return (values * free).sum(axis=1) / np.maximum(free.sum(axis=1), 0.5 * curves.shape[1])


# -- one line ----------------------------------------------------------------------------------
def fit_line(img: np.ndarray, mean: np.ndarray, cov: np.ndarray, closed: bool = False,
             claimed: np.ndarray | None = None, rng: np.random.Generator | None = None,
             candidates: int = CANDIDATES, beta: float = BETA, steps: Sequence[float] = STEPS
             ) -> tuple[np.ndarray, float, float]:
    """The control points best matching `img` under the Gaussian (`mean` (n, 2), `cov`), round the
    loop when `closed`, ink on `claimed` pixels not counting: `candidates` sampled from `rng`,
    then pattern search over `steps`, each scored J = `beta` × the mean ink along its curve −
    half its Mahalanobis distance under the prior. Returns (points, mean img along the curve, fit
    J)."""
    rng = rng or np.random.default_rng(0)
    mean = np.asarray(mean, np.float64)
    n = len(mean)
    chol = np.linalg.cholesky(cov + 1e-9 * np.eye(len(cov)))
    prec = np.linalg.inv(cov + 1e-9 * np.eye(len(cov)))

    def fit(thetas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = thetas.reshape(len(thetas), -1) - mean.ravel()
        maha = np.einsum("ki,ij,kj->k", d, prec, d)
        s = curve_scores(img, thetas, closed, claimed)
        return beta * s - 0.5 * maha, s

    z = rng.standard_normal((candidates, 2 * n))
    thetas = np.concatenate([mean[None], (mean.ravel() + z @ chol.T).reshape(-1, n, 2)])
    j, s = fit(thetas)
    best = int(np.argmax(j))
    theta, jb, sb = thetas[best].copy(), j[best], s[best]
    # pattern search: every coordinate +-step, and the whole line shifted +-step
    moves = np.concatenate([np.eye(2 * n), -np.eye(2 * n)]).reshape(-1, n, 2)
    shifts = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], np.float64)[:, None, :].repeat(n, 1)
    moves = np.concatenate([moves, shifts])
    for step in steps:
        for _ in range(8):
            trial = theta[None] + step * moves
            jt, st = fit(trial)
            k = int(np.argmax(jt))
            if jt[k] <= jb + 1e-9:
                break
            theta, jb, sb = trial[k], jt[k], st[k]
    return theta, float(sb), float(jb)


def _log_normal(x: float, mu: float, sd: float) -> float:
    sd = max(sd, MIN_SCORE_SD)
    return -0.5 * ((x - mu) / sd) ** 2 - np.log(sd)


def decide(lp: LinePrior, score: float) -> tuple[bool, float]:
    """c_i for the line prior `lp` from its match `score`, likelihood x prior: (on, log-odds of on
    against off)."""
    p = float(np.clip(lp.p_on, 1e-3, 1 - 1e-3))
    lo = (np.log(p) - np.log(1 - p) + _log_normal(score, *lp.score_on)
          - _log_normal(score, *lp.score_off))
    return bool(lo > 0), float(lo)


def match_line(img: np.ndarray, lp: LinePrior, rng: np.random.Generator | None = None,
               claimed: np.ndarray | None = None) -> LineFit:
    """The line of prior `lp` matched to `img` (with `rng` for the candidates; `claimed` ink does
    not count); mouth lines keep the lip and are only switched."""
    if lp.lip_indices is not None:
        s = float(curve_scores(img, lp.mean[None], lp.closed)[0])
        on, lo = decide(lp, s)
        return LineFit(lp.mean.copy(), s, BETA * s, on, lo)
    pts, s, j = fit_line(img, lp.mean, lp.cov, lp.closed, claimed, rng)
    on, lo = decide(lp, s)
    return LineFit(pts, s, j, on, lo)


def prepare(t_prime: np.ndarray) -> np.ndarray:
    """The expected sketch `t_prime` (H, W) as matched: float64, lightly blurred so the local search
    sees a slope."""
    t = np.asarray(t_prime, np.float64)
    return cv2.GaussianBlur(t, (0, 0), 1.0)


def match_template(t_prime: np.ndarray, priors: TemplatePriors, seed: int = 0
                   ) -> dict[str, Part]:
    """Vector lines of every template part from the expected sketch `t_prime` (H, W, aligned frame)
    under the style's `priors`, candidates drawn from `seed`.

    Returns protocol `Part`s in the aligned frame; the mouth keeps the style's neutral lip and its
    lines index it. Hair is not matched here (see `hair.py`)."""
    fits = match_lines(prepare(t_prime), priors, np.random.default_rng(seed))
    parts = priors.parts({k: f.points for k, f in fits.items()},
                         {k: f.on for k, f in fits.items()})
    return follow_lids(parts, priors, priors.lid_follow)


EYES = ("eye_left", "eye_right")
LIDS = ("upper_lid", "lower_lid")


def follow_lids(parts: Mapping[str, Part], priors: TemplatePriors, share: float
                ) -> dict[str, Part]:
    """Copies of the aligned-frame `parts` whose eyelids have moved the `share` (0-1) of the way
    from where they were matched to their prior means, the template the warp lays on the photo's
    eye landmarks (`TemplatePriors.lid_follow`): matched on a sketch of the mean eye, the lids
    flatten every eye by a share unrelated to the photo's. A drawn double eyelid moves as its
    upper lid does on average, so the lid does not cross it."""
    out = dict(parts)
    if share == 0.0:
        return out
    for side in EYES:
        if side not in parts:
            continue
        lines = {ln.name: ln for ln in parts[side].lines}
        moved = {}
        for name in LIDS:
            if name in lines:
                ln = lines[name]
                mean = priors[f"{side}.{name}"].mean
                moved[name] = replace(ln, points=ln.points + share * (mean - ln.points))
        if "crease" in lines and "upper_lid" in moved:
            shift = (moved["upper_lid"].points - lines["upper_lid"].points).mean(axis=0)
            moved["crease"] = replace(lines["crease"], points=lines["crease"].points + shift)
        part = parts[side]
        out[side] = replace(part, lines=[moved.get(ln.name, ln) for ln in part.lines])
    return out


def match_lines(img: np.ndarray, priors: TemplatePriors, rng: np.random.Generator
                ) -> dict[str, LineFit]:
    """Every line's fit to the sketch `img` under `priors` (candidates from `rng`), main lines
    before details. Each line drawn claims its ink, and a detail does not score on claimed ink: a
    double eyelid cannot take its lid's, nor a fold the lips'. (Main lines, tightly held by their
    priors, see the whole sketch.) An ear matched flat (bulging less than half as far as its mean
    shape) lies on the jaw's or the hair's edge, not on an ear, and is switched off: it would be
    a stray line beside the face."""
    claimed = np.zeros_like(img)
    fits: dict[str, LineFit] = {}
    for lp in sorted(priors.lines, key=lambda lp: (lp.detail, -lp.p_on)):
        fits[lp.key] = f = match_line(img, lp, rng, claimed if lp.detail else None)
        if f.on and lp.name.startswith("ear") and bulge(f.points) < 0.5 * bulge(lp.mean):
            fits[lp.key] = f = replace(f, on=False, log_odds=min(f.log_odds, 0.0))
        if f.on:
            claimed = np.maximum(claimed, claim(lp, f.points, img.shape))
    return fits


def bulge(points: np.ndarray) -> float:
    """How far a line's control points stand off the chord between its ends."""
    d = points[-1] - points[0]
    n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
    return float(np.abs((points - points[0]) @ n).max())


def claim(lp: LinePrior, points: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The pixels a line of prior `lp` matched at `points` (n, 2) explains, as float32 ink of
    `shape` (H, W): its stroke, widened to T's blur."""
    ln = lp.line(points, True)
    ln.width, ln.taper = max(lp.width, 2.0) * 1.5 + 3.0, (0.0, 0.0)
    return ink([ln], shape)


def calibrate(priors: TemplatePriors,
              pairs: Sequence[tuple[np.ndarray, Mapping[str, Part]]]) -> TemplatePriors:
    """Fit each line's score distributions (drawn / not drawn) from training faces.

    `pairs` holds, per training face, T' computed without that face (leave-one-out) and the
    artist's drawing of it in the aligned frame. Groups with fewer than 3 examples keep the
    defaults. Changes and returns `priors`.
    """
    rng = np.random.default_rng(0)
    scores: dict[str, tuple[list[float], list[float]]] = {lp.key: ([], []) for lp in priors.lines}
    for t_prime, drawing in pairs:
        fits = match_lines(prepare(t_prime), priors, rng)
        for lp in priors.lines:
            part = drawing.get(lp.part)
            drawn = part is not None and any(ln.name == lp.name and ln.on for ln in part.lines)
            scores[lp.key][0 if drawn else 1].append(fits[lp.key].score)
    for lp in priors.lines:
        on, off = scores[lp.key]
        if len(on) >= 3:
            lp.score_on = (float(np.mean(on)), max(float(np.std(on)), MIN_SCORE_SD))
        if len(off) >= 3:
            lp.score_off = (float(np.mean(off)), max(float(np.std(off)), MIN_SCORE_SD))
    return priors
