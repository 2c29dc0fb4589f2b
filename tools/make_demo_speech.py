"""Re-synthesise the sentence `pictoon demo` speaks (`editor/data/demo/speech.wav`) with
espeak-ng: `make demo-speech`. A developer tool: not installed with the package."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

SENTENCE = "Hello, I am your own cartoon. I can smile, and I can talk with your voice."
VOICE = ("-v", "en-us", "-s", "150", "-p", "50")
OUT = Path(__file__).resolve().parent.parent / "editor" / "data" / "demo" / "speech.wav"


def main() -> int:
    if not shutil.which("espeak-ng"):
        print("make_demo_speech: error: espeak-ng is not installed", file=sys.stderr)
        return 2
    subprocess.run(["espeak-ng", *VOICE, "-w", str(OUT), SENTENCE], check=True)
    print(OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
