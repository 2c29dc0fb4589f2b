"""Template matching on expected sketches: lines found where T' has them, switched off where not."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pictoon.generator import line_template, matching
from pictoon.generator.draw import ink
from pictoon.protocol.geometry import catmull_rom

from gen_b_fixtures import aligned_drawings

SIZE = 256


def curve_distance(a: np.ndarray, b: np.ndarray, closed: bool = False) -> float:
    """Symmetric mean distance between the drawn curves of two control polygons (pixels)."""
    ca, cb = catmull_rom(a, closed, 16), catmull_rom(b, closed, 16)
    d = np.linalg.norm(ca[:, None] - cb[None], axis=2)
    return float((d.min(axis=1).mean() + d.min(axis=0).mean()) / 2)


def synthetic_sketch(parts, seed: int = 0) -> np.ndarray:
    """A T'-like image of a drawing: its ink, faded, blurred and noisy."""
    rng = np.random.default_rng(seed)
    t = cv2.GaussianBlur(ink(parts, (SIZE, SIZE)), (0, 0), 1.2) * 0.8
    return np.clip(t + rng.normal(0.0, 0.04, t.shape), 0, 1).astype(np.float32)


@pytest.fixture(scope="module")
def priors():
    mean, aligned = aligned_drawings()
    return line_template.fit_priors(aligned, mean)


def test_curve_basis_is_the_uniform_catmull_rom():
    p = np.array([[10, 10], [30, 5], [50, 20], [60, 40.0], [70, 30]])
    for closed in (False, True):
        basis = matching.curve_basis(len(p), closed, 12)
        assert np.allclose(basis @ p, catmull_rom(p, closed, 12, alpha=0.0))


def test_matching_recovers_a_known_drawing(priors):
    _, aligned = aligned_drawings()
    truth = {k: v.copy() for k, v in aligned[3].items()}
    shifted = truth["eye_left"].line("crease")
    shifted.on = True
    shifted.points = priors["eye_left.crease"].mean + [1.5, -2.0]  # off the prior's mean
    got = matching.match_template(synthetic_sketch(truth), priors)
    assert set(got) == set(truth)
    errors = {}
    for name, part in truth.items():
        for ln in part.lines:
            g = got[name].line(ln.name)
            if ln.on and ln.lip_indices is None:
                errors[f"{name}.{ln.name}"] = curve_distance(g.points, ln.points, ln.closed)
    assert np.median(list(errors.values())) < 1.0, errors
    assert max(errors.values()) < 3.0, errors
    # the moved double eyelid is found, not left at the prior's mean
    at_mean = curve_distance(priors["eye_left.crease"].mean, shifted.points)
    assert errors["eye_left.crease"] < 0.6 * at_mean, (errors["eye_left.crease"], at_mean)
    wrong = [f"{n}.{ln.name}" for n, p in truth.items() for ln in p.lines
             if got[n].line(ln.name).on != ln.on]
    assert len(wrong) <= 1, wrong


def test_an_absent_double_eyelid_is_switched_off(priors):
    """In a style whose artist draws double eyelids half the time, T' decides."""
    _, aligned = aligned_drawings()
    priors = line_template.TemplatePriors.from_dict(priors.to_dict())
    priors["eye_right.crease"].p_on = 0.5
    base = next(d for d in aligned if d["eye_right"].line("crease").on)
    with_lid = {k: v.copy() for k, v in base.items()}
    without = {k: v.copy() for k, v in base.items()}
    without["eye_right"].line("crease").on = False
    on = matching.match_template(synthetic_sketch(with_lid, 1), priors)
    off = matching.match_template(synthetic_sketch(without, 1), priors)
    assert on["eye_right"].line("crease").on
    assert not off["eye_right"].line("crease").on
    assert off["eye_right"].line("upper_lid").on  # the lid below it is not taken for it


def test_the_switch_weighs_likelihood_against_the_prior(priors):
    lp = priors["face.fold_left"]
    grid = np.linspace(lp.score_off[0], lp.score_on[0], 2001)
    even = [abs(matching.decide(line_template.LinePrior(**{**lp.__dict__, "p_on": 0.5}), s)[1])
            for s in grid]
    weak = grid[int(np.argmin(even))]  # a score the likelihoods cannot tell apart
    rare = line_template.LinePrior(**{**lp.__dict__, "p_on": 0.02})
    common = line_template.LinePrior(**{**lp.__dict__, "p_on": 0.98})
    assert not matching.decide(rare, weak)[0]
    assert matching.decide(common, weak)[0]
    assert matching.decide(rare, lp.score_on[0] + 3 * lp.score_on[1])[0]


def test_mouth_keeps_the_lip_and_calibration_learns_score_models(priors):
    _, aligned = aligned_drawings()
    got = matching.match_template(synthetic_sketch(aligned[0]), priors)
    mouth = got["mouth"]
    assert mouth.lip.shape == (20, 2)
    assert all(ln.lip_indices is not None for ln in mouth.lines)
    assert np.allclose(mouth.line("lip_line").points, mouth.lip[list(mouth.line("lip_line").lip_indices)])
    pairs = [(synthetic_sketch(d, i), d) for i, d in enumerate(aligned[:6])]
    cal = matching.calibrate(line_template.TemplatePriors.from_dict(priors.to_dict()), pairs)
    lid = cal["eye_left.upper_lid"]
    assert lid.score_on[0] > 0.3 and lid.score_on != priors["eye_left.upper_lid"].score_on


def test_bilinear_sampling_reads_zero_off_the_image_and_serves_two_images():
    """`sample_image` against the textbook formula, point by point: inside, across the last row
    and column (the far neighbour is off the image and reads 0) and far outside; one
    `bilinear` lookup gathers two images as two lookups would."""
    rng = np.random.default_rng(3)
    img = rng.random((7, 9)).astype(np.float32)
    pts = np.concatenate([rng.uniform(-3, 12, (200, 2)), [[8.5, 6.5], [0, 0], [-0.5, 3], [40, -9]]])

    def at(x: int, y: int) -> float:
        return float(img[y, x]) if 0 <= x < 9 and 0 <= y < 7 else 0.0

    want = []
    for x, y in pts:
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        fx, fy = x - x0, y - y0
        want.append(at(x0, y0) * (1 - fx) * (1 - fy) + at(x0 + 1, y0) * fx * (1 - fy)
                    + at(x0, y0 + 1) * (1 - fx) * fy + at(x0 + 1, y0 + 1) * fx * fy)
    assert np.allclose(matching.sample_image(img, pts), want, rtol=0, atol=1e-12)
    other = rng.random((7, 9)) > 0.5
    where = matching.bilinear(img.shape, pts.reshape(4, 51, 2))
    assert np.array_equal(matching.gather(other, where),
                          matching.sample_image(other, pts.reshape(4, 51, 2)))
