"""Lip frames from an audio file: JSON lines, Rhubarb mouth cues or a plot."""

from ._notbuilt import not_built


def add_arguments(parser) -> None:
    parser.add_argument("args", nargs="*", help="(not built yet)")


run = not_built("lipsync", 3)
