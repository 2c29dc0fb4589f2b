"""What can be wrong with a photo's face: one module, so that the landmark finder and the shape
model's plausibility test raise the same errors without importing each other."""

from pictoon.protocol.errors import PictoonError


class FaceError(PictoonError):
    """No usable face in the photo (none found, too small, cut by the border...)."""


class NoFaceError(FaceError):
    """The detector found no frontal face."""
