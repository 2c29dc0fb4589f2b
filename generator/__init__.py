"""pictoon.generator: one frontal photo in, a vector cartoon out (the paper's section 1).

Entry points (import them from their modules; importing this package loads nothing heavy):
`cartoonize.Cartoonizer` (a style → a callable from an RGB photo to a `Result` with the
cartoon), `style.resolve_style` / `style.load_style` (the learned `Style`: the shipped default
or a `*.style.npz`), `train.find_pairs` + `train.train_style` (a style from photo/drawing
pairs), `photo.load_photo` and `landmarks.LandmarkDetector` (the photo and its 68 landmarks).
"""
