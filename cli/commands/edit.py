"""Edit a cartoon: parts, control points and expression templates (window or script)."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("edit", 7)
