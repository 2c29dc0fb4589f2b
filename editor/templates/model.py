"""A template: named part specs in one mode, and applying it to a cartoon at a saliency."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pictoon.protocol.cartoon import Cartoon, mean_face_of

from ..caricature import caricature
from ..follow import follow
from ..ops import face_angle, part_frame, with_part
from .apply import apply_part
from .spec import PartSpec, TemplateError, check_saliency


@dataclass
class Template:
    """An expression or exaggeration: what it does to each part it names (`parts`), in `mode`
    "change", "replace" or "caricature" (which moves every part away from `mean_face`)."""

    name: str
    mode: str
    parts: dict[str, PartSpec]
    description: str = ""
    path: Path | None = None  # the file it was loaded from, if any
    mean_face: np.ndarray | None = None  # caricature: the default style's mean face (68, 2)
    sheet: tuple[float, ...] = ()  # the saliencies `pictoon templates --sheet` shows, if its own

    def apply(self, cartoon: Cartoon, saliency: float = 1.0) -> Cartoon:
        """This template applied to `cartoon` with the given saliency (in [0, MAX_SALIENCY]);
        a new cartoon, or `cartoon` itself at saliency 0. Parts the cartoon lacks are passed
        over; a caricature uses the cartoon's own mean face when it records one. Parts that
        ride on others (the glasses on the eyes: `follow`) go where those went."""
        s = check_saliency(saliency)
        if s == 0:
            return cartoon
        if self.mode == "caricature":
            mean = mean_face_of(cartoon)
            mean = self.mean_face if mean is None else mean
            if mean is None:
                raise TemplateError(f"template {self.name!r}: a caricature needs a mean face")
            return follow(cartoon, caricature(cartoon, mean, s))
        angle = face_angle(cartoon)
        out = cartoon
        for name, spec in self.parts.items():
            part = cartoon.parts.get(name)
            if part is not None:
                frame = part_frame(cartoon, name, angle)
                out = with_part(out, apply_part(part, spec, frame, s, self.mode))
        return follow(cartoon, out)  # the glasses stay on the eyes

    def summary(self) -> str:
        """One line for `pictoon templates`: name, mode, parts (left/right pairs joined)."""
        parts = list(self.parts)
        for pair, short in ((("eye_left", "eye_right"), "eyes"), (("brow_left", "brow_right"),
                                                                    "brows")):
            if all(p in parts for p in pair):
                parts[parts.index(pair[0])] = short
                parts.remove(pair[1])
        where = ", ".join(parts) or "every part"
        return f"{self.name:<10} {self.mode:<10} {where:<28} {self.description}"


def apply_all(cartoon: Cartoon, uses: list[tuple[Template, float]]) -> Cartoon:
    """`cartoon` with the (template, saliency) pairs of `uses` applied in turn (they combine; on
    different parts they commute)."""
    for template, s in uses:
        cartoon = template.apply(cartoon, s)
    return cartoon
