"""Shared body for subcommands whose issue has not landed yet."""

from pictoon.protocol.errors import PictoonError


def not_built(name: str, issue: int):
    def run(args) -> int:
        raise PictoonError(f"'{name}' is not built yet (issue #{issue})")
    return run
