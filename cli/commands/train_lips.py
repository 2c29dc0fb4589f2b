"""Train a lip-sync model from speech with lip tracks, or from your own video."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("train-lips", 3)
