"""Make `masks.json`, the everyday photos' expected masks and reference landmarks, and the
pictures to check them by eye.

    .venv/bin/python tests/data/everyday/make_masks.py [/tmp/everyday-masks]

For each real photo of `photos.json` (variants are made from these by `tests/everyday.py`):

1. **landmarks**: dlib's HOG detector and dlib's own 68-point predictor (the path the committed
   drawings use, not the cartoonizer's BlazeFace box and NumPy cascade);
2. **person**: on the GRID frames a chroma key of the blue backdrop (backdrop: hue 72-115 of
   180, saturation >= 45, value >= 35, and the frame's dark top line), a 3 x 3 opening, the
   parts joined to the photo's bottom edge, holes filled; on the other photos MediaPipe's
   selfie segmentation of the whole photo squeezed to 256 x 256 (as MediaPipe runs it; the
   cartoonizer runs the same model on a head crop), probability >= 0.5, holes filled;
3. **not head** (the neck, the clothes): the person below the jaw line (landmarks 2-14 pushed
   0.03 inter-ocular distances down; from 4 and 12, below the ears, drawn on sideways to the
   photo's edges) whose colour is likelier (Lab, a diagonal Gaussian each) the cheeks' skin or
   the clothes' (the person in the bottom 8 % of rows, less what lies within about 3 standard
   deviations of the crown's colour: hair hanging there) than the crown's (the top 0.35
   inter-ocular distances of the person over the face);
4. **corrections** (`corrections.json`, drawn by hand after looking at the pictures): polygons
   added to or taken from the person and the neck, and a hat's outline.

The masks are written as polygons (outer contours, simplified by 0.5 px), the landmarks to 0.1
px. Every photo's picture (`OUT/NAME.png`) shows the expected head (magenta), the person that
is not head (red), the hat (yellow) and the landmarks (cyan) on a pixel grid: look at each."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

import everyday  # noqa: E402
from gen_b_fixtures import above_chin  # noqa: E402


def chroma_person(rgb: np.ndarray) -> np.ndarray:
    """The person (h, w) bool of a GRID frame (h, w, 3): not the blue backdrop, joined to the
    photo's bottom edge, holes filled."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    back = (hsv[..., 0] >= 72) & (hsv[..., 0] <= 115) & (hsv[..., 1] >= 45) & (hsv[..., 2] >= 35)
    back[:2] = True  # the frames' dark top line and the corners beside it are no person
    fg = cv2.morphologyEx((~back).astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, lab, stats, _ = cv2.connectedComponentsWithStats(fg, connectivity=4)
    bottom = {int(v) for v in lab[-1] if v}
    person = np.isin(lab, sorted(bottom))
    return fill_holes(person)


def model_person(rgb: np.ndarray) -> np.ndarray:
    """The person (h, w) bool from MediaPipe's selfie segmentation of the whole photo."""
    from pictoon.generator.person import segment_person

    h, w = rgb.shape[:2]
    return fill_holes(segment_person(rgb, (0, 0, w, h)) >= 0.5)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """`mask` (h, w) bool with every hole (background not joined to the border) filled."""
    h, w = mask.shape
    pad = np.zeros((h + 2, w + 2), np.uint8)
    pad[1:-1, 1:-1] = mask
    flood = pad.copy()
    cv2.floodFill(flood, np.zeros((h + 4, w + 4), np.uint8), (0, 0), 1)
    return (pad | (1 - flood)).astype(bool)[1:-1, 1:-1]


def neck(rgb: np.ndarray, person: np.ndarray, lm: np.ndarray) -> np.ndarray:
    """What of the person (h, w) bool below the jaw line (landmarks 2-14 of `lm` (68, 2), and
    from 4 and 12, below the ears, on sideways to the photo's edges) is not hair: each pixel
    goes to the likeliest (Lab, a diagonal Gaussian each) of three colour samples: the cheeks'
    skin, the crown (the top 0.35 inter-ocular distances of the person over the face) and the
    clothes (the person in the bottom 8 % of rows, less what lies within about 3 standard
    deviations of the crown's colour: hair hanging there); skin and clothes are not head."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(lm)
    jaw = lm[2:15] + 0.03 * f.iod * f.ey
    far, out = 6 * f.iod * f.ey, 8 * f.iod * f.ex
    low = jaw[2:-2]  # landmarks 4-12, below the ears: the line runs on sideways from there
    line = np.vstack([low[0] - out, low, low[-1] + out])
    below = everyday.polygons_mask(person.shape, [np.vstack([jaw, jaw[-1] + far, jaw[0] + far]),
                                                  np.vstack([line, line[-1] + far, line[0] + far])])
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(float)
    h, w = person.shape
    ys, xs = np.mgrid[:h, :w]
    fx = ((np.stack([xs, ys], -1) - f.mid) @ f.ex) / f.iod
    over = person & (np.abs(fx) < 0.6)
    top = np.argmax(over, axis=0)
    cols = np.nonzero(over.any(axis=0))[0]
    crown = np.zeros_like(person)
    for x in cols:
        crown[top[x]:top[x] + int(0.35 * f.iod), x] = True
    crown &= over

    def distance(m: np.ndarray) -> np.ndarray:  # minus twice a diagonal Gaussian's log-likelihood
        v = lab[m]
        mu, sd = v.mean(0), v.std(0) + 2.0
        return (((lab - mu) / sd) ** 2).sum(-1) + 2 * np.log(sd).sum()

    skin = everyday.polygons_mask(person.shape, [lm[[1, 2, 3, 31, 39]], lm[[15, 14, 13, 35, 42]]])
    hair = distance(crown)
    far_hair = hair - hair[crown].min() > 27  # about 3 sd of the crown's colour in each channel
    clothes = person & (ys >= 0.92 * h) & far_hair
    dist = [distance(skin), hair] + ([distance(clothes)] if clothes.sum() > 20 else [])
    nearest = np.argmin(np.stack(dist), axis=0)
    return below & person & (nearest != 1)


def polygons(mask: np.ndarray) -> list[list[list[float]]]:
    """The outer contours of `mask` (h, w) bool as polygons of [x, y] pixels (0.5 px simplified;
    specks under 4 px left out)."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = []
    for c in contours:
        if cv2.contourArea(c) < 4:
            continue
        c = cv2.approxPolyDP(c, 0.5, True)
        out.append(c.reshape(-1, 2).astype(int).tolist())
    return out


def correct(mask: np.ndarray, fix: dict, key: str) -> np.ndarray:
    """`mask` with the hand-drawn polygons `fix[key + '_add']` added and `[key + '_remove']` taken
    away."""
    add = everyday.polygons_mask(mask.shape, fix.get(f"{key}_add", []))
    remove = everyday.polygons_mask(mask.shape, fix.get(f"{key}_remove", []))
    return (mask | add) & ~remove


def picture(rgb: np.ndarray, person, not_head, hat, lm, path: Path) -> None:
    """The check picture: the head's surroundings (600 px high) with the expected head tinted
    magenta, the person that is not head red, the hat yellow, the rest dimmed, a 25 px grid
    (every 50 px brighter, for drawing corrections) and the landmarks (cyan)."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(lm)
    h, w = person.shape
    x0, x1 = int(max(f.mid[0] - 3 * f.iod, 0)), int(min(f.mid[0] + 3 * f.iod, w))
    y0, y1 = int(max(f.mid[1] - 3 * f.iod, 0)), int(min(f.mid[1] + 3.2 * f.iod, h))
    head = person & ~not_head & above_chin(person.shape, lm)
    img = rgb.astype(float)
    img[~person] *= 0.45
    for mask, colour in ((head, (255, 0, 255)), (person & ~head, (255, 0, 0)), (hat, (255, 255, 0))):
        if mask is not None:
            img[mask] = 0.7 * img[mask] + 0.3 * np.array(colour)
    k = 600 / (y1 - y0)
    big = cv2.resize(img[y0:y1, x0:x1].astype(np.uint8), None, fx=k, fy=k,
                     interpolation=cv2.INTER_NEAREST)
    for v in range(0, max(w, h), 25):
        c = (255, 255, 255) if v % 50 == 0 else (90, 90, 90)
        if x0 <= v < x1:
            cv2.line(big, (int((v - x0) * k), 0), (int((v - x0) * k), big.shape[0]), c, 1)
        if y0 <= v < y1:
            cv2.line(big, (0, int((v - y0) * k)), (big.shape[1], int((v - y0) * k)), c, 1)
        if v % 50 == 0 and x0 <= v < x1:
            cv2.putText(big, str(v), (int((v - x0) * k) + 2, 12), 0, 0.4, (255, 255, 255), 1)
        if v % 50 == 0 and y0 <= v < y1:
            cv2.putText(big, str(v), (2, int((v - y0) * k) - 2), 0, 0.4, (255, 255, 255), 1)
    for x, y in lm:
        cv2.circle(big, (int((x - x0) * k), int((y - y0) * k)), 2, (0, 255, 255), -1)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), big[..., ::-1])


def expected(entry: dict, fix: dict, detector) -> tuple[np.ndarray, ...]:
    """The procedure above for one real photo `entry` of `photos.json` with its corrections
    `fix`: (rgb (h, w, 3), person, not_head, hat or None (h, w) bool, landmarks (68, 2)), the
    landmarks from `detector` (a `LandmarkDetector(light=False, dlib_predictor=True)`)."""
    rgb = everyday.read_photo(entry)
    lm = detector.find(rgb).points
    person = chroma_person(rgb) if entry["name"].startswith("grid-") else model_person(rgb)
    person = correct(person, fix, "person")
    not_head = correct(neck(rgb, person, lm), fix, "not_head") & person
    hat = everyday.polygons_mask(person.shape, fix["hat"]) & person if fix.get("hat") else None
    return rgb, person, not_head, hat, lm


def corrections() -> dict:
    """`corrections.json`: photo name -> its hand-drawn corrections."""
    return json.loads((HERE / "corrections.json").read_text())


def main() -> int:
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.protocol.atomic import atomic_path

    out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/everyday-masks")
    fixes = corrections()
    detector = LandmarkDetector(light=False, dlib_predictor=True)
    result = {}
    for entry in everyday.manifest()["photos"]:
        name = entry["name"]
        rgb, person, not_head, hat, lm = expected(entry, fixes.get(name, {}), detector)
        result[name] = {"landmarks": np.round(lm, 1).tolist(), "person": polygons(person),
                        "not_head": polygons(not_head),
                        "hat": polygons(hat) if hat is not None else []}
        picture(rgb, person, not_head, hat, lm, out_dir / f"{name}.png")
        print(name, "person", int(person.sum()), "neck", int(not_head.sum()),
              "hat", 0 if hat is None else int(hat.sum()))
    with atomic_path(HERE / "masks.json", ".json") as tmp:
        tmp.write_text(json.dumps(result, separators=(",", ":")) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
