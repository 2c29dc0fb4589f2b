"""Train a lip-sync model: the default recipe (espeak-ng corpus), or from your own video.

Without --video this runs the default model's recipe (real mouth tracks for the basic lip
shapes, espeak-ng speech in several languages for the audio model) with the choices you give.
With --video (one or more talking-face recordings, face in view), ffmpeg extracts the audio,
the 68-point landmark model tracks your mouth in every frame, and the pairs adapt a base model
to your voice (MAP adaptation of its audio Gaussians); --from-scratch instead learns the basic
lip shapes from your own mouth too (needs minutes of video, not seconds).

Examples:
  pictoon train-lips --video talk.mp4 -o me.lipmodel.npz
  pictoon train-lips --languages en,de,fr -n 15 -o my.lipmodel.npz
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError


def add_arguments(parser) -> None:
    parser.add_argument("-o", "--out", type=Path, required=True, help="model file to write")
    parser.add_argument("--video", type=Path, nargs="+", metavar="VIDEO",
                        help="talking-face recordings to train or adapt from")
    parser.add_argument("--base", type=Path, default=None,
                        help="model to adapt with --video (default: the shipped model)")
    parser.add_argument("--from-scratch", action="store_true",
                        help="with --video: learn the basic lip shapes from the video too")
    parser.add_argument("--relevance", type=float, default=16.0,
                        help="with --video: MAP relevance factor, frames of the base model's "
                             "evidence per class (default 16)")
    parser.add_argument("-n", "--classes", type=int, default=None,
                        help="fix the number of basic lip shapes (default: chosen by MDL)")
    parser.add_argument("--languages", default=None,
                        help="espeak-ng languages of the corpus, comma-separated "
                             "(default: the default model's)")
    parser.add_argument("--renditions", type=int, default=None,
                        help="spoken versions of each sentence (default 6)")
    parser.add_argument("--tracks", type=Path, default=None,
                        help="real mouth-track archive for the lip shapes "
                             "(default: ../shared/data/mouth_tracks/…)")


@dataclass
class VideoTrack:
    """A recording: its audio and the 68 landmarks per video frame (NaN where no face)."""

    audio: np.ndarray
    rate: int
    fps: float
    faces: np.ndarray  # (frames, 68, 2)

    @property
    def found(self) -> np.ndarray:
        return np.isfinite(self.faces[:, 0, 0])


def _probe_video(path: Path) -> tuple[int, int, float]:
    out = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                          "stream=width,height,r_frame_rate", "-of", "csv=p=0", str(path)],
                         capture_output=True, text=True)
    try:
        w, h, rate = out.stdout.strip().splitlines()[0].split(",")
        num, den = rate.split("/")
        return int(w), int(h), float(num) / float(den)
    except (ValueError, IndexError, ZeroDivisionError):
        raise PictoonError(f"{path}: no readable video stream") from None


def read_video(path: Path, detector, progress: bool = False) -> VideoTrack:
    """Audio (ffmpeg) and per-frame landmarks (`detector.find`) of a talking-face video."""
    from pictoon.daemon.audio import read_audio
    from pictoon.generator.landmarks import FaceError

    path = Path(path)
    audio, rate = read_audio(path)
    w, h, fps = _probe_video(path)
    run = subprocess.run(["ffmpeg", "-v", "error", "-nostdin", "-i", str(path), "-map", "0:v:0",
                          "-f", "rawvideo", "-pix_fmt", "rgb24", "-"], capture_output=True)
    if run.returncode != 0:
        raise PictoonError(f"{path}: cannot decode video")
    frames = np.frombuffer(run.stdout, np.uint8)
    frames = frames[: frames.size // (w * h * 3) * (w * h * 3)].reshape(-1, h, w, 3)
    faces = np.full((len(frames), 68, 2), np.nan)
    it = frames
    if progress:
        from tqdm import tqdm
        it = tqdm(frames, desc=f"landmarks {path.name}", unit="frame", file=sys.stderr)
    for i, frame in enumerate(it):
        try:
            faces[i] = detector.find(frame).points
        except FaceError:
            pass
    return VideoTrack(audio, rate, fps, faces)


def video_pairs(tracks: list[VideoTrack], cfg):
    """Training pairs from recordings: audio features per 40 ms frame, and the canonical lips
    of the video frame at each audio frame's time (frames without a face are dropped)."""
    from pictoon.daemon.corpus import frame_times
    from pictoon.daemon.features import FeatureBatch, FeatureStream
    from pictoon.daemon.lipspace import canonical_track
    from pictoon.daemon.train import Pair

    pairs = []
    for tr in tracks:
        found = tr.found
        if found.sum() < 10:
            continue
        lips = np.full((len(tr.faces), 20, 2), np.nan)
        lips[found] = canonical_track(tr.faces[found])
        feats = FeatureStream(cfg, tr.rate).push(tr.audio)
        frame = np.clip(np.round(frame_times(len(feats), cfg) * tr.fps - 0.5).astype(int), 0,
                        len(lips) - 1)
        keep = found[frame]
        pairs.append(Pair(FeatureBatch(feats.raw[keep], feats.level[keep], feats.voice[keep]),
                          lips[frame[keep]]))
    return pairs


def run(args) -> int:
    from pictoon.daemon.build_default import TRACKS, CorpusRecipe, tqdm_progress, train_default

    name = args.out.name.split(".")[0]
    if args.video:
        model = _from_video(args, name)
    else:
        recipe = CorpusRecipe()
        if args.languages:
            recipe.languages = tuple(x.strip() for x in args.languages.split(",") if x.strip())
        if args.renditions:
            recipe.renditions = args.renditions
        model = train_default(args.tracks or TRACKS, recipe, args.classes,
                              progress=tqdm_progress, name=name)
    model.save(args.out)
    print(f"{args.out}: {model.model_id}, {model.n_classes} basic lip shapes")
    return 0


def _from_video(args, name: str):
    """Adapt the base model to the videos (or, --from-scratch, learn a new one from them)."""
    from dataclasses import replace

    from pictoon.daemon.model import LipModel
    from pictoon.daemon.train import fit_audio, lip_mixture, lip_model
    from pictoon.generator.landmarks import LandmarkDetector

    for v in args.video:
        if not v.is_file():
            raise PictoonError(f"{v}: no such file")
    base = LipModel.load(args.base)
    detector = LandmarkDetector()
    pairs = video_pairs([read_video(v, detector, progress=True) for v in args.video],
                        base.features)
    frames = sum(len(p.lips) for p in pairs)
    if frames < 25:
        raise PictoonError(f"only {frames} frames with a face found: need a talking face in view")
    meta = dict(base.meta, name=name, videos=[v.name for v in args.video], video_frames=frames,
                adapted_from=None if args.from_scratch else base.model_id)
    if not args.from_scratch:
        return fit_audio(replace(base, meta=meta), pairs, relevance=args.relevance)
    lips = np.vstack([p.lips for p in pairs])
    mean, basis, mix, table = lip_mixture(lips, n_classes=args.classes, every=1,
                                          k_max=min(30, frames // 40 + 2))
    meta["lip_shapes"] = {"source": "video", "frames": frames, "n": mix.k,
                          "order_selection": "fixed" if args.classes else "MDL",
                          "mdl": [[k, round(s, 1)] for k, s in table]}
    return fit_audio(lip_model(base.features, mean, basis, mix, meta, base.smoothing), pairs)
