"""Draw a cartoon: a PNG, a window, headless frames or video, driven by the lip stream."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("render", 5)
