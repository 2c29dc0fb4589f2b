"""pictoon.render: cartoon (+ lip frames, + expressions) → pixels.

Entry points: `render_image` for one picture, `Renderer` for many frames of one size,
`pose.Pose` for the per-frame pipeline (base cartoon → expressions → lip frame on the
resulting mouth), `lips.LipMotion` for turning 25 fps lip frames into a smooth mouth at any
display rate (`lips.LiveLips` and `lips.RecordedLips` feed it), `player.Player` for the frame
loop, `sinks` for where frames go (PNG, GIF, MP4, raw pipe, virtual camera) and `window` for
the glfw window. Stroke looks and themes are named in `pictoon.protocol.look` (shared with the
SVG export).
"""

from pictoon.protocol.look import STROKES, THEMES

from .gl import Renderer, headless_context, output_size, parse_size, render_image

__all__ = ["STROKES", "THEMES", "Renderer", "headless_context", "output_size", "parse_size",
           "render_image"]
