"""The built wheel installs into a clean virtualenv and runs from there."""

from __future__ import annotations

import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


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
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir",
                    str(dist), str(src)], check=True, capture_output=True, timeout=300)
    wheels = list(dist.glob("pictoon-*.whl"))
    assert len(wheels) == 1
    import zipfile
    with zipfile.ZipFile(wheels[0]) as whl:  # the models the generator loads at run time
        names = set(whl.namelist())
    assert {"pictoon/generator/data/selfie_segmentation.tflite",
            "pictoon/generator/data/shape_model.json"} <= names
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheels[0])], check=True,
                   capture_output=True, timeout=900)
    code = ("import pictoon.protocol.sample as s, pictoon.daemon, pictoon.render, "
            "pictoon.generator, pictoon.editor, pictoon.render.web.server as w; "
            "assert 'new WebSocket' in w.page_html().decode()  # the page ships\n"
            "c = s.sample_cartoon(); print(len(c.parts))")
    out = subprocess.run([str(py), "-c", code], check=True, capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert out.stdout.strip() == "8"
    r = subprocess.run([str(env_dir / "bin" / "pictoon"), "--help"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0 and "cartoonize" in r.stdout
    r = subprocess.run([str(env_dir / "bin" / "lipsyncd"), "--help"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0
