"""A talking, expressive cartoon video from a cartoon and an audio file."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("animate", 7)
