"""Face detection, landmarks and photo reading on real portraits and real damaged files."""

from __future__ import annotations

import numpy as np
import pytest

from gen_fixtures import HELD_OUT, ROOT, make_bad_inputs, no_face, portrait, rgb, save, side_view
from pictoon.generator.landmarks import (Face, FaceError, LandmarkDetector, NoFaceError,
                                         default_detector, find_landmarks, model_path)
from pictoon.generator.photo import PhotoError, load_photo
from pictoon.protocol.errors import PictoonError


@pytest.fixture(scope="module")
def detector() -> LandmarkDetector:
    return default_detector()


@pytest.fixture(scope="module")
def bad(tmp_path_factory):
    return make_bad_inputs(tmp_path_factory.mktemp("bad"))


def test_the_68_point_model_ships_with_face_recognition_models():
    path = model_path()
    assert path.name == "shape_predictor_68_face_landmarks.dat" and path.stat().st_size > 50e6


@pytest.mark.parametrize("name", HELD_OUT[:3])
def test_landmarks_of_a_real_portrait_form_a_face(detector, name):
    face = detector.find(rgb(name))
    p = face.points
    assert isinstance(face, Face) and p.shape == (68, 2) and face.n_faces == 1
    left, right = face.eye_centres
    assert left[0] < p[30, 0] < right[0]  # nose tip between the eyes
    assert max(left[1], right[1]) < p[30, 1] < p[51, 1] < p[8, 1]  # eyes, nose, lip, chin
    assert 30 < face.interocular < 70  # 225 x 275 portraits
    x0, y0, x1, y1 = face.box
    assert x0 < p[30, 0] < x1 and y0 < p[30, 1] < y1


def test_the_detector_is_loaded_once(detector):
    assert default_detector() is detector
    face = find_landmarks(rgb(HELD_OUT[0]))
    np.testing.assert_allclose(face.points, detector.find(rgb(HELD_OUT[0])).points)


def test_two_faces_give_the_largest_and_say_how_many(detector, bad):
    photo, _ = load_photo(bad["two_faces"])
    face = detector.find(photo)
    assert face.n_faces == 2
    assert face.points[:, 0].max() < 225  # the big one, on the left
    assert len(detector.find_all(photo)) == 2


def _shot(detector, faces: list[tuple[int, float]]) -> np.ndarray:
    """A 1920 x 1080 shot of held-out portraits on a grey wall, one per (x centre, pixels
    between its eyes) of `faces`."""
    import cv2

    shot = np.full((1080, 1920, 3), 150, np.uint8)
    for (x, size), name in zip(faces, HELD_OUT[5:]):
        img = rgb(name)
        k = size / detector.find(img).interocular
        small = cv2.resize(img, None, fx=k, fy=k, interpolation=cv2.INTER_AREA)
        h, w = small.shape[:2]
        shot[400:400 + h, x - w // 2:x - w // 2 + w] = small
    return shot


def test_a_group_shot_gives_its_largest_face_found_in_squares(detector):
    from pictoon.generator import blazeface

    shot = _shot(detector, [(560, 26.0), (960, 30.0), (1360, 26.0)])
    assert blazeface.detect(shot) == []  # too small for the whole photo: the squares find them
    faces = detector.find_all(shot)
    assert detector.last_detector == "blazeface" and len(faces) == 3
    assert abs(faces[0].points[27:36, 0].mean() - 960) < 15  # the middle one, the largest
    assert faces[0].n_faces == 3


def test_faces_under_half_the_largest_are_not_counted(detector):
    faces = detector.find_all(_shot(detector, [(700, 70.0), (1300, 30.0)]))
    assert len(faces) == 2 and abs(faces[0].points[27:36, 0].mean() - 700) < 15
    assert faces[0].n_faces == 1 and faces[1].n_faces == 1


def test_a_turned_head_beside_a_smaller_frontal_one_is_still_the_one_drawn(detector):
    """FS2K's image0279 (a head turned about 25 degrees; research use, read at run time only)
    beside image0341 at 0.8 of its height: BlazeFace's box gives the turned head landmarks
    the shape test refuses (dlib's box good ones) and accepts the smaller face, so dlib's
    detector is asked for the larger one too."""
    import cv2

    from pictoon.generator.landmarks import _gray

    photos = ROOT.parent / "shared" / "data" / "fs2k_train" / "photo"
    turned, other = (load_photo(photos / f"image{n}.jpg")[0] for n in ("0279", "0341"))
    big, h = detector.find(turned), turned.shape[0]
    small = cv2.resize(other, None, fx=0.8 * h / other.shape[0], fy=0.8 * h / other.shape[0],
                       interpolation=cv2.INTER_AREA)
    joined = np.hstack([turned, cv2.copyMakeBorder(small, h - small.shape[0], 0, 0, 0,
                                                   cv2.BORDER_REPLICATE)])
    light, passed_over = detector._light_faces(joined, _gray(joined))
    assert len(light) == 1 and passed_over > light[0].interocular  # what the test is about
    face = detector.find(joined)
    assert face.n_faces == 2
    np.testing.assert_allclose(face.points[36:48], big.points[36:48], atol=0.1 * big.interocular)


def test_a_photo_without_a_face(detector, tmp_path):
    with pytest.raises(NoFaceError, match="no frontal face"):
        detector.find(load_photo(no_face(tmp_path))[0])


def test_a_side_view_is_not_taken_for_a_face(detector, tmp_path):
    with pytest.raises(FaceError):
        detector.find(load_photo(side_view(tmp_path))[0])


def test_a_tiny_face_is_refused_as_too_small(detector, bad):
    with pytest.raises(FaceError, match="too small"):
        detector.find(load_photo(bad["tiny_face"])[0])


def test_a_face_cut_by_the_border_is_refused(detector, bad):
    with pytest.raises(FaceError, match="cut by the image border"):
        detector.find(load_photo(bad["cut_by_border"])[0])


def test_grayscale_rgba_cmyk_and_exif_photos_read_upright_rgb(detector, bad):
    ref = rgb(HELD_OUT[0]).astype(float)
    for key in ("grayscale", "rgba", "cmyk", "exif_rotated"):
        img, scale = load_photo(bad[key])
        assert img.dtype == np.uint8 and img.shape == ref.shape and scale == 1.0, key
        if key != "grayscale":  # same colours (JPEG and CMYK round trips aside)
            region = slice(40, None)  # below the transparent band of the RGBA file
            assert np.abs(img[region].astype(float) - ref[region]).mean() < 12, key
        detector.find(img)  # upright: the frontal detector finds the face


def test_transparent_pixels_become_white(bad):
    img, _ = load_photo(bad["rgba"])
    assert (img[:20] == 255).all()


def test_not_an_image_and_truncated_files_raise_one_clear_error(bad, tmp_path):
    with pytest.raises(PhotoError, match="not an image"):
        load_photo(bad["not_an_image"])
    with pytest.raises(PhotoError, match="damaged or cut short"):
        load_photo(bad["truncated"])
    with pytest.raises(PhotoError, match="no such file"):
        load_photo(tmp_path / "missing.jpg")
    assert issubclass(PhotoError, PictoonError) and issubclass(FaceError, PictoonError)


def test_a_huge_photo_is_read_scaled_down_with_its_scale(tmp_path):
    from PIL import Image

    big = Image.open(portrait(HELD_OUT[0])).resize((6000, 7333))
    path = tmp_path / "big.jpg"
    big.save(path, quality=80)
    img, scale = load_photo(path)
    assert max(img.shape[:2]) == 1600 and scale == pytest.approx(1600 / 7333, rel=1e-3)
    face = default_detector().find(img)
    assert face.interocular > 200  # the face is still there, big


def test_a_decompression_bomb_is_refused(tmp_path):
    from PIL import Image

    path = tmp_path / "bomb.png"
    Image.new("1", (12000, 12000)).save(path)  # 144 Mpx in a small file
    with pytest.raises(PhotoError, match="too large"):
        load_photo(path)


def test_a_tiny_image_is_refused(tmp_path):
    path = save(np.zeros((20, 20, 3), np.uint8), tmp_path / "dot.png")
    with pytest.raises(PhotoError, match="too small"):
        load_photo(path)
