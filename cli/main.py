"""`pictoon`: one command, many subcommands; each lives in `pictoon.commands.<name>`.

A subcommand module has a docstring (its help), `add_arguments(parser)` and `run(args) -> int`,
and imports its heavy dependencies inside `run` so that `pictoon --help` stays instant.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from . import __version__
from .protocol.errors import PictoonError

COMMANDS = (
    "cartoonize", "edit", "templates", "lipsync", "listen", "render", "serve", "animate",
    "train-lips", "train-style", "demo",
)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The `pictoon` argument parser, one sub-parser per module in `pictoon.commands` (its
    docstring is the command's help); with `only`, just that subcommand's parser is added, so
    running a command does not import the ten others (their modules pull in asyncio, ZeroMQ...)."""
    parser = argparse.ArgumentParser(
        prog="pictoon",
        description="Your own cartoon avatar: generated from one photo, edited with expression "
                    "templates, lip-synced to your voice in real time.",
        epilog="Run 'pictoon COMMAND --help' for a command's options. The streaming lip-sync "
               "daemon is the separate command 'lipsyncd'.",
    )
    parser.add_argument("--version", action="version", version=f"pictoon {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS if only is None else (only,):
        module = importlib.import_module(f"pictoon.commands.{name.replace('-', '_')}")
        doc = (module.__doc__ or "").strip()
        summary = doc.splitlines()[0] if doc else name
        p = sub.add_parser(name, help=summary, description=doc,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the `pictoon` command line on `argv` (default: sys.argv); returns the exit code: 2 and
    one line for a problem the user can fix."""
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    parser = build_parser(words[0] if words and words[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except PictoonError as exc:
        print(f"pictoon {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `pictoon lipsync ... | head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
