"""dlib's 68-point model run in NumPy, and BlazeFace's box standing in for dlib's detector.

Real parts throughout: the installed dlib model file (its converted copy in the cache, made
by `make setup` or the first use), dlib itself as the reference, BlazeFace, and the held-out
test portraits (the box map was fitted on the training portraits only).
"""

from __future__ import annotations

import numpy as np
import pytest

from gen_fixtures import HELD_OUT, TRAIN, rgb
from pictoon.generator import blazeface
from pictoon.generator.landmarks import (BOX_FROM_EYES, LandmarkDetector, _dlib_predictor, _gray,
                                         box_from_eyes, fit_box_map, model_path)
from pictoon.generator.photo import load_photo
from pictoon.generator.predictor import ModelFileError, ShapePredictor, parse
from pictoon.protocol.face import eye_centres, interocular


@pytest.fixture(scope="module")
def numpy_predictor() -> ShapePredictor:
    return ShapePredictor.load(model_path())


@pytest.fixture(scope="module")
def dlib_predictor():
    return _dlib_predictor()


@pytest.fixture(scope="module")
def hog() -> LandmarkDetector:
    return LandmarkDetector(light=False, dlib_predictor=True)


def _boxes(photo: np.ndarray, hog: LandmarkDetector) -> list[tuple[int, int, int, int]]:
    """dlib's HOG box and BlazeFace's mapped box, as integer corners."""
    boxes = [hog._detect(_gray(photo))[0], box_from_eyes(blazeface.detect(photo)[0].keypoints)]
    return [tuple(int(round(v)) for v in b) for b in boxes]  # type: ignore[misc]


def test_numpy_gives_dlibs_landmarks_on_every_held_out_portrait(numpy_predictor, dlib_predictor, hog):
    """Same weights, same arithmetic: the very points dlib gives (within 0.01 px; they are
    integers, so equal), for dlib's box and for BlazeFace's."""
    worst = 0.0
    for name in HELD_OUT:
        photo = rgb(name)
        gray = _gray(photo)
        for box in _boxes(photo, hog):
            ours, theirs = numpy_predictor(gray, box), dlib_predictor(gray, box)
            assert ours.shape == (68, 2)
            worst = max(worst, float(np.abs(ours - theirs).max()))
    assert worst <= 0.01


def test_numpy_matches_dlib_where_the_box_reaches_past_the_photo(numpy_predictor, dlib_predictor, hog):
    """Feature pixels outside the photo read 0 in both (a face near a border, a box cut)."""
    photo = rgb(HELD_OUT[0])
    gray = _gray(photo)
    left, top, right, bottom = _boxes(photo, hog)[0]
    for dx, dy in ((-left - 20, 0), (0, -top - 15), (gray.shape[1] - right + 10, 0)):
        box = (left + dx, top + dy, right + dx, bottom + dy)
        np.testing.assert_array_equal(numpy_predictor(gray, box), dlib_predictor(gray, box))


def test_a_damaged_model_file_is_refused():
    source = model_path().read_bytes()
    with pytest.raises(ModelFileError, match="cut short"):
        parse(source[: len(source) // 1000])
    with pytest.raises(ModelFileError, match="version"):
        parse(b"\x01\x02" + source[2:4000])  # version 2


def test_the_weights_are_memory_mapped_not_read(numpy_predictor):
    assert isinstance(numpy_predictor.leaves, np.memmap)
    assert numpy_predictor.leaves.shape[:2] == (15, 500)  # 15 stages of 500 trees


def test_blazeface_boxes_give_the_landmarks_of_dlibs_boxes_within_noise(numpy_predictor, hog):
    """On the 40 held-out portraits (the map was fitted on the 41 training ones): eye and
    mouth centres within 0.01 inter-ocular distances of the dlib-detector path at the median
    and 0.03 at the 90th percentile (measured 0.005 and 0.016), a photo's farthest point
    0.06 at the median and 0.25 at most (0.043, 0.178). The dlib path moves as much when the
    photo is shifted by 2 px (0.006, 0.013; 0.043, 0.142): this is its own noise."""
    errors, worst = [], []
    for name in HELD_OUT:
        photo = rgb(name)
        gray = _gray(photo)
        ref, light = (numpy_predictor(gray, box) for box in _boxes(photo, hog))
        iod = interocular(ref)
        (a1, b1), (a2, b2) = eye_centres(ref), eye_centres(light)
        errors += [np.hypot(*(a1 - a2)) / iod, np.hypot(*(b1 - b2)) / iod,
                   np.hypot(*(ref[48:68].mean(axis=0) - light[48:68].mean(axis=0))) / iod]
        worst.append(np.hypot(*(ref - light).T).max() / iod)
    assert np.median(errors) <= 0.01 and np.percentile(errors, 90) <= 0.03
    assert np.median(worst) <= 0.06 and max(worst) <= 0.25


def test_the_box_map_is_the_training_portraits_fit(hog):
    """BOX_FROM_EYES is what `fit_box_map` gives on the training portraits (rounded)."""
    fitted = fit_box_map(hog, [rgb(n) for n in TRAIN])
    np.testing.assert_allclose(fitted, BOX_FROM_EYES, atol=0.001)


def test_the_light_detector_finds_the_portraits_and_hog_is_not_built():
    det = LandmarkDetector()
    for name in HELD_OUT[:5]:
        det.find(rgb(name))
        assert det.last_detector == "blazeface"
    assert det._hog is None  # a third of a second saved


def test_a_face_blazeface_misses_is_found_by_dlibs_detector(tmp_path):
    """A small face (about 50 px) in a wide strip of a photo: too small for the short-range
    model, whole or in squares (a third of 360 px is under its input), found by the HOG
    fallback as before."""
    from PIL import Image

    face = Image.fromarray(rgb(HELD_OUT[1])).resize((120, 147), Image.Resampling.LANCZOS)
    canvas = Image.new("RGB", (1400, 360), (200, 205, 210))
    canvas.paste(face, (900, 100))
    canvas.save(tmp_path / "small.jpg", quality=92)
    photo, _ = load_photo(tmp_path / "small.jpg")
    assert not blazeface.detect(photo) and not blazeface.detect_tiled(photo)
    det = LandmarkDetector()
    found = det.find(photo)
    assert det.last_detector == "hog" and 900 < found.points[30, 0] < 1020


def test_the_converted_copy_is_named_by_the_models_content(tmp_path):
    """The same model in another virtual environment (another path, another time) finds the
    same converted copy; a changed model gets its own."""
    import shutil

    from pictoon.generator.predictor import converted_dir

    copy = tmp_path / model_path().name
    shutil.copyfile(model_path(), copy)
    assert converted_dir(copy) == converted_dir(model_path())
    with copy.open("r+b") as f:
        f.seek(-1, 2)
        last = f.read(1)
        f.seek(-1, 2)
        f.write(bytes([last[0] ^ 1]))
    assert converted_dir(copy) != converted_dir(model_path())
