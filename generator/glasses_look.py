"""What found glasses look like, measured from the photo: the frame's weight, its colour, the lenses.

A thick plastic frame, a thin metal one and a rimless pair are told apart by the grey profile
across the rim the search found (`glasses.Found`): along each ray that met the rim, the dip of
the grey image there, how deep it is (against the skin either side) and how wide at half its
depth. Rimless lenses leave a faint, broken ring (a low loop, `glasses._loop`) of shallow dips;
a thick frame a wide and deep one (the dip's depth times its width, its *mass*, is large). The
frame's colour is the photo's median on the dips' pixels, pushed away from the skin beside them
(a frame one or two pixels wide is blurred into the skin round it), and dark sunglass lenses
are told by the lenses' inside, under the eyes, against the cheek just outside the rim. The
cuts were chosen on the calibration portraits and FS2K's development photos (labelled by eye,
docs/generator.md, "Glasses"); lengths in inter-ocular distances (IOD).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .colours import lab_hex

KINDS = ("thick", "thin", "rimless")
"""The frame weight classes, as drawn: heavy closed rims, light closed rims, a faint open lens
edge."""


@dataclass(frozen=True)
class LookParams:
    """How the frame is measured and drawn.

    `rimless_loop`, `rimless_depth`: a frame whose rims loop (`glasses._loop`) under the first
    and whose dips are shallower than the second (grey, 0-1) is rimless; `thick_mass`: a framed
    pair whose dips' depth times width (IOD) reaches this is thick; `dark_lens`, `lens_ratio`:
    lenses darker inside (grey) than the first and than the second times the cheek outside are
    dark (sunglasses); `dark`, `coloured`: a frame whose dips are at most `dark` of the skin's
    lightness beside them is dark, one whose dips' chroma passes the skin's by `coloured` is
    coloured, the rest light metal; `push`: how far a dark or coloured frame's colour is taken
    from the skin's beside it, past the dips' (a blurred thin frame's pixels are partly skin);
    `weights`: each kind's line width over the lids'; `bold`: below. The cuts were read off the
    calibration portraits and FS2K's photos with glasses (45, labelled thick 10, thin 24, rimless 11 by
    eye): rimless pairs loop 0.05-0.27 with dips 0.13-0.22 deep, thin frames loop 0.09-0.85
    with dips 0.15-0.34; a frame drawn heavier than it is reads worst, so `thick_mass` lies
    just above every lighter frame's mass there (at most 0.0215; the thick frames' 0.019-0.034,
    six of ten above it); a framed pair whose dips' median lightness is at most `bold` of the
    skin's beside them is thick too, however narrow its dips measure (a frame a pixel or two wide
    is blurred into the skin and never stays near-black: there thick frames' dips are 0.05-0.36
    of the skin's lightness, five of ten, thin frames' 0.43 or more, rimless 0.59, so 0.4 sits in
    the gap); the two sunglasses' insides are 0.12 and 0.17 against 0.37 or more
    for clear lenses; dark frames' dips are 0.05-0.60 of the skin's lightness (nine of 15 at
    most 0.5), light metal ones' 0.50-0.74; coloured frames hardly differ from the skin in
    chroma (the one past it, by 5.4, a light brown plastic), so most of them read light metal."""

    rimless_loop: float = 0.24
    rimless_depth: float = 0.2
    thick_mass: float = 0.0218
    bold: float = 0.4
    dark_lens: float = 0.3
    lens_ratio: float = 0.7
    dark: float = 0.5
    coloured: float = 4.0
    push: float = 1.0
    weights: tuple[float, float, float] = (1.5, 0.7, 0.4)


LOOK = LookParams()


@dataclass(frozen=True)
class FrameLook:
    """The frame as the photo shows it: its `kind` (`KINDS`), the median dip `depth` (grey,
    0-1), `width` (IOD) and `mass` (their product) across the rim, its `colour` (`#rrggbb`) and
    how it reads (`shade`: "dark", "light metal" or "coloured"), and the lenses' colour `lens`
    where they are dark (sunglasses; None for clear glass)."""

    kind: str
    depth: float
    width: float
    colour: str
    shade: str
    lens: str | None

    @property
    def mass(self) -> float:
        """The dips' depth times their width: how much ink the frame puts along the rim."""
        return self.depth * self.width


@dataclass(frozen=True)
class Profiles:
    """Grey and Lab profiles across the rim on the rays that met it: `grey` (n, k) at `rho`
    (k,) multiples of the ring about each ray's rim, `step` (n,) IOD between samples, `lab`
    (n, k, 3) the photo's colours there; `inside`, `outside` the lenses' and cheeks' greys
    (m,) under the eyes, `inside_lab` (m, 3) the lenses' colours."""

    grey: np.ndarray
    step: np.ndarray
    lab: np.ndarray
    inside: np.ndarray
    outside: np.ndarray
    inside_lab: np.ndarray


def dips(grey: np.ndarray, step: np.ndarray, reach: int = 6, side: int = 8, run: int = 25
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each profile's dip (`grey` (n, k), the rim at the middle sample): its index (n,) (the
    lowest within `reach` samples of the middle), its depth (n,) below the mean of the highest
    grey more than `side` samples to each side, and its width (n,) in IOD (`step` (n,) apart):
    the unbroken run of samples under half that depth through it, up to `run` each way; NaN
    depth where a side has no room."""
    n, k = grey.shape
    mid = k // 2
    at = mid - reach + np.argmin(grey[:, mid - reach:mid + reach + 1], axis=1)
    idx = np.arange(k)[None, :]
    low = grey[np.arange(n), at]
    left = np.where(idx < at[:, None] - side, grey, -np.inf).max(axis=1)
    right = np.where(idx > at[:, None] + side, grey, -np.inf).max(axis=1)
    depth = 0.5 * (left + right) - low
    depth = np.where(np.isfinite(depth), depth, np.nan)
    level = (low + depth / 2)[:, None]
    off = np.arange(1, run + 1)[None, :]
    rows = np.arange(n)[:, None]
    width = np.ones(n)
    for sign in (-1, 1):  # the run's samples each way, stopping at the first above half
        j = at[:, None] + sign * off
        inside = (j >= 0) & (j < k)
        below = inside & (grey[rows, np.clip(j, 0, k - 1)] < level)
        width += np.cumprod(below, axis=1).sum(axis=1)
    return at, depth, width * step


def measure(profiles: Profiles, loop: float, params: LookParams = LOOK) -> FrameLook:
    """The frame of glasses whose rims loop `loop` (`glasses._loop`), from its `profiles`."""
    at, depth, width = dips(profiles.grey, profiles.step)
    ok = np.isfinite(depth) & (depth > 0.02)
    d = float(np.median(depth[ok])) if ok.any() else 0.0
    w = float(np.median(width[ok])) if ok.any() else 0.0
    if loop < params.rimless_loop and d < params.rimless_depth:
        kind = "rimless"
    else:
        medians = _rim_and_skin(profiles.lab, at, ok)
        bold = medians is not None and medians[0][0] <= params.bold * medians[1][0]
        kind = "thick" if d * w >= params.thick_mass or bold else "thin"
    colour, shade = _colour(profiles.lab, at, ok, params)
    inside = float(np.median(profiles.inside)) if len(profiles.inside) else 1.0
    outside = float(np.median(profiles.outside)) if len(profiles.outside) else 1.0
    dark = inside < params.dark_lens and inside < params.lens_ratio * outside
    return FrameLook(kind, d, w, colour, shade, _lens(profiles) if dark else None)


def _colour(lab: np.ndarray, at: np.ndarray, ok: np.ndarray, params: LookParams
            ) -> tuple[str, str]:
    """The frame's colour and shade from the profiles' Lab colours `lab` (n, k, 3) at their dips
    `at` (n,), the rays `ok` (n,) only, against the skin's beside them: "dark" where the dips'
    median is at most `params.dark` of the skin's lightness (drawn as that median taken
    `params.push` times its distance from the skin further from it), "coloured" where its
    chroma passes the skin's by `params.coloured` (drawn so too), else "light metal" (the
    dips' own lightness, its colour mostly taken out: silver, steel, pale gold)."""
    medians = _rim_and_skin(lab, at, ok)
    if medians is None:
        return lab_hex(np.array([20.0, 0.0, 0.0])), "dark"
    rim, skin = medians
    if rim[0] <= params.dark * skin[0]:
        shade = "dark"
    elif np.hypot(*rim[1:]) >= np.hypot(*skin[1:]) + params.coloured:
        shade = "coloured"
    else:
        return lab_hex(np.array([rim[0], *(0.4 * rim[1:])])), "light metal"
    c = rim + params.push * (rim - skin)
    return lab_hex(np.array([np.clip(c[0], 5.0, 90.0), *np.clip(c[1:], -60.0, 60.0)])), shade


def _rim_and_skin(lab: np.ndarray, at: np.ndarray, ok: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray] | None:
    """The median Lab colours (3,) of the dips and of the skin beside them (the profiles' ends),
    from the profiles' colours `lab` (n, k, 3) at their dips `at` (n,), the rays `ok` (n,) only
    (None where no ray is)."""
    if not ok.any():
        return None
    rows = np.flatnonzero(ok)
    k = lab.shape[1]
    return (np.median(lab[rows, at[rows]], axis=0),
            np.median(lab[rows][:, [0, 1, k - 2, k - 1]].reshape(-1, 3), axis=0))


def _lens(profiles: Profiles) -> str:
    """A dark lens's colour: the photo's median inside the lenses, under the eyes."""
    return lab_hex(np.median(profiles.inside_lab, axis=0))


def to_lab(rgb: np.ndarray) -> np.ndarray:
    """An RGB (..., 3) uint8 array as CIE Lab, L 0-100 (OpenCV's float scale)."""
    flat = np.asarray(rgb, np.float32).reshape(-1, 1, 3) / 255.0
    return cv2.cvtColor(flat, cv2.COLOR_RGB2LAB).reshape(np.shape(rgb))
