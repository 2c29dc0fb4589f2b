"""`pictoon cartoonize` and `pictoon train-style` end to end on real portraits, and every bad
input the issue names: each gives a cartoon, or exit 2 with one line and nothing written."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from gen_fixtures import (HELD_OUT, ROOT, TRAIN, make_bad_inputs, no_face, portrait, rgb,
                          side_view)
from pictoon.main import main
from pictoon.protocol.cartoon import CORE_PARTS, load


@pytest.fixture(scope="module")
def bad(tmp_path_factory):
    files = make_bad_inputs(tmp_path_factory.mktemp("bad"))
    tmp = tmp_path_factory.mktemp("more")
    files["side_view"] = side_view(tmp)
    files["no_face"] = no_face(tmp)
    files["three_quarter_view"] = portrait("L000397")
    files["folder"] = tmp / "photos.jpg"
    files["folder"].mkdir()
    return files


def cartoonize(photo, out: Path, *extra) -> int:
    return main(["cartoonize", str(photo), "-o", str(out), *extra])


def eye_and_mouth_offsets(cartoon) -> list[float]:
    """How far each eye's and the mouth's drawn lines are centred from the photo's landmarks,
    in inter-ocular distances."""
    lm = cartoon.landmarks
    iod = np.hypot(*(lm[42:48].mean(0) - lm[36:42].mean(0)))
    out = []
    for part, idx in (("eye_left", slice(36, 42)), ("eye_right", slice(42, 48)),
                      ("mouth", slice(48, 68))):
        centre = cartoon.parts[part].control_points().mean(axis=0)
        out.append(float(np.hypot(*(centre - lm[idx].mean(axis=0))) / iod))
    return out


@pytest.mark.parametrize("name", HELD_OUT[:3])
def test_a_held_out_portrait_becomes_a_cartoon_with_svg_and_png(name, tmp_path):
    out = tmp_path / f"{name}.toon.json"
    assert cartoonize(portrait(name), out, "--svg", "--png", "--sketch",
                      str(tmp_path / "sketch.png")) == 0
    cartoon = load(out)
    photo = rgb(name)
    assert (cartoon.height, cartoon.width) == photo.shape[:2]
    assert set(CORE_PARTS) <= set(cartoon.parts) and "hair" in cartoon.parts
    assert cartoon.landmarks.shape == (68, 2) and cartoon.mouth.lip.shape == (20, 2)
    assert cartoon.style == "default"
    for part in CORE_PARTS:
        assert any(ln.on for ln in cartoon.parts[part].lines), part
    assert max(eye_and_mouth_offsets(cartoon)) < 0.08
    root = ET.parse(tmp_path / f"{name}.svg").getroot()
    assert root.tag.endswith("svg") and len(root.findall(".//{*}path")) > 15
    from PIL import Image
    png = np.asarray(Image.open(tmp_path / f"{name}.png").convert("L"))
    assert png.shape == photo.shape[:2] and (png < 128).mean() > 0.01  # ink on paper
    sketch = np.asarray(Image.open(tmp_path / "sketch.png"))
    assert sketch.shape == (256, 256) and sketch.min() < 100


def test_lines_follow_the_face_in_the_photo(tmp_path):
    """The same face moved and scaled in a bigger photo: the cartoon moves with it."""
    from PIL import Image
    photo = Image.open(portrait(HELD_OUT[3])).convert("RGB")
    canvas = Image.new("RGB", (700, 600), (200, 205, 210))
    canvas.paste(photo.resize((450, 550)), (200, 30))
    canvas.save(tmp_path / "moved.jpg", quality=92)
    assert cartoonize(portrait(HELD_OUT[3]), tmp_path / "a.toon.json") == 0
    assert cartoonize(tmp_path / "moved.jpg", tmp_path / "b.toon.json") == 0
    a, b = load(tmp_path / "a.toon.json"), load(tmp_path / "b.toon.json")
    from pictoon.generator.line_template import neutral_lip
    from pictoon.protocol.mouth import rest_lip
    for c in (a, b):  # the mouth is the face's own lips; lip sync rests on them closed
        mouth = c.parts["mouth"]
        np.testing.assert_allclose(rest_lip(mouth.lip, c.meta), neutral_lip(c.landmarks),
                                   atol=0.01)
    for part in ("eye_left", "nose", "mouth"):
        pa = a.parts[part].control_points().mean(axis=0)
        pb = b.parts[part].control_points().mean(axis=0)
        np.testing.assert_allclose(pb, pa * 2 + [200, 30], atol=6)


@pytest.mark.parametrize("key", ["grayscale", "rgba", "cmyk", "exif_rotated", "two_faces"])
def test_awkward_but_good_photos_give_a_cartoon(bad, key, tmp_path, capsys):
    out = tmp_path / "c.toon.json"
    assert cartoonize(bad[key], out) == 0
    cartoon = load(out)
    assert max(eye_and_mouth_offsets(cartoon)) < 0.08
    err = capsys.readouterr().err
    if key == "two_faces":
        assert "2 faces found; cartoonized the largest, on the left of the photo" in err
        assert cartoon.landmarks[:, 0].max() < 225
    if key == "exif_rotated":  # drawn on the upright photo
        assert (cartoon.width, cartoon.height) == (225, 275)
        assert cartoon.landmarks[36:48, 1].mean() < cartoon.landmarks[48:68, 1].mean()


@pytest.mark.parametrize("key, message", [
    ("not_an_image", "not an image"),
    ("truncated", "damaged or cut short"),
    ("no_face", "no frontal face found"),
    ("side_view", "no frontal face found"),
    ("three_quarter_view", "turned to the"),
    ("tiny_face", "too small"),
    ("cut_by_border", "cut by the image border"),
    ("folder", "a folder, not a photo"),
])
def test_bad_photos_exit_2_with_one_line_and_write_nothing(bad, key, message, tmp_path, capsys):
    out = tmp_path / "c.toon.json"
    out.write_text("the previous cartoon\n")
    rc = cartoonize(bad[key], out, "--svg", "--png")
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert out.read_text() == "the previous cartoon\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toon.json"]


def test_the_note_on_several_faces_says_which_one_was_drawn():
    from pictoon.generator.cartoonize import several_faces_note
    from pictoon.generator.landmarks import Face

    at = lambda x: Face(np.zeros((68, 2)), (x - 50, 100, x + 50, 200), n_faces=3)  # noqa: E731
    assert several_faces_note(at(900), 1000).startswith(
        "3 faces found; cartoonized the largest, on the right of the photo (crop")
    assert "in the middle of the photo" in several_faces_note(at(500), 1000)
    assert "on the left of the photo" in several_faces_note(at(100), 1000)


def test_an_8000_pixel_photo_gives_a_cartoon_in_its_own_frame(tmp_path):
    from PIL import Image
    k = 8000 / 275
    big = Image.new("RGB", (8000, 8000), (190, 200, 210))
    big.paste(Image.open(portrait(HELD_OUT[4])).convert("RGB").resize((round(225 * k), 8000)),
              (700, 0))
    big.save(tmp_path / "big.jpg", quality=80)
    assert cartoonize(tmp_path / "big.jpg", tmp_path / "big.toon.json") == 0
    cartoon = load(tmp_path / "big.toon.json")
    assert (cartoon.width, cartoon.height) == (8000, 8000)
    small = tmp_path / "small.toon.json"
    assert cartoonize(portrait(HELD_OUT[4]), small) == 0
    ref = load(small).landmarks * k + [700, 0]
    iod = np.hypot(*(ref[42:48].mean(0) - ref[36:42].mean(0)))
    feature_error = np.hypot(*(cartoon.landmarks[17:] - ref[17:]).T) / iod
    assert np.median(feature_error) < 0.05
    assert max(eye_and_mouth_offsets(cartoon)) < 0.08
    # its hair, found on a copy shrunk to HAIR_IOD, lies where the small photo's does
    hair = cartoon.parts["hair"].control_points()
    ref_hair = load(small).parts["hair"].control_points() * k + [700, 0]
    box = np.array([hair.min(axis=0), hair.max(axis=0)])
    ref_box = np.array([ref_hair.min(axis=0), ref_hair.max(axis=0)])
    assert np.abs(box - ref_box).max() / iod < 0.15


def test_strokes_choose_the_line_look(tmp_path):
    out = tmp_path / "p.toon.json"
    assert cartoonize(portrait(HELD_OUT[0]), out, "--svg", "--strokes", "pen") == 0
    assert load(out).meta["strokes"] == "pen"
    assert cartoonize(portrait(HELD_OUT[0]), tmp_path / "i.toon.json", "--svg") == 0
    pen, ink = (tmp_path / "p.svg").read_text(), (tmp_path / "i.svg").read_text()
    assert pen != ink and len(pen) > 1000


def test_a_missing_style_file_is_one_line(tmp_path, capsys):
    rc = cartoonize(portrait(HELD_OUT[0]), tmp_path / "x.toon.json", "--style",
                    str(tmp_path / "nope.style.npz"))
    assert rc == 2 and "no such style file" in capsys.readouterr().err
    assert not (tmp_path / "x.toon.json").exists()


# -- training ---------------------------------------------------------------------------------
def _pairs(tmp: Path, names: list[str], raster: bool = False) -> Path:
    """A pairs folder: photos beside their drawings (the default style's own, or rasterised)."""
    from pictoon.generator.draw import ink
    from PIL import Image
    d = tmp / ("raster" if raster else "vector")
    d.mkdir()
    for n in names:
        (d / f"{n}.jpg").write_bytes(portrait(n).read_bytes())
        src = ROOT / "generator" / "training" / "default" / f"{n}.toon.json"
        if raster:
            toon = load(src)
            face = {k: v for k, v in toon.parts.items() if k != "hair"}
            a = ink(face, (toon.height, toon.width))
            Image.fromarray(np.round(255 * (1 - a)).astype(np.uint8)).save(d / f"{n}.drawing.png")
        else:
            (d / f"{n}.toon.json").write_bytes(src.read_bytes())
    return d


def test_train_a_style_from_vector_drawings_and_use_it(tmp_path, capsys):
    pairs = _pairs(tmp_path, TRAIN[:8])
    style = tmp_path / "mine.style.npz"
    assert main(["train-style", "--pairs", str(pairs), "-o", str(style)]) == 0
    assert (tmp_path / "mine.report.png").stat().st_size > 10_000
    from pictoon.generator.style import load_style
    s = load_style(style)
    assert s.name == "mine" and s.n_pairs == 8 and s.info["drawings"] == ["vector"]
    assert sorted(s.info["pairs"]) == sorted(TRAIN[:8])
    out = tmp_path / "c.toon.json"
    assert cartoonize(portrait(HELD_OUT[5]), out, "--style", str(style)) == 0
    cartoon = load(out)
    assert cartoon.style == "mine" and max(eye_and_mouth_offsets(cartoon)) < 0.08


def test_train_a_style_from_raster_drawings(tmp_path):
    pairs = _pairs(tmp_path, TRAIN[8:14], raster=True)
    style = tmp_path / "raster.style.npz"
    assert main(["train-style", "--pairs", str(pairs), "-o", str(style), "--no-calibrate"]) == 0
    from pictoon.generator.style import load_style
    s = load_style(style)
    assert s.info["drawings"] == ["raster"] and s.n_pairs == 6
    lids = s.template_priors["eye_left.upper_lid"]
    y = lids.mean[:, 1].mean()
    mean_eye = s.mean_shape[36:42, 1].mean()
    assert abs(y - mean_eye) < 6  # the template fitted to the rasters found the lids


def test_train_style_refuses_a_folder_without_pairs(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    rc = main(["train-style", "--pairs", str(tmp_path / "empty"), "-o", str(tmp_path / "s.npz")])
    assert rc == 2 and "need at least" in capsys.readouterr().err
    d = tmp_path / "orphans"
    d.mkdir()
    (d / "X.toon.json").write_text("{}")
    rc = main(["train-style", "--pairs", str(d), "-o", str(tmp_path / "s.npz")])
    assert rc == 2 and "no photo" in capsys.readouterr().err
    assert not (tmp_path / "s.npz").exists()


def test_other_real_photos_give_cartoons(tmp_path):
    """Not portraits: a frame of a GRID talking-face video (through ffmpeg) and NASA's
    astronaut photo from scikit-image (a small face beside a space suit and a flag)."""
    import subprocess
    from PIL import Image
    from skimage import data
    clip = ROOT.parent / "shared" / "data" / "grid" / "lbax4n.mpg"
    frame = tmp_path / "frame.png"
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-ss", "1.2", "-i", str(clip),
                    "-frames:v", "1", str(frame)], check=True)
    Image.fromarray(data.astronaut()).save(tmp_path / "astronaut.png")
    for photo in (frame, tmp_path / "astronaut.png"):
        out = tmp_path / f"{photo.stem}.toon.json"
        assert cartoonize(photo, out) == 0
        assert max(eye_and_mouth_offsets(load(out))) < 0.08
