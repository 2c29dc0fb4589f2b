"""Every command explains itself, and user errors end in exit 2 with one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pictoon.main import COMMANDS, main


def run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "pictoon", *args], capture_output=True,
                          text=True, timeout=120, **kw)


def test_top_level_help_lists_every_command():
    r = run("--help")
    assert r.returncode == 0
    for name in COMMANDS:
        assert name in r.stdout


@pytest.mark.parametrize("name", COMMANDS)
def test_each_subcommand_has_help(name, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([name, "--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert f"pictoon {name}" in out and len(out.splitlines()) >= 4


def test_lipsyncd_help():
    r = subprocess.run([sys.executable, "-m", "pictoon.daemon.lipsyncd", "--help"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "lipsyncd" in r.stdout


def test_no_command_prints_help_and_fails():
    r = run()
    assert r.returncode == 2 and "COMMAND" in r.stdout


def test_demo_writes_the_sample(tmp_path):
    r = run("demo", "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "cartoon.svg").read_text().startswith("<?xml")
    assert str(tmp_path / "out") in r.stdout


def test_cartoonize_imports_only_what_it_needs(tmp_path):
    """The command's time is mostly its start-up: SciPy (0.35-0.45 s to import), scikit-image,
    dlib, matplotlib, ZeroMQ, asyncio and OpenGL stay out of a plain `pictoon cartoonize`."""
    photo = Path(__file__).resolve().parent.parent / "editor" / "data" / "demo" / "portrait.jpg"
    code = ("import sys; from pictoon.main import main; "
            f"rc = main(['cartoonize', {str(photo)!r}, '-o', {str(tmp_path / 'a.toon.json')!r}]); "
            "print(rc, ' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    rc, modules = r.stdout.split(maxsplit=1)
    assert rc == "0", r.stderr
    heavy = {"scipy", "skimage", "dlib", "matplotlib", "zmq", "asyncio", "OpenGL"}
    assert not heavy & set(modules.split())
