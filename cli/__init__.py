"""pictoon: a personal cartoon avatar, generated from one photo and lip-synced to your voice.

The composing layer: the only package that imports every other (docs/architecture.md).
Entry points (import them from their modules): `main.main` (the `pictoon` command; its
subcommands are the modules of `pictoon.commands`, each with `add_arguments(parser)` and
`run(args)`), `animate.animate` (cartoon + sound file → lip model → renderer → video) and
`animate.lip_track` (a sound file's lip frames), `demo.run_demo` (photo → cartoon →
expressions → talking video, from the shipped demo data).
"""

__version__ = "0.1.0"
