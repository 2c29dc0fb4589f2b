"""The subcommands of `pictoon`: the only layer that composes the modules.

One module a subcommand (`pictoon train-lips` is `train_lips`), each with `add_arguments(parser)`
(its options on an argparse sub-parser) and `run(args)` (returns the exit code); `main` finds
them by name. Options several commands share are made once: `add_strokes_argument` here,
`render.add_expression_arguments` and `render.add_life_arguments`.
"""

from __future__ import annotations

import argparse
import sys


class _DeprecatedStyle(argparse.Action):
    """`--style` where it used to mean the stroke look: still taken, with a warning."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"{parser.prog}: warning: --style is now --strokes (--style names a learned style, "
              "in cartoonize)", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_strokes_argument(parser, what: str = "stroke look") -> None:
    """Add `--strokes NAME` to `parser`, the stroke look (`what` starts its help), the same in every
    command (`--style` is the learned style, in `cartoonize`); the old `--style` spelling of the
    look stays, hidden."""
    from pictoon.protocol.look import STROKES

    parser.add_argument("--strokes", default="ink", choices=list(STROKES),
                        help=f"{what}: " + "; ".join(f"{s.name}: {s.about}"
                                                     for s in STROKES.values()))
    parser.add_argument("--style", dest="strokes", choices=list(STROKES),
                        action=_DeprecatedStyle, help=argparse.SUPPRESS)
