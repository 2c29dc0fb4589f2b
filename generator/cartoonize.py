"""Photo → vector cartoon, the paper's six steps (section 1).

1. landmarks (BlazeFace's box, dlib's 68-point model), judged by the shape model; 2. warp to
the style's mean shape; 3. non-parametric sampling gives the expected sketch T'; 4. template
matching on T' gives the vector lines; 5. the lines are warped back to the photo; 6. the hair
contour is added, and strands inside the hair along its flow (`strands.py`; on a second
thread, beside steps 2-5); glasses, where the photo shows them, over the eyes (`glasses.py`);
the neck behind the face, read from the same person mask (`neck.py`).
The cartoon lives in the photo's pixel frame and keeps the 68 landmarks.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from pictoon.protocol.cartoon import MEAN_FACE, Cartoon, Part, mean_face_meta
from pictoon.protocol.face import interocular
from pictoon.protocol.mouth import PHOTO_MOUTH

from . import align, line_template, sampling, teeth
from .landmarks import Face, LandmarkDetector, default_detector
from .shape_model import ShapeModel, default_shape_model
from .style import Style

if TYPE_CHECKING:
    from .ears import EarFit
    from .neck import NeckFit

T = TypeVar("T")

HAIR_IOD = 80.0
"""Inter-ocular pixels the hair is segmented at: a bigger face is shrunk to it first (at a
16-megapixel photo's working size the hair took seconds; its outline gains nothing). 80
rather than 120 halves the hair's time on a 512 x 512 selfie (0.115 to 0.057 s of CPU); on
the 45 held-out and long-hair portraits enlarged 2.5 times (120 px between the eyes) the
filled head against the person mask is unchanged (median IoU 0.905 either way, p10 0.852 and
0.851) and the two heads agree at IoU 0.995 (min 0.972)."""


@dataclass
class Result:
    """A cartoon and what it was made from, for reports and contact sheets."""

    cartoon: Cartoon
    face: Face
    aligned: np.ndarray  # aligned RGB photo
    t_prime: np.ndarray  # expected sketch, aligned frame
    aligned_parts: dict[str, Part]  # the matched lines, aligned frame
    notes: list[str] = field(default_factory=list)  # things the user should be told
    timings: dict[str, float] = field(default_factory=dict)


class Cartoonizer:
    """One style, one detector, one shape model, loaded once; call it per photo."""

    def __init__(self, style: Style, detector: LandmarkDetector | None = None,
                 shape_model: ShapeModel | None = None):
        self.style = style
        self.detector = detector or default_detector()
        self.shape_model = shape_model or default_shape_model()
        # the per-style set-up (the warp's tables, the sampler's layout: a fifth of a second)
        # is done once, on a second thread, while the caller reads the photo and the face is
        # found; the first call waits for it where it needs it
        self._setup = _in_background(lambda: (style.aligner, style.sampler, style.template_priors))

    def __call__(self, photo: np.ndarray, scale: float = 1.0) -> Result:
        """Cartoonize an upright RGB photo. `scale` is how much it was shrunk on reading
        (`photo.load_photo`): the cartoon is written in the original photo's pixel frame."""
        t = {"start": time.perf_counter()}
        face = self.detector.find(photo)
        notes = [] if face.n_faces < 2 else [several_faces_note(face, photo.shape[1])]
        self.shape_model.check(face.points)
        t["landmarks"] = time.perf_counter()
        # the hair needs only the photo and the landmarks: it runs on a second thread while
        # this one samples and matches (both spend their time in NumPy and OpenCV, which let
        # go of the GIL), so on two cores its time mostly disappears from the command's
        hair_job = _in_background(lambda: self._hair(photo, face.points))
        self._setup.result()
        parts, parts_aligned, aligned, t_prime = self._lines(photo, face, t)
        # the mouth is this face's own lips (the style's are a mean's), as the photo shows it
        parts["mouth"], photo_mouth = teeth.photo_mouth(parts["mouth"], face.points,
                                                        teeth.read_mouth(photo, face.points))
        hair, colours, neck_fit, ear_fits = hair_job.result()
        if ear_fits is not None:  # the photo says which ears show, and their rims
            from .ears import apply as apply_ears

            parts["face"] = apply_ears(parts["face"], ear_fits)
        glasses, frame_colours = _glasses(photo, face.points, parts)
        neck = _neck(neck_fit, face.points, photo.shape[:2], parts, hair)
        parts = {**neck, **hair, **parts, **glasses}  # behind the face; over the eyes and brows
        colours = colours | frame_colours
        t["hair"] = time.perf_counter()  # what was left of the hair once the lines were done
        h, w, style = photo.shape[0], photo.shape[1], self.style
        meta = {"title": "pictoon cartoon", "faces_found": face.n_faces,
                MEAN_FACE: mean_face_meta(style.name, style.mean_shape),  # for caricatures
                PHOTO_MOUTH: photo_mouth}  # how far lip sync closes the drawn mouth
        if colours:
            meta["colours"] = colours
        cartoon = Cartoon(w, h, parts, landmarks=face.points, style=style.name,
                          generator="pictoon.generator", meta=meta)
        if scale != 1.0:
            cartoon = rescale(cartoon, 1.0 / scale, (round(w / scale), round(h / scale)))
        names = list(t)
        timings = {n: t[n] - t[p] for p, n in zip(names, names[1:])}
        return Result(cartoon, face, aligned, t_prime, parts_aligned, notes, timings)

    def _lines(self, photo: np.ndarray, face: Face, t: dict[str, float]
               ) -> tuple[dict[str, Part], dict[str, Part], np.ndarray, np.ndarray]:
        """Steps 2-5: the face's lines in the photo's frame and in the aligned one, the
        aligned photo and the expected sketch; `t` gets each step's end time."""
        from . import matching

        style, aligner = self.style, self.style.aligner
        aligned = aligner.to_aligned(photo, face.points)
        query = sampling.normalise(sampling.to_gray(aligned), style.face_mask)
        t["warp"] = time.perf_counter()
        t_prime = style.sampler.expected_sketch(query)
        t["sampling"] = time.perf_counter()
        parts_aligned = matching.match_template(t_prime, style.template_priors)
        t["matching"] = time.perf_counter()
        iod = interocular(face.points)
        parts = line_template.warp_parts(parts_aligned,
                                         lambda q: aligner.points_to_photo(q, face.points),
                                         iod / align.IOD)
        return parts, parts_aligned, aligned, t_prime

    def _hair(self, photo: np.ndarray, landmarks: np.ndarray
              ) -> tuple[dict[str, Part], dict[str, str], NeckFit | None,
                         dict[str, EarFit | None] | None]:
        """The hair's parts by name (`hair`, its `hair_strands`; none without a hair model or
        hair), the photo's hair and skin colours for the cartoon's fills, the neck's fit
        from the person less the hair (None without a hair model: no person mask), and the
        ears seen beside the jaw (`ears.fits`; None without a hair model: the matched ones
        stay)."""
        from . import ears, hair, hair_mask, light, ornament
        from .age_lines import age_part
        from .colours import photo_colours
        from .facial_hair import FILL, facial_hair_parts
        from .neck import measure

        model = self.style.hair_model
        k = min(1.0, HAIR_IOD / interocular(landmarks))
        if k < 1.0:  # a big face: found on a smaller copy, drawn back at full size
            import cv2

            h, w = photo.shape[:2]
            size = (max(1, round(w * k)), max(1, round(h * k)))
            photo = cv2.resize(photo, size, interpolation=cv2.INTER_AREA)
            ratio = np.array([size[0] / w, size[1] / h])
            landmarks = (landmarks + 0.5) * ratio - 0.5  # pixel centres onto pixel centres
        seg = None if model is None else hair_mask.segment(photo, landmarks, model)
        if seg is not None:  # the hair whole under a flower crown, a headband
            seg = ornament.rehair(photo, seg, landmarks, model)
        parts = ({} if seg is None
                 else hair.hair_parts(photo, seg, landmarks, self.style.strand_params))
        correction = light.measure(photo, landmarks)  # one light for every fill
        beard, beard_colour = facial_hair_parts(photo, landmarks, correction=correction)
        parts.update(beard)
        age = age_part(photo, landmarks, None if seg is None else seg.hair)
        parts.update({} if age is None else {age.name: age})
        worn = {} if seg is None or "headwear" not in parts else ornament.piece_colours(
            photo, seg, parts["headwear"], landmarks, correction)  # (before the parts move)
        found = None if seg is None else ears.fits(seg, landmarks)
        if k < 1.0:
            back = lambda q: (q + 0.5) / ratio - 0.5  # noqa: E731
            parts = line_template.warp_parts(parts, back, 1.0 / k) if parts else parts
            found = None if found is None else ears.scaled(found, back)
        colours = photo_colours(photo, seg, landmarks, correction)
        colours |= worn if colours else {}  # (a greyscale photo has none)
        fit = None if seg is None or seg.person is None else measure(seg.person & ~seg.hair, landmarks)
        return (parts, colours | ({FILL: beard_colour} if colours and beard_colour else {}), fit,
                found)


def _neck(fit: NeckFit | None, landmarks: np.ndarray, shape: tuple[int, int],
          lines: dict[str, Part], hair: dict[str, Part]) -> dict[str, Part]:
    """The `neck` part by name (none without a `fit` or below the canvas) of a face with
    `landmarks` (68, 2) in a photo of `shape` (h, w): stroked a little lighter than the face's
    contour in `lines`, its stretch under the beard in `hair` covered."""
    from .facial_hair import BEARD
    from .neck import neck_part, under_beard

    if fit is None:
        return {}
    face = lines.get("face")
    width = 0.8 * max((ln.width for ln in face.lines), default=2.0) if face else 2.0
    part = neck_part(fit, landmarks, shape, width)
    return {} if part is None else {part.name: under_beard(part, hair.get(BEARD))}


def several_faces_note(face: Face, width: int) -> str:
    """What the user is told when the photo has several faces: which one was drawn (the
    largest, and where it is across the photo `width` pixels wide), and how to pick another."""
    x = (face.box[0] + face.box[2]) / 2 / width
    where = "on the left" if x < 0.4 else "on the right" if x > 0.6 else "in the middle"
    return (f"{face.n_faces} faces found; cartoonized the largest, {where} of the photo "
            "(crop the photo to another face to draw that one)")


def _glasses(photo: np.ndarray, landmarks: np.ndarray, parts: dict[str, Part]
             ) -> tuple[dict[str, Part], dict[str, str]]:
    """The `glasses` part of the RGB `photo` (h, w, 3) with face `landmarks` (68, 2) by name
    (none where no glasses are found), its lines as heavy as its frame over the eyes' lines in
    `parts`, and its frame's and dark lenses' colours (`glasses.colours`)."""
    from .glasses import colours, glasses_part

    lids = [ln.width for n in ("eye_left", "eye_right") if n in parts for ln in parts[n].lines]
    got = glasses_part(photo, landmarks, max(lids, default=0.02 * interocular(landmarks)))
    return ({}, {}) if got is None else ({got[0].name: got[0]}, colours(got[1]))


def _in_background(work: Callable[[], T]) -> Future[T]:
    """`work()` started on a thread of its own (a daemon: an error elsewhere that ends the
    process does not wait for it); its result, or its exception, comes from the future."""
    future: Future[T] = Future()

    def run() -> None:
        try:
            future.set_result(work())
        except BaseException as exc:  # handed to whoever asks for the result
            future.set_exception(exc)

    threading.Thread(target=run, daemon=True).start()
    return future


def rescale(cartoon: Cartoon, k: float, size: tuple[int, int]) -> Cartoon:
    """The same cartoon in a frame `k` times larger (canvas `size`)."""
    parts = line_template.warp_parts(cartoon.parts, lambda q: q * k, k)
    return replace(cartoon, width=size[0], height=size[1], parts=parts,
                   landmarks=None if cartoon.landmarks is None else cartoon.landmarks * k)
