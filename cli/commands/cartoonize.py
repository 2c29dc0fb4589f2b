"""Turn a frontal face photo into a personal vector cartoon in a learned style."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("cartoonize", 6)
