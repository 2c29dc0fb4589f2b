"""Face geometry on the 68 iBUG landmarks, the one place every room measures a face by: the
eye centres (image-left eye 36-41, image-right eye 42-47) and the inter-ocular distance, the
unit of a face's size and, through the eye line, of its tilt."""

from __future__ import annotations

import numpy as np

LEFT_EYE = slice(36, 42)
RIGHT_EYE = slice(42, 48)


def eye_centres(landmarks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres of the image-left and image-right eyes, each (2,), of (68, 2) landmarks."""
    p = np.asarray(landmarks, dtype=np.float64)
    return p[LEFT_EYE].mean(axis=0), p[RIGHT_EYE].mean(axis=0)


def interocular(landmarks: np.ndarray) -> float:
    """Distance between the eye centres (the landmarks' units)."""
    a, b = eye_centres(landmarks)
    return float(np.hypot(*(b - a)))
