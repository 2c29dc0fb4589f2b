"""Benchmark and evaluation of the cartoon generator (issue #6).

    .venv/bin/python bench/bench_generator.py            # speed, training time, accuracy
    .venv/bin/python bench/bench_generator.py --sheet docs/img/generator_sheet.png
    .venv/bin/python bench/bench_generator.py --pictures --sheet ... --steps ...   # make pictures

Speed: cartoonize a 256 x 256 face photo with the shipped 41-pair style, landmarks included
(target 1.0 s; the paper: 2 s on a 1.4 GHz Pentium IV), per stage; the non-parametric
sampler against a plain NumPy baseline of the same estimator run in this process.
Training: `train_style` on the default style's pairs (target 60 s for 40 pairs).
Accuracy: on every portrait not used for training, how many give a cartoon, and how far the
cartoon's eyes and mouth are centred from independent estimates: the eyes from dlib's
separately trained 5-point model, the mouth (and eyes again) from the 68 landmarks.

    .venv/bin/python bench/bench_generator.py --head [--fs2k N]

    .venv/bin/python bench/bench_generator.py --process [--runs N]

    .venv/bin/python bench/bench_generator.py --process --against main [--runs N]

Per command: `pictoon cartoonize` as a whole process (start, imports, model loads, writing the
cartoon) on a 512 x 512 photo and a 16-megapixel one (targets: median 1.0 s; 2 s and 500 MB
peak memory), with two baselines timed in the same run, interleaved: a process that only
imports NumPy and OpenCV, and the previous path (dlib's HOG detector and dlib's own predictor
load) in the same command. `--against REV` replaces the second by the same command from
revision REV, installed beside this tree (`revisions.py`; this tree is installed the same
way), the two alternated run by run. Bytecode is cached as in an installed package.

Head silhouette: the cartoon's filled head (skin and hair fills) against a person mask,
above the chin, as IoU, on the held-out test portraits and on FS2K photos (research use:
measured here, nothing of them kept); the reference masks and what they are worth are
described at `person_reference`. Pose: the test portraits rolled by up to 20 degrees.
"""

from __future__ import annotations

import argparse
import functools
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
SPLIT = json.loads((ROOT / "generator" / "training" / "default" / "portraits.json").read_text())
sys.path.insert(0, str(ROOT / "tests"))
from gen_b_fixtures import above_chin, backdrop_mask, filled, iou  # noqa: E402


def face_256(name: str) -> np.ndarray:
    """A 256 x 256 face photo: the portrait's upper square, scaled."""
    import cv2

    from pictoon.generator.photo import load_photo
    img, _ = load_photo(PORTRAITS / f"{name}.jpg")
    side = min(img.shape[:2])
    return cv2.resize(img[:side, :side], (256, 256), interpolation=cv2.INTER_AREA)


def naive_expected_sketch(q, photos, drawings, k_fraction=0.25):
    """The baseline: eqs. 1-3 in plain NumPy, a 3-D stack per window offset, one OpenCV box
    filter per training pair, every drawing patch gathered by fancy indexing."""
    import cv2
    n, h, w = photos.shape
    p, r = 3, 1
    cy, cx = np.arange(1, h - 1, p), np.arange(1, w - 1, p)
    offsets = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
    k = round(k_fraction * n * len(offsets))
    pp = np.pad(photos, ((0, 0), (r, r), (r, r)), mode="edge")
    dist = np.empty((len(offsets), n, len(cy), len(cx)), np.float32)
    for j, (dy, dx) in enumerate(offsets):
        sq = (pp[:, r + dy:r + dy + h, r + dx:r + dx + w] - q[None]) ** 2
        for i in range(n):
            dist[j, i] = cv2.boxFilter(sq[i], -1, (7, 7), normalize=False)[np.ix_(cy, cx)]
    dist = np.sqrt(dist.reshape(len(offsets) * n, -1))
    near = np.argpartition(dist, k - 1, axis=0)[:k]
    cols = np.arange(dist.shape[1])
    wts = np.exp(-dist[near, cols])
    wts /= wts.sum(axis=0)
    dp = np.pad(drawings.astype(np.float32) / 255, ((0, 0), (2, 2), (2, 2)))
    off = np.array(offsets)[near // n]
    top = np.repeat(cy, len(cx))[None] + off[..., 0] + 1
    left = np.tile(cx, len(cy))[None] + off[..., 1] + 1
    ky, kx = np.divmod(np.arange(9), 3)
    patches = dp[(near % n)[..., None], top[..., None] + ky, left[..., None] + kx]
    return np.einsum("kc,kcp->cp", wts, patches)


def bench_speed(cartoonizer, names: list[str]) -> dict:
    from pictoon.generator import sampling
    photos = [face_256(n) for n in names]
    cartoonizer(photos[0])  # warm: caches, first-call costs
    totals, stages = [], {}
    for img in photos:
        t = time.perf_counter()
        r = cartoonizer(img)
        totals.append(time.perf_counter() - t)
        for k, v in r.timings.items():
            stages.setdefault(k, []).append(v)
    style = cartoonizer.style
    q = sampling.normalise(sampling.to_gray(style.aligner.to_aligned(photos[0], r.face.points)),
                           style.face_mask)
    fast, slow = [], []
    raw = np.stack([sampling.normalise(p, style.face_mask) for p in style.photos])
    for _ in range(3):
        t = time.perf_counter()
        style.sampler.expected_sketch(q)
        fast.append(time.perf_counter() - t)
        t = time.perf_counter()
        naive_expected_sketch(q, raw, style.drawings)
        slow.append(time.perf_counter() - t)
    return {"total": totals, "stages": stages, "sampler": min(fast), "baseline": min(slow)}


def bench_training() -> tuple[float, int]:
    from pictoon.generator.landmarks import default_detector
    from pictoon.generator.train import find_pairs, train_style
    pairs = find_pairs(ROOT / "generator" / "training" / "default", PORTRAITS)
    detector = default_detector()
    t = time.perf_counter()
    train_style(pairs, "bench", detector)
    return time.perf_counter() - t, len(pairs)


@functools.lru_cache(maxsize=1)
def _five_point_model():
    """dlib's 5-point model, loaded once."""
    import dlib

    from pictoon.generator.landmarks import model_path
    return dlib.shape_predictor(str(model_path("shape_predictor_5_face_landmarks.dat")))


def five_point_eyes(photo: np.ndarray, box) -> tuple[np.ndarray, np.ndarray]:
    """Eye centres from dlib's 5-point model (trained apart from the 68-point one)."""
    import dlib
    s = _five_point_model()(photo, dlib.rectangle(*(int(round(v)) for v in box)))
    q = np.array([(p.x, p.y) for p in s.parts()], float)
    eyes = sorted([q[0:2].mean(axis=0), q[2:4].mean(axis=0)], key=lambda e: e[0])
    return eyes[0], eyes[1]


def other_photos(tmp: Path) -> list[Path]:
    """Real photos that are not portraits: frames of the four GRID clips (ffmpeg) at 0.5, 1.5
    and 2.5 s, and scikit-image's astronaut."""
    import subprocess

    from PIL import Image
    from skimage import data
    out = []
    for clip in sorted((ROOT.parent / "shared" / "data" / "grid").glob("*.mpg")):
        for t in (0.5, 1.5, 2.5):
            f = tmp / f"{clip.stem}-{t}.png"
            subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-ss", str(t), "-i", str(clip),
                            "-frames:v", "1", str(f)], check=True)
            out.append(f)
    Image.fromarray(data.astronaut()).save(tmp / "astronaut.png")
    return out + [tmp / "astronaut.png"]


def evaluate(cartoonizer, names: list[str | Path]):
    """Success rate and centroid errors (inter-ocular distances) on portraits or files."""
    from pictoon.generator.photo import load_photo
    from pictoon.protocol.errors import PictoonError
    ok, failures, results = 0, [], []
    err5, err68, errm = [], [], []
    for n in names:
        photo, scale = load_photo(n if isinstance(n, Path) else PORTRAITS / f"{n}.jpg")
        try:
            r = cartoonizer(photo, scale)
        except PictoonError as exc:
            failures.append((n, str(exc)))
            continue
        ok += 1
        results.append((n, photo, r))
        c, lm, iod = r.cartoon, r.face.points, r.face.interocular
        e5 = five_point_eyes(photo, r.face.box)
        for part, idx, ref5 in (("eye_left", slice(36, 42), e5[0]), ("eye_right", slice(42, 48), e5[1])):
            centre = c.parts[part].control_points().mean(axis=0)
            err5.append(np.hypot(*(centre - ref5)) / iod)
            err68.append(np.hypot(*(centre - lm[idx].mean(axis=0))) / iod)
        centre = c.parts["mouth"].control_points().mean(axis=0)
        errm.append(np.hypot(*(centre - lm[48:68].mean(axis=0))) / iod)
    return ok, failures, results, np.array(err5), np.array(err68), np.array(errm)


OLD_PATH = """
import sys
from pictoon import main as cli
from pictoon.generator import cartoonize, landmarks
# the path before BlazeFace and the NumPy predictor: dlib's HOG detector and dlib's own load
cartoonize.default_detector = lambda: landmarks.LandmarkDetector(light=False, dlib_predictor=True)
sys.exit(cli.main(sys.argv[1:]))
"""


MAKE_PHOTOS = """
import sys
import numpy as np
from PIL import Image
src, tmp = sys.argv[1:]
im = Image.open(src).convert("RGB")
im.crop((0, 0, im.width, im.width)).resize((512, 512), Image.Resampling.LANCZOS).save(
    f"{tmp}/p512.jpg", quality=92)
big = np.asarray(im.resize((3464, 4618), Image.Resampling.LANCZOS), np.float32)
big += np.random.default_rng(0).normal(0, 4, big.shape).astype(np.float32)
Image.fromarray(np.clip(big, 0, 255).astype(np.uint8)).save(f"{tmp}/p16mp.jpg", quality=92)
"""


def process_photos(tmp: Path) -> dict[str, Path]:
    """The demo's portrait (not a training one) as a 512 x 512 photo and as a 16-megapixel
    one (3464 x 4618). The big one is an enlargement, so it gets a phone sensor's grain
    (Gaussian, sigma 4 levels) before JPEG: a smooth enlargement decodes unrealistically fast.
    Made in a child process: a child's peak memory counts its parent's at the fork, so the
    benchmark itself stays small."""
    import subprocess
    subprocess.run([sys.executable, "-c", MAKE_PHOTOS,
                    str(ROOT / "editor" / "data" / "demo" / "portrait.jpg"), str(tmp)], check=True)
    return {"512x512": tmp / "p512.jpg", "16 Mpx": tmp / "p16mp.jpg"}


def _run_process(cmd: list[str], env: dict) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds (user + system, all threads) and peak resident memory (MB,
    the child's ru_maxrss) of one process."""
    import os
    import subprocess
    t = time.perf_counter()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    elapsed = time.perf_counter() - t
    p.returncode = os.waitstatus_to_exitcode(status)
    err = p.stderr.read().decode() if p.stderr else ""
    if p.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed: {err}")
    return elapsed, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def bench_process(runs: int, against: str | None = None) -> None:
    """Print the whole-process timings of `pictoon cartoonize` (`runs` runs of each command,
    interleaved) beside the baselines: NumPy and OpenCV's import, and dlib's path or, with
    `against`, the same command from that revision."""
    import os
    import tempfile
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    py = sys.executable
    load = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="pictoon-bench-") as d:
        tmp = Path(d)
        photos = process_photos(tmp)
        envs = {"": env}
        if against:
            sys.path.insert(0, str(ROOT / "bench"))
            from revisions import export
            for tag, rev in (("this tree", None), (against, against)):
                print(f"  {tag}: {export(rev, tmp / tag.replace(' ', '_'))}")
                site = tmp / tag.replace(" ", "_") / "site"
                envs[tag] = {**env, "PYTHONPATH": str(site)}
        cmds: dict[str, tuple[list[str], dict]] = {
            "python -c 'import numpy, cv2'": ([py, "-c", "import numpy, cv2"], env)}
        for label, photo in photos.items():
            out = str(tmp / "out.toon.json")
            command = [py, "-m", "pictoon", "cartoonize", str(photo), "-o", out]
            if against:
                cmds[f"cartoonize {label}, this tree"] = (command, envs["this tree"])
                cmds[f"cartoonize {label}, {against}"] = (command, envs[against])
            else:
                cmds[f"cartoonize {label}"] = (command, env)
                cmds[f"  previous path (dlib), {label}"] = (
                    [py, "-c", OLD_PATH, "cartoonize", str(photo), "-o", out], env)
        for cmd, e in cmds.values():  # warm: bytecode written, files in the page cache
            _run_process(cmd, e)
        times: dict[str, list[float]] = {k: [] for k in cmds}
        cpu: dict[str, list[float]] = {k: [] for k in cmds}
        peaks: dict[str, float] = {k: 0.0 for k in cmds}
        for i in range(runs):  # interleaved, so that a change of load hits every row alike
            for label in list(cmds) if i % 2 == 0 else list(cmds)[::-1]:
                cmd, e = cmds[label]
                t, c, mb = _run_process(cmd, e)
                times[label].append(t)
                cpu[label].append(c)
                peaks[label] = max(peaks[label], mb)
    after = os.getloadavg()
    print(f"whole process, {runs} runs each, interleaved (load average {load[0]:.2f} before, "
          f"{after[0]:.2f} after, {os.cpu_count()} cores):")
    for label, v in times.items():
        print(f"  {label}: median {statistics.median(v):.2f} s (min {min(v):.2f}, max {max(v):.2f}),"
              f" CPU {statistics.median(cpu[label]):.2f} s, peak memory {peaks[label]:.0f} MB")
    print("  targets: median 1.0 s on 512x512; 16 Mpx 2 s and 500 MB")


LONG_HAIR = ["D000197", "B001228", "M001143", "M001188", "H001056"]
"""Portraits not trained on whose hair hangs below the jaw or covers the forehead (chosen by
eye): the studio portraits' hard case for hair."""


def person_reference(photo: np.ndarray) -> np.ndarray:
    """The reference person mask: MediaPipe's selfie segmentation run on the whole photo
    (squeezed to 256 x 256, as MediaPipe does), threshold 0.5. It is the same model the hair
    step uses, on a different crop, so after the change the IoU measures how faithfully the
    cartoon keeps the person's silhouette, not the model (and where the head's box reaches past
    the photo on every side, as on FS2K, the hair step's second framing is this very crop:
    `person.segment_person`); on the studio portraits `backdrop_mask` (no model) is a second,
    independent reference."""
    from pictoon.generator.person import segment_person
    h, w = photo.shape[:2]
    return segment_person(photo, (0, 0, w, h)) >= 0.5


def head_ious(cartoonizer, photos: list[tuple[str, np.ndarray]], backdrop: bool = False):
    """Per photo: (name, IoU of the filled head against the person mask, against the
    backdrop mask, and of the two references against each other — None without
    `backdrop`), above the chin; refused photos are left out and named."""
    from pictoon.protocol.errors import PictoonError
    rows, refused = [], []
    for name, photo in photos:
        try:
            r = cartoonizer(photo)
        except PictoonError:
            refused.append(name)
            continue
        keep = above_chin(photo.shape[:2], r.face.points)
        ref = person_reference(photo) & keep
        head = filled(r.cartoon) & keep
        plain = backdrop_mask(photo) & keep if backdrop else None
        rows.append((name, iou(head, ref), None if plain is None else iou(head, plain),
                     None if plain is None else iou(ref, plain)))
    return rows, refused


def fs2k_photos(limit: int) -> list[tuple[str, np.ndarray]]:
    """FS2K photos flagged as turned less than 30 degrees, every k-th to `limit`."""
    import csv

    from pictoon.generator.photo import load_photo
    root = ROOT.parent / "shared" / "data" / "fs2k_train"
    rows = [r for r in csv.DictReader((root / "pairs.csv").open())
            if r["frontal_within_30deg"] == "yes"]
    step = max(1, len(rows) // max(limit, 1))
    return [(r["name"], load_photo(root / r["photo"])[0]) for r in rows[::step][:limit]]


def rolled(photo: np.ndarray, degrees: float) -> np.ndarray:
    """The photo turned in its plane about its centre, the corners filled by the edge."""
    import cv2
    h, w = photo.shape[:2]
    m = cv2.getRotationMatrix2D((w / 2, h / 2), degrees, 1.0)
    return cv2.warpAffine(photo, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def report_heads(cartoonizer, fs2k: int) -> None:
    from pictoon.generator.photo import load_photo
    portraits = [(n, load_photo(PORTRAITS / f"{n}.jpg")[0]) for n in SPLIT["test"]]
    long_hair = [(n, load_photo(PORTRAITS / f"{n}.jpg")[0]) for n in LONG_HAIR]
    for label, photos, backdrop in (("held-out test portraits", portraits, True),
                                    ("long hair or bangs (portraits, by eye)", long_hair, True),
                                    (f"FS2K photos (frontal, {fs2k})", fs2k_photos(fs2k), False)):
        rows, refused = head_ious(cartoonizer, photos, backdrop)
        v = np.array([r[1] for r in rows])
        print(f"head IoU above the chin, {label}: median {np.median(v):.3f}, p10 {np.percentile(v, 10):.3f},"
              f" {100 * (v >= 0.7).mean():.0f}% >= 0.70, {(v < 0.6).sum()} below 0.60"
              f" ({len(rows)} cartoons, {len(refused)} refused)")
        worst = sorted(rows, key=lambda r: r[1])[:5]
        print("    lowest: " + ", ".join(f"{r[0]} {r[1]:.2f}" for r in worst))
        if backdrop:
            b, c = np.array([r[2] for r in rows]), np.array([r[3] for r in rows])
            print(f"    against the studio-backdrop mask (no model): median {np.median(b):.3f}, "
                  f"p10 {np.percentile(b, 10):.3f}; the two references agree at median "
                  f"{np.median(c):.3f}, min {c.min():.3f}")
    for deg in (-20, -10, 10, 20):
        rows, refused = head_ious(cartoonizer, [(n, rolled(p, deg)) for n, p in portraits])
        print(f"rolled {deg:+d} degrees: {len(rows)}/{len(portraits)} cartoons"
              + (f", head IoU median {np.median([r[1] for r in rows]):.3f}" if rows else "")
              + (f"; refused {', '.join(refused)}" if refused else ""))


def contact_sheet(results, path: Path, columns: int = 3, height: int = 180) -> None:
    """photo | expected sketch | cartoon (paper, colour) for every result, in `columns`
    columns."""
    from PIL import Image

    from pictoon.generator.report import contact_row
    from pictoon.protocol.atomic import atomic_path
    from pictoon.render.gl import render_image
    rows = []
    for _name, photo, r in results:
        paper, colour = (render_image(r.cartoon, None, "ink", t) for t in ("paper", "colour"))
        gap = np.full((paper.shape[0], max(2, paper.shape[1] // 50), 3), 255, np.uint8)
        rows.append(contact_row(photo, r.t_prime, np.hstack([paper, gap, colour]), height))
    width = max(row.shape[1] for row in rows)
    rows = [np.pad(row, ((4, 4), (0, width - row.shape[1] + 12), (0, 0)), constant_values=255)
            for row in rows]
    while len(rows) % columns:
        rows.append(np.full_like(rows[0], 255))
    per = len(rows) // columns
    sheet = np.hstack([np.vstack(rows[c * per:(c + 1) * per]) for c in range(columns)])
    with atomic_path(path) as tmp:
        img = Image.fromarray(sheet)
        if path.suffix.lower() == ".png":  # flat cartoon colours: a palette keeps it small
            img = img.quantize(128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        img.save(tmp, optimize=True, quality=88)  # quality: JPEG only


def steps_picture(results, path: Path) -> None:
    from PIL import Image

    from pictoon.generator.report import pipeline_strip
    from pictoon.protocol.atomic import atomic_path
    from pictoon.render.gl import render_image
    strips = [pipeline_strip(photo, r, render_image(r.cartoon, None, "ink", "paper"))
              for _, photo, r in results]
    width = max(s.shape[1] for s in strips)
    strips = [np.pad(s, ((0, 8), (0, width - s.shape[1]), (0, 0)), constant_values=255)
              for s in strips]
    with atomic_path(path) as tmp:
        Image.fromarray(np.vstack(strips)).save(tmp, optimize=True, quality=88)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sheet", type=Path, help="write the contact sheet of the held-out test set")
    ap.add_argument("--steps", type=Path, help="write the pipeline's steps for two test faces")
    ap.add_argument("--pictures", action="store_true",
                    help="with --sheet/--steps: only the pictures (no timings, no other sets)")
    ap.add_argument("--quick", action="store_true", help="speed only, on 10 faces")
    ap.add_argument("--head", action="store_true", help="head silhouette IoU and roll only")
    ap.add_argument("--fs2k", type=int, default=120, help="FS2K photos for --head")
    ap.add_argument("--process", action="store_true", help="whole-process command timings only")
    ap.add_argument("--runs", type=int, default=10, help="runs of each command for --process")
    ap.add_argument("--against", metavar="REV", help="--process: compare with revision REV's "
                                                     "command instead of dlib's path")
    args = ap.parse_args()
    if args.process:
        bench_process(args.runs, args.against)
        return 0
    sys.path.insert(0, str(ROOT))
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.generator.style import resolve_style

    t = time.perf_counter()
    detector = LandmarkDetector()
    t_det = time.perf_counter() - t
    t = time.perf_counter()
    style = resolve_style(None)
    cartoonizer = Cartoonizer(style, detector)
    t_style = time.perf_counter() - t
    print(f"start-up: landmark models {t_det:.2f} s, default style ({style.n_pairs} pairs) {t_style:.2f} s")
    if args.head:
        report_heads(cartoonizer, args.fs2k)
        return 0

    held = SPLIT["test"]
    if args.pictures:
        _, _, results, *_ = evaluate(cartoonizer, held)
        if args.steps:
            steps_picture(results[:2], args.steps)
        if args.sheet:
            contact_sheet(results, args.sheet)
        print(f"pictures of the {len(results)} held-out test faces: {args.steps} {args.sheet}")
        return 0
    speed = bench_speed(cartoonizer, held[:10] if args.quick else held[:30])
    med = statistics.median(speed["total"])
    print(f"cartoonize 256x256 face: median {med:.3f} s, max {max(speed['total']):.3f} s over "
          f"{len(speed['total'])} faces (target 1.0 s: {med / 1.0:.2f}x of it; paper 2 s)")
    print("  stages (median s): " + ", ".join(f"{k} {statistics.median(v):.3f}"
                                               for k, v in speed["stages"].items()))
    print(f"  sampler {speed['sampler']:.3f} s vs plain-NumPy baseline {speed['baseline']:.3f} s "
          f"({speed['baseline'] / speed['sampler']:.1f}x faster)")
    if args.quick:
        return 0
    t_train, n_pairs = bench_training()
    print(f"train-style: {n_pairs} pairs in {t_train:.1f} s, {t_train / n_pairs * 40:.1f} s per 40 "
          f"pairs (target 60 s)")

    import tempfile
    tmp = Path(tempfile.mkdtemp(prefix="pictoon-bench-"))
    for label, names in (("held-out test", SPLIT["test"]), ("held-out hard", SPLIT["test_hard"]),
                         ("not reviewed", SPLIT["not_reviewed"]),
                         ("glasses or hat", SPLIT["glasses_or_hat"]),
                         ("other real photos (GRID video frames, astronaut)", other_photos(tmp))):
        ok, failures, results, e5, e68, em = evaluate(cartoonizer, names)
        print(f"{label}: {ok}/{len(names)} cartoons ({100 * ok / len(names):.1f}%)")
        for n, why in failures:
            print(f"    {getattr(n, 'name', n)}: {why}")
        if ok:
            print(f"    eyes vs 5-point model: median {np.median(e5):.3f}, max {e5.max():.3f} IOD, "
                  f"{100 * (e5 < 0.08).mean():.1f}% within 0.08;  vs 68 landmarks: max {e68.max():.3f}")
            print(f"    mouth vs 68 landmarks: median {np.median(em):.3f}, max {em.max():.3f} IOD, "
                  f"{100 * (em < 0.08).mean():.1f}% within 0.08")
        if args.steps and label == "held-out test":
            steps_picture(results[:2], args.steps)
            print(f"    pipeline steps: {args.steps}")
        if args.sheet and label == "held-out test":
            contact_sheet(results, args.sheet)
            print(f"    contact sheet: {args.sheet} ({len(results)} faces)")
    import shutil
    shutil.rmtree(tmp)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
