"""The one exception family every module raises for problems a user can fix.

The command-line layer turns a `PictoonError` into exit code 2 and a single line, so modules
raise these instead of printing or exiting themselves.
"""


class PictoonError(Exception):
    """A problem with the user's input or environment, stated in one line."""


class CartoonError(PictoonError, ValueError):
    """A cartoon document that is malformed; `field` names the offending field."""

    def __init__(self, field: str, message: str, source: str | None = None):
        text = f"{field}: {message}" if field else message
        super().__init__(f"{source}: {text}" if source else text)
        self.field, self.message = field, message


class ProtocolError(PictoonError, ValueError):
    """A wire message that cannot be decoded."""
