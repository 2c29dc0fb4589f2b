"""Train a lip-sync model: from real paired speech, from your own video, or the espeak recipe.

--pairs DIR (one or more folders laid out like GRID's: audio/<clip>.flac, landmarks.npz with one
(frames, 68, 2) landmark array per clip, optional align/) learns the whole model from real
mouths: the basic lip shapes, the paper's per-class Gaussians and the discriminative posterior
network, hearing each clip also as other voices and microphones (--variations). This is how the
shipped default is built (`make lipmodel`).

--video (talking-face recordings, face in view): ffmpeg extracts the audio, the 68-point
landmark model tracks your mouth in every frame, and the pairs adapt a base model to your voice
(MAP adaptation of its Gaussians, a short fine-tuning of its network); --from-scratch instead
learns everything from the videos through the --pairs recipe (needs minutes of video).

Neither: the espeak-ng recipe (synthetic speech in several languages, articulated real lips).

--model paper trains only the paper's eq. 6-7 Gaussians (no network).

Examples:
  pictoon train-lips --pairs ../shared/data/grid_s1 -o mine.lipmodel.npz
  pictoon train-lips --video talk.mp4 -o me.lipmodel.npz
  pictoon train-lips --languages en,de,fr -n 15 -o espeak.lipmodel.npz
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError


def add_arguments(parser) -> None:
    """The options of `pictoon train-lips` on `parser` (its argparse sub-parser)."""
    parser.add_argument("-o", "--out", type=Path, required=True, help="model file to write")
    src = parser.add_mutually_exclusive_group()
    src.add_argument("--pairs", type=Path, nargs="+", metavar="DIR",
                     help="folders of real paired speech (audio/, landmarks.npz)")
    src.add_argument("--video", type=Path, nargs="+", metavar="VIDEO",
                     help="talking-face recordings to train or adapt from")
    parser.add_argument("--model", choices=("net", "paper"), default="net",
                        help="posterior to train: 'net' (a causal MLP over the basic shapes, "
                             "beside the paper's Gaussians; default) or 'paper' (eq. 6-7 only)")
    parser.add_argument("--variations", type=int, default=None, metavar="N",
                        help="with --pairs: varied copies of each clip (voice, microphone, room;"
                             " default 4)")
    parser.add_argument("--epochs", type=int, default=None,
                        help="with --pairs: training passes of the posterior network (default 8)")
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


def read_video(path: Path, detector, progress: bool = False):
    """The audio (ffmpeg) and per-frame landmarks (`detector.find`) of the talking-face video at
    `path`, with a progress bar when `progress`."""
    from pictoon.daemon.audio import read_audio
    from pictoon.daemon.pairs import Recording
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
    return Recording(path.stem, audio, rate, faces, fps, speaker=str(path))


def run(args) -> int:
    """Run `pictoon train-lips` with the parsed `args`; returns the exit code."""
    from pictoon.daemon.espeak_recipe import TRACKS, CorpusRecipe, train_default
    from pictoon.progress import tqdm_progress

    name = args.out.name.split(".")[0]
    if args.pairs:
        model = _from_pairs(args, name)
    elif args.video:
        model = _from_video(args, name)
    else:
        recipe = CorpusRecipe()
        if args.languages:
            recipe.languages = tuple(x.strip() for x in args.languages.split(",") if x.strip())
        if args.renditions:
            recipe.renditions = args.renditions
        model = train_default(args.tracks or TRACKS, recipe, args.classes,
                              progress=tqdm_progress, name=name)
    if args.model == "paper":
        model = replace(model, net=None)
    model.save(args.out)
    kind = "posterior network + Gaussians" if model.net is not None else "Gaussians (eq. 6-7)"
    print(f"{args.out}: {model.model_id}, {model.n_classes} basic lip shapes, {kind}")
    return 0


def _recipe(args):
    from pictoon.daemon.learn import PairsRecipe

    recipe = PairsRecipe(classes=args.classes)
    if args.variations is not None:
        recipe = replace(recipe, variations=max(0, args.variations))
    if args.epochs is not None:
        recipe = replace(recipe, epochs=max(1, args.epochs))
    if args.model == "paper":
        recipe = replace(recipe, epochs=0)
    return recipe


def _from_pairs(args, name: str):
    from pictoon.daemon.pairs import read_pairs_folder
    from pictoon.progress import tqdm_progress

    recordings = []
    for folder in args.pairs:
        recordings += read_pairs_folder(folder, progress=tqdm_progress)
    return _learn(recordings, args, name)


def _learn(recordings, args, name: str):
    """The whole --pairs recipe on recordings (a folder's, or videos' with --from-scratch)."""
    from pictoon.daemon.learn import train_pairs
    from pictoon.progress import tqdm_progress

    return train_pairs(recordings, _recipe(args), name=name, progress=tqdm_progress,
                       log=lambda s: print(s, file=sys.stderr))


def _from_video(args, name: str):
    """Adapt the base model to the videos (or, --from-scratch, learn a new one from them)."""
    from pictoon.daemon.learn import adapt
    from pictoon.daemon.model import LipModel
    from pictoon.generator.landmarks import LandmarkDetector

    for v in args.video:
        if not v.is_file():
            raise PictoonError(f"{v}: no such file")
    base = LipModel.load(args.base)
    detector = LandmarkDetector(dlib_predictor=True)  # per video frame dlib is 5x quicker
    recordings = [read_video(v, detector, progress=True) for v in args.video]
    frames = int(sum(r.found.sum() for r in recordings))
    if frames < 25:
        raise PictoonError(f"only {frames} frames with a face found: need a talking face in view")
    if args.from_scratch:
        return _learn(recordings, args, name)
    meta = dict(base.meta, name=name, videos=[v.name for v in args.video], video_frames=frames,
                adapted_from=base.model_id)
    return adapt(replace(base, meta=meta), recordings, relevance=args.relevance)
