"""A bundled TensorFlow Lite model run by the `ai-edge-litert` runtime (person segmentation,
face detection): loaded once per process, one thread, its C++ log kept off the terminal."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources

import numpy as np

from pictoon.protocol.errors import PictoonError


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """File descriptor 2 sent to /dev/null for a moment: native code's log lines would
    otherwise reach the user's terminal, where pictoon prints one line per problem."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


class TfliteModel:
    """`generator/data/NAME`, loaded (about 10 ms); calling it runs it on one input tensor
    and gives every output by name."""

    def __init__(self, name: str):
        try:
            from ai_edge_litert.interpreter import Interpreter
        except ImportError as exc:  # pragma: no cover - a broken install
            raise PictoonError("the ai-edge-litert package is not installed "
                               "(pip install ai-edge-litert)") from exc
        path = resources.files("pictoon.generator").joinpath(f"data/{name}")
        with _quiet_stderr():  # LiteRT's C++ log announces its CPU delegate on every start
            self._it = Interpreter(model_path=str(path), num_threads=1)
            self._it.allocate_tensors()
        self._in = self._it.get_input_details()[0]["index"]
        self._out = {d["name"]: d["index"] for d in self._it.get_output_details()}

    def __call__(self, x: np.ndarray) -> dict[str, np.ndarray]:
        self._it.set_tensor(self._in, np.ascontiguousarray(x, np.float32))
        self._it.invoke()
        return {name: np.array(self._it.get_tensor(i)) for name, i in self._out.items()}
