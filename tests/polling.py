"""Waiting in tests: poll on the condition, never sleep a fixed time and hope."""

from __future__ import annotations

import time
from typing import Callable, TypeVar

T = TypeVar("T")


def wait_until(condition: Callable[[], T], what: str = "condition not met in time",
               timeout: float = 20.0, interval: float = 0.05) -> T:
    """Call `condition` until it returns something truthy, and return that; raise
    TimeoutError saying `what` when `timeout` seconds pass first."""
    deadline = time.monotonic() + timeout
    while not (value := condition()):
        if time.monotonic() > deadline:
            raise TimeoutError(what)
        time.sleep(interval)
    return value
