"""Learn a cartoon style from photo/drawing pairs."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("train-style", 6)
