"""List the expression and exaggeration templates, or draw them on a sheet."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("templates", 7)
