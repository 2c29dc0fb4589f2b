"""Expression and exaggeration templates (the paper's editor, step 4 and 5).

A template says what to do to one or more parts, in *part-normalised* coordinates (each part's
`ops.part_frame`), so the same template fits every face. Its mode is **change** (the shift
from a neutral part, times a saliency: 0 none, 1 the template's, above 1 exaggerated),
**replace** (the template's own part morphs in place of the target's) or **caricature**
(every part moves away from the style's mean face, `caricature.py`). Lines are matched by name,
else by shape, so a template made on one drawing style fits a cartoon whose lines are named
differently. A template is a small JSON file (`*.json`, schema `pictoon.template`); the
predefined ones live in `data/templates/`, made by `tools/build_templates.py`.

One module a job, each importing only those above it:

- `spec`: what a template does to one part (`PartSpec`, `Move`), `TemplateError`, the bounds;
- `match`: pairing a cartoon's lines with a template's, by name then shape;
- `apply`: a part spec applied to a part at a saliency (change and replace);
- `model`: `Template` (its `apply`) and `apply_all`;
- `files`: a template to and from its checked JSON (`load_template`, `save_template`);
- `from_edit`: an edit saved as a template (`template_from_edit`, `changed_parts`);
- `library`: finding templates by name (`library`, `find_template`, `parse_use`).

The names below are the public entry points; import them from here.
"""

from .files import (
    SCHEMA,
    VERSION,
    dumps_template,
    load_template,
    save_template,
    template_from_dict,
    template_to_dict,
)
from .from_edit import changed_parts, template_from_edit
from .library import builtin_dir, find_template, library, parse_use, template_dirs, user_dir
from .match import MATCH_DISTANCE
from .model import Template, apply_all
from .spec import (
    EDIT_MODES,
    MAX_SALIENCY,
    MODES,
    SWAP_AT,
    Move,
    PartSpec,
    TemplateError,
    check_saliency,
)

__all__ = [
    "EDIT_MODES", "MATCH_DISTANCE", "MAX_SALIENCY", "MODES", "SCHEMA", "SWAP_AT", "VERSION",
    "Move", "PartSpec", "Template", "TemplateError", "apply_all", "builtin_dir",
    "changed_parts", "check_saliency", "dumps_template", "find_template", "library",
    "load_template", "parse_use", "save_template", "template_dirs", "template_from_dict",
    "template_from_edit", "template_to_dict", "user_dir",
]
