"""pictoon.render.web: the live cartoon as a local web page (`pictoon serve`).

For OBS's Browser Source (then its virtual camera into any call) and for web avatar clients:
the server computes every outline with `pictoon.protocol` and the page only draws them.
"""

from .server import WebServer, is_loopback

__all__ = ["WebServer", "is_loopback"]
