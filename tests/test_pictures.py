"""`make pictures` (the Makefile) against docs/img: every picture there is either remade by the
target or named in its comment as left out, and every one is shown by the docs; and
bench/png_palette.py, the target's step that keeps the template sheets small."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"


def target() -> tuple[str, str]:
    """(the `pictures` target's comment, its recipe) from the Makefile."""
    text = (ROOT / "Makefile").read_text()
    start = text.index("# docs/img's pictures drawn from cartoons or renders")
    recipe = text.index("\npictures:", start)
    end = text.index("\n\n", recipe + 1)
    return text[start:recipe], text[recipe:end]


def named(text: str, picture: Path) -> bool:
    """Whether `text` names `picture` (docs/img/NAME), by its name or a `prefix-*.png` glob."""
    if f"$(IMG)/{picture.name}" in text or re.search(rf"\b{re.escape(picture.name)}\b", text):
        return True
    return any(picture.name.startswith(g) for g in re.findall(r"\b([\w-]+-)\*\.png", text))


def test_every_picture_is_remade_or_left_out_by_name():
    comment, recipe = target()
    pictures = sorted(p for p in IMG.iterdir() if p.suffix in (".png", ".jpg"))
    assert pictures
    unnamed = [p.name for p in pictures if not named(recipe, p) and not named(comment, p)]
    assert not unnamed, f"docs/img pictures neither remade by `make pictures` nor left out: {unnamed}"
    remade = [p for p in pictures if f"$(IMG)/{p.name}" in recipe]
    assert len(remade) >= 20  # the cartoon pictures, each by its script


def test_the_target_writes_only_existing_pictures_and_never_fs2k():
    _, recipe = target()
    written = set(re.findall(r"\$\(IMG\)/([\w.-]+)", recipe))
    missing = [n for n in written if not (IMG / n).exists()]
    assert not missing, f"`make pictures` writes pictures the docs do not hold: {missing}"
    assert "fs2k" not in recipe.lower()


def test_every_picture_is_shown_by_the_docs():
    docs = (ROOT / "README.md").read_text() + "".join(
        p.read_text() for p in (ROOT / "docs").glob("*.md"))
    orphans = [p.name for p in IMG.iterdir() if p.suffix in (".png", ".jpg")
               and f"img/{p.name}" not in docs]
    assert not orphans, f"pictures no document shows: {orphans}"


def test_png_palette_keeps_the_picture(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(0)
    rgb = np.full((40, 60, 3), 250, np.uint8)
    rgb[10:30, 5:55] = (200, 120, 90)
    rgb[18:22] = rng.integers(0, 60, (4, 60, 3))  # a dark, noisy line
    path = tmp_path / "sheet.png"
    Image.fromarray(rgb).save(path)
    run = subprocess.run([sys.executable, str(ROOT / "bench" / "png_palette.py"), str(path)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with Image.open(path) as img:
        assert img.mode == "P" and img.size == (60, 40)
        back = np.asarray(img.convert("RGB")).astype(int)
    assert np.abs(back - rgb).max() <= 40  # the flat fills exact-ish, the noise near
    assert np.abs(back[:10] - 250).max() == 0 and np.abs(back[10:18, 5:55] - rgb[10:18, 5:55]).max() == 0


def test_png_palette_refuses_what_is_no_png(tmp_path):
    not_png = tmp_path / "photo.jpg"
    not_png.write_bytes(b"\xff\xd8")
    for argv in ([str(not_png)], [str(tmp_path / "missing.png")], []):
        run = subprocess.run([sys.executable, str(ROOT / "bench" / "png_palette.py"), *argv],
                             capture_output=True, text=True)
        assert run.returncode == 2
        assert len(run.stderr.strip().splitlines()) == 1
