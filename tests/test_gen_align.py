"""The mean shape, the piecewise-affine warp both ways, and the shape model, on real faces."""

from __future__ import annotations

import numpy as np
import pytest

from gen_fixtures import HELD_OUT, PORTRAITS, TRAIN, portrait, rgb
from pictoon.generator import align
from pictoon.protocol.face import eye_centres, interocular
from pictoon.generator.landmarks import default_detector
from pictoon.generator.photo import load_photo
from pictoon.generator.shape_model import (LIMIT, ImplausibleFaceError, ShapeModel,
                                           default_shape_model, yaw)


@pytest.fixture(scope="module")
def shapes() -> dict[str, np.ndarray]:
    det = default_detector()
    return {n: det.find(rgb(n)).points for n in TRAIN[:12] + HELD_OUT[:4]}


@pytest.fixture(scope="module")
def aligner(shapes) -> align.Aligner:
    return align.Aligner(align.mean_shape(np.stack([shapes[n] for n in TRAIN[:12]])))


def test_similarity_recovers_a_known_transform():
    rng = np.random.default_rng(3)
    src = rng.normal(size=(30, 2))
    ang, k, t = 0.4, 2.5, np.array([10.0, -3.0])
    rot = k * np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    m = align.similarity(src, src @ rot.T + t)
    np.testing.assert_allclose(m[:, :2], rot, atol=1e-9)
    np.testing.assert_allclose(m[:, 2], t, atol=1e-9)


def test_the_triangulation_and_pixel_lookup_are_scipys(aligner, shapes):
    """OpenCV's Delaunay and the rasterised lookup (no SciPy import in `cartoonize`) give the
    triangles and the warp SciPy's Qhull gives, here and on jittered mean shapes."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(0)
    for k in range(20):
        mean = aligner.mean + (rng.normal(0, 1.5, aligner.mean.shape) if k else 0)
        ours = align.Aligner(mean)
        ref = Delaunay(ours.vertices)
        assert {tuple(sorted(t)) for t in ours.triangles} == \
            {tuple(sorted(t)) for t in ref.simplices}
    verts = aligner.photo_vertices(shapes[HELD_OUT[0]])
    ys, xs = np.mgrid[0:align.SIZE, 0:align.SIZE]
    grid = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float64)
    ref = Delaunay(aligner.vertices)
    simplex = ref.find_simplex(grid)
    t = ref.transform[simplex]
    b2 = np.einsum("nij,nj->ni", t[:, :2], grid - t[:, 2])
    expected = np.einsum("nk,nkd->nd", np.column_stack([b2, 1 - b2.sum(axis=1)]),
                         verts[ref.simplices[simplex]])
    got = np.einsum("nk,nkd->nd", aligner._grid_bary,
                    verts[aligner.triangles[aligner._grid_simplex]])
    assert (aligner._grid_simplex >= 0).all()
    np.testing.assert_allclose(got, expected, atol=1e-9)


def test_the_mean_shape_sits_level_in_the_aligned_frame(aligner):
    mean = aligner.mean
    left, right = eye_centres(mean)
    assert left[1] == pytest.approx(right[1], abs=1e-6)
    assert interocular(mean) == pytest.approx(align.IOD)
    np.testing.assert_allclose((left + right) / 2, align.EYE_MID, atol=1e-6)
    y0, y1, x0, x1 = align.face_box(mean)
    assert 0 <= y0 < mean[19, 1] and mean[8, 1] < y1 <= align.SIZE  # brows to chin inside
    assert 0 <= x0 < mean[0, 0] and mean[16, 0] < x1 <= align.SIZE


def test_landmarks_map_onto_the_mean_shape_and_back(aligner, shapes):
    lm = shapes[HELD_OUT[0]]
    pinned = align.WARP_LANDMARKS
    np.testing.assert_allclose(aligner.points_to_aligned(lm, lm)[pinned], aligner.mean[pinned],
                               atol=1e-6)
    np.testing.assert_allclose(aligner.points_to_photo(aligner.mean, lm)[pinned], lm[pinned],
                               atol=1e-6)
    rng = np.random.default_rng(0)
    pts = rng.uniform(40, 200, size=(200, 2))  # anywhere on the face, both ways round
    back = aligner.points_to_aligned(aligner.points_to_photo(pts, lm), lm)
    np.testing.assert_allclose(back, pts, atol=1e-6)


def test_the_image_warp_puts_a_photo_mark_where_its_landmark_goes(aligner, shapes):
    name = HELD_OUT[1]
    photo = rgb(name).copy()
    lm = shapes[name]
    tip = np.round(lm[30]).astype(int)  # a black dot on the nose tip
    photo[tip[1] - 1:tip[1] + 2, tip[0] - 1:tip[0] + 2] = 0
    warped = aligner.to_aligned(photo, lm)
    assert warped.shape == (align.SIZE, align.SIZE, 3)
    dark = np.argwhere(warped.sum(axis=2) < 30)
    near = dark[np.hypot(*(dark[:, ::-1] - aligner.mean[30]).T) < 12]
    assert len(near) and np.hypot(*(near.mean(axis=0)[::-1] - aligner.mean[30])) < 2.0


def test_warping_there_and_back_gives_the_photo_again(aligner, shapes):
    name = HELD_OUT[2]
    photo = rgb(name)
    lm = shapes[name]
    back = aligner.to_photo(aligner.to_aligned(photo, lm), lm, photo.shape[:2])
    x0, y0 = np.floor(lm.min(axis=0)).astype(int) + 4
    x1, y1 = np.ceil(lm.max(axis=0)).astype(int) - 4
    diff = np.abs(back[y0:y1, x0:x1].astype(float) - photo[y0:y1, x0:x1])
    assert diff.mean() < 8  # resampled twice, so not exact; a misplaced warp is far worse


def test_big_faces_are_shrunk_before_warping(aligner, shapes):
    name = HELD_OUT[0]
    photo = rgb(name)
    import cv2
    big = cv2.resize(photo, None, fx=4, fy=4, interpolation=cv2.INTER_CUBIC)
    a = aligner.to_aligned(photo, shapes[name]).astype(float)
    b = aligner.to_aligned(big, shapes[name] * 4 + 1.5).astype(float)
    assert np.abs(a - b).mean() < 6


def test_frontal_faces_are_plausible_and_a_turned_one_is_not(shapes, tmp_path):
    model = default_shape_model()
    for name, lm in shapes.items():
        fit = model.check(lm)
        assert fit.distance < model.max_distance * 1.5 and abs(fit.yaw) < 0.4, name
    det = default_detector()
    turned = det.find(load_photo(portrait("L000397"))[0]).points  # a three-quarter view
    assert abs(yaw(turned)) > 0.6
    with pytest.raises(ImplausibleFaceError, match="turned"):
        model.check(turned)
    mirrored = turned * [-1, 1]
    assert np.sign(yaw(mirrored[list(_MIRROR)])) == -np.sign(yaw(turned))


def test_the_shape_model_pulls_a_broken_shape_back_towards_a_face(shapes):
    model = ShapeModel.fit(np.stack(list(shapes.values())), variance=0.9)
    lm = shapes[HELD_OUT[3]].copy()
    broken = lm.copy()
    broken[36:42] += [0, 25]  # the left eye thrown onto the cheek
    fit_ok, fit_bad = model.analyse(lm), model.analyse(broken)
    assert fit_bad.distance > 2 * fit_ok.distance
    with pytest.raises(ImplausibleFaceError, match="do not form a frontal face"):
        model.check(broken)
    # regularised: the eye moves back up towards where the model expects it
    assert fit_bad.points[36:42, 1].mean() < broken[36:42, 1].mean() - 5


def test_the_shape_model_file_round_trips():
    model = default_shape_model()
    again = ShapeModel.from_dict(model.to_dict())
    np.testing.assert_allclose(again.modes, model.modes, atol=1e-6)
    with pytest.raises(ValueError):
        ShapeModel.from_dict({"schema": "something else"})


# iBUG 68 left-right mirror permutation (for mirroring a shape)
_MIRROR = [16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0,
           26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33, 32, 31,
           45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,
           54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65]


def test_natural_talking_heads_are_plausible_and_broken_shapes_are_not(shapes):
    """The threshold holds for real faces that are frontal but natural — talking, tilted and
    turned up to the side-view limit (|yaw| <= 0.6, about 30 degrees) in the weekly-address
    landmark tracks, some beyond what the straight training portraits reach — and still
    refuses shapes no face has."""
    model = default_shape_model()
    tracks = np.load(PORTRAITS.parent / "mouth_tracks" / "weekly_address_68pt_25fps.npz")
    frontal = [p for p in tracks["points"][::16].astype(float) if abs(yaw(p)) <= 0.6]
    assert len(frontal) > 3300
    dist = np.array([model.check(p).distance for p in frontal])  # raises if one is refused
    assert (dist > 1.5 * model.max_distance).sum() >= 2  # refused by the old threshold
    lm = shapes[HELD_OUT[1]]
    iod = interocular(lm)
    c = lm.mean(axis=0)
    for broken in (lm + np.r_[np.zeros((36, 2)), np.tile([0, 0.5 * iod], (6, 1)), np.zeros((26, 2))],
                   (lm - c) @ np.array([[1.0, 0.3], [0.0, 1.0]]) + c,  # sheared
                   np.where(np.arange(68)[:, None] < 17, [1.0, 0.5], 1.0) * (lm - c) + c):
        with pytest.raises(ImplausibleFaceError, match="do not form a frontal face"):
            model.check(broken)


@pytest.mark.parametrize("degrees", [-20, 20])
def test_a_rolled_head_is_judged_like_an_upright_one(shapes, degrees):
    """Roll is normalised before the shape is judged: the same face turned in the photo's
    plane by 20 degrees is found again and scores as it did upright."""
    import cv2
    name = HELD_OUT[2]
    photo = rgb(name)
    h, w = photo.shape[:2]
    m = cv2.getRotationMatrix2D((w / 2, h / 2), degrees, 1.0)
    turned = cv2.warpAffine(photo, m, (w, h), borderMode=cv2.BORDER_REPLICATE)
    lm = default_detector().find(turned).points
    a, b = eye_centres(lm)
    assert np.degrees(np.arctan2(a[1] - b[1], b[0] - a[0])) == pytest.approx(degrees, abs=4)
    model = default_shape_model()
    assert model.check(lm).distance < model.analyse(shapes[name]).distance + 0.6
