"""The built wheel installs into a clean virtualenv and runs from there."""

from __future__ import annotations

import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


LOAD_EVERY_RESOURCE = """
import numpy as np
# the sample cartoon and the mean face (protocol)
from pictoon.protocol.sample import sample_cartoon
from pictoon.protocol.mouth import MEAN_FACE
assert len(sample_cartoon().parts) == 8 and MEAN_FACE.shape == (68, 2); print("ok")
# the default lip model and the corpus sentences (daemon)
from pictoon.daemon.model import LipModel
from pictoon.daemon.corpus import sentences
assert LipModel.load().n_classes >= 2 and sentences(); print("ok")
# the demo's photo and speech, the default style, the shape model, dlib's and the segmentation
# models: the demo portrait cartoonized (generator)
from pictoon.demo import data
from pictoon.generator.cartoonize import Cartoonizer
from pictoon.generator.photo import load_photo
from pictoon.generator.style import resolve_style
image, scale = load_photo(data("portrait.jpg"))
cartoon = Cartoonizer(resolve_style("default"))(image, scale).cartoon
assert "hair" in cartoon.parts and data("speech.wav").stat().st_size > 10000; print("ok")
# the shaders (render)
from pictoon.render.gl import render_image
assert render_image(cartoon, 64).std() > 0; print("ok")
# the web page (render.web)
from pictoon.render.web.server import page_html
assert "new WebSocket" in page_html().decode(); print("ok")
# the predefined templates (editor)
from pictoon.editor.templates import library
lib = library()
from pictoon.editor.expressions import life_template
assert {"smile", "grimace", "fat"} <= set(lib) and lib["smile"].apply(cartoon, 1.0)
assert life_template("blink").apply(cartoon, 1.0); print("ok")
# the wire spec ships beside the code
from importlib import resources
assert "plip" in resources.files("pictoon.protocol").joinpath("README.md").read_text(); print("ok")
"""


@pytest.mark.slow
def test_wheel_installs_and_runs_in_a_clean_venv(tmp_path):
    # build from a copy of the tracked files: proves they suffice, and keeps build/ out of ROOT
    src = tmp_path / "src"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True)
    for name in files.stdout.decode().split("\0"):
        if name and (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    dist = tmp_path / "dist"
    built = subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation",
                            "--outdir", str(dist), str(src)], check=True, capture_output=True,
                           text=True, timeout=300)
    assert "Warning" not in built.stdout + built.stderr  # e.g. a data folder not declared
    wheels = list(dist.glob("pictoon-*.whl"))
    assert len(wheels) == 1
    import zipfile
    with zipfile.ZipFile(wheels[0]) as whl:
        names = set(whl.namelist())
    shipped = {n for n in files.stdout.decode().split("\0")
               if ("/data/" in n or "/shaders/" in n) and not n.startswith("tests/")}
    mapped = {f"pictoon/{n}" for n in shipped}
    assert mapped <= names, sorted(mapped - names)  # every tracked data file ships
    assert not any(n.startswith(("pictoon/tools/", "tools/")) for n in names)
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheels[0])], check=True,
                   capture_output=True, timeout=900)
    out = subprocess.run([str(py), "-c", LOAD_EVERY_RESOURCE], check=True, capture_output=True,
                         text=True, cwd=tmp_path, timeout=300)
    assert out.stdout.split() == ["ok"] * 7, out.stdout
    r = subprocess.run([str(env_dir / "bin" / "pictoon"), "--help"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0 and "cartoonize" in r.stdout
    r = subprocess.run([str(env_dir / "bin" / "lipsyncd"), "--help"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0
