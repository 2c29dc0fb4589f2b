"""Structured logs for the daemon: an event name plus key=value fields, as text or JSON lines.

A daemon's log is read by people and by log collectors alike; every record carries a short
event message and machine-readable fields (`event(log, "input lost", device="pulse")`).
"""

from __future__ import annotations

import json
import logging
import time

log = logging.getLogger("pictoon.daemon")


def event(level: int, message: str, **fields) -> None:
    """Log `message` at `level` with structured `fields` on the daemon's logger."""
    log.log(level, message, extra={"fields": fields})


def _value(v) -> str:
    text = f"{v:.4g}" if isinstance(v, float) else str(v)
    return json.dumps(text) if (" " in text or "=" in text or not text) else text


class TextFormatter(logging.Formatter):
    """`2025-01-01T12:00:00.123 WARNING input lost device=pulse retry_in=0.5`"""

    def format(self, record: logging.LogRecord) -> str:
        """`record` as one text line: time, level, message, then the event's fields as key=value."""
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(record.created))
        line = f"{stamp}.{int(record.msecs):03d} {record.levelname} {record.getMessage()}"
        fields = getattr(record, "fields", {})
        if fields:
            line += " " + " ".join(f"{k}={_value(v)}" for k, v in fields.items())
        if record.exc_info:
            line += "\n" + self.formatException(record.exc_info)
        return line


class JsonFormatter(logging.Formatter):
    """One JSON object per record: ts, level, logger, msg and the event's fields."""

    def format(self, record: logging.LogRecord) -> str:
        """`record` as one JSON object."""
        out = {"ts": round(record.created, 3), "level": record.levelname,
               "logger": record.name, "msg": record.getMessage(),
               **getattr(record, "fields", {})}
        if record.exc_info:
            out["exc"] = self.formatException(record.exc_info)
        return json.dumps(out, default=str)


def setup(json_lines: bool = False, level: int = logging.INFO) -> None:
    """Send the daemon's (and the protocol client's) records from `level` up to stderr in one
    format: text lines, or JSON lines when `json_lines`."""
    handler = logging.StreamHandler()
    handler.setFormatter(JsonFormatter() if json_lines else TextFormatter())
    root = logging.getLogger("pictoon")
    root.handlers[:] = [handler]
    root.setLevel(level)
    root.propagate = False
