"""pictoon.daemon: audio in, lip frames out (the paper's section 3), and `lipsyncd`.

Entry points (import them from their modules; importing this package loads nothing heavy):
`model.LipModel.load` (the shipped lip model or a file), `stream.LipSync` (the causal
processor: `push` samples, get `LipFrame`s), `audio.read_audio` (any sound file to mono float),
`learn.train_pairs` (a model from paired audio and tracked lips), `lipsyncd.main` (the daemon).
"""
