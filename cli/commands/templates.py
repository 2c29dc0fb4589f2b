"""List the expression and exaggeration templates, draw them on a sheet, or save a new one.

Templates come from $PICTOON_TEMPLATES, the user's folder (~/.config/pictoon/templates, where
the editor saves them) and the predefined ones shipped with pictoon, the first of a name
winning. A template is a small JSON file: see docs/editor.md.

examples:
  pictoon templates
  pictoon templates --sheet sheet.png --cartoon me.toon.json
  pictoon templates --new pout --neutral me.toon.json --edited me-pout.toon.json --parts mouth
"""

from __future__ import annotations

import argparse

from . import add_strokes_argument


def add_arguments(parser) -> None:
    """The options of `pictoon templates` on `parser` (its argparse sub-parser)."""
    parser.add_argument("--sheet", metavar="PNG",
                        help="draw every template applied to a cartoon at saliency 0.5 and 1.0 "
                             "(caricature at 0.5, 1 and 1.5)")
    parser.add_argument("--cartoon", metavar="CARTOON",
                        help="the cartoon for --sheet (default: the bundled sample)")
    parser.add_argument("--only", metavar="NAMES", help="comma-separated templates for --sheet")
    parser.add_argument("--saliency", default=None, metavar="S,S",
                        help="saliencies drawn on the sheet for every template (default 0.5,1, "
                             "or a template's own, e.g. caricature's 0.5,1,1.5)")
    parser.add_argument("--cell", type=int, default=200, metavar="PX",
                        help="width of one picture on the sheet")
    add_strokes_argument(parser, "stroke look for the sheet")
    new = parser.add_argument_group("saving a new template from an edit")
    new.add_argument("--new", metavar="NAME", help="name of the template to save")
    new.add_argument("--neutral", metavar="CARTOON", help="the cartoon before the edit")
    new.add_argument("--edited", metavar="CARTOON", help="the cartoon after the edit")
    new.add_argument("--mode", choices=("change", "replace"), default="change",
                     help="change: keep the change, scaled by saliency (default); "
                          "replace: keep the edited parts themselves")
    new.add_argument("--parts", metavar="PARTS",
                     help="comma-separated parts to keep (default: every changed part)")
    new.add_argument("--description", default="", help="one line saying what it does")
    new.add_argument("-o", "--out", metavar="FILE",
                     help="where to write it (default: the user's template folder)")


def run(args: argparse.Namespace) -> int:
    """Run `pictoon templates` with the parsed `args`: list them, draw a sheet, or save a new one;
    returns the exit code."""
    from pictoon.editor import templates as T
    from pictoon.protocol.errors import PictoonError

    if args.new:
        return _save_new(args)
    lib = T.library()
    chosen = list(lib.values())
    if args.only:
        chosen = [T.find_template(n.strip(), lib) for n in args.only.split(",") if n.strip()]
    if not args.sheet:
        print(f"{'name':<10} {'mode':<10} {'parts':<28} description")
        for t in chosen:
            print(t.summary())
        return 0
    from pictoon.editor.picture import template_sheet
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render.sinks import save_png

    try:
        saliencies = (tuple(T.check_saliency(float(v)) for v in args.saliency.split(","))
                      if args.saliency else None)
    except ValueError:
        raise PictoonError(f"--saliency: expected numbers like 0.5,1, got {args.saliency!r}") from None
    if not 16 <= args.cell <= 2048:
        raise PictoonError(f"--cell: expected 16..2048, got {args.cell}")
    cartoon = load(args.cartoon) if args.cartoon else sample_cartoon()
    save_png(template_sheet(cartoon, chosen, saliencies, args.cell, args.strokes), args.sheet)
    print(args.sheet)
    return 0


def _save_new(args) -> int:
    from pathlib import Path

    from pictoon.editor import templates as T
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.errors import PictoonError

    if not (args.neutral and args.edited):
        raise PictoonError("--new needs --neutral CARTOON and --edited CARTOON")
    parts = [p.strip() for p in args.parts.split(",")] if args.parts else None
    t = T.template_from_edit(load(args.neutral), load(args.edited), args.new, args.mode, parts,
                             args.description)
    out = Path(args.out) if args.out else T.user_dir() / f"{t.name}.json"
    T.save_template(t, out)
    print(out)
    return 0
