"""Write the predefined `caricature` template from the default style's mean face.

`editor/data/templates/caricature.json` carries the default style's mean 68-point shape, the
mean face a caricature exaggerates away from for cartoons that do not record their own (made
before `cartoonize` recorded `meta.mean_face`). Run after retraining the default style; a test
checks the shipped file matches the style. A developer tool: not installed with the package.
"""

from __future__ import annotations

import sys

import numpy as np

from pictoon.editor.templates import Template, builtin_dir, save_template
from pictoon.generator.style import resolve_style

DESCRIPTION = "every part away from the style's mean face (1 doubles the deviation)"
SHEET = (0.5, 1.0, 1.5)


def make() -> Template:
    style = resolve_style(None)
    return Template("caricature", "caricature", {}, DESCRIPTION,
                    mean_face=np.round(style.mean_shape, 4), sheet=SHEET)


def main() -> int:
    print(save_template(make(), builtin_dir() / "caricature.json"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
