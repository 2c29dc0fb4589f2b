"""Progress bars for long commands, on standard error (tqdm)."""

from __future__ import annotations

import sys
from typing import Iterable


def tqdm_progress(items: Iterable | None, desc: str, total: int | None = None,
                  unit: str = "clip"):
    """tqdm over `items` described by `desc` (`total` of them, counted in `unit`s), or a bar
    counting down mixture orders when `items` is None."""
    from tqdm import tqdm

    if items is not None:
        return tqdm(items, desc=desc, unit=unit, total=total, file=sys.stderr)
    bar = tqdm(desc=desc, unit="order", file=sys.stderr)

    def update_to(k: int) -> None:
        bar.set_postfix(k=k)
        bar.update(1)

    bar.update_to = update_to
    return bar
