"""The developer tools in tools/ still remake what ships (they are not installed, so only these
tests notice when a change breaks one). The drawings and templates have theirs beside the
data they make (test_gen_line_template.py, test_editor_templates.py)."""

from __future__ import annotations

import json

import numpy as np

from pictoon.generator.shape_model import ShapeModel


def test_fit_shape_model_remakes_the_shipped_model(tmp_path):
    import fit_shape_model  # tools/

    out = tmp_path / "shape_model.json"
    assert fit_shape_model.main(["-o", str(out)]) == 0
    new = ShapeModel.from_dict(json.loads(out.read_text()))
    old = ShapeModel.from_dict(json.loads(fit_shape_model.OUT.read_text()))
    assert json.loads(out.read_text())["about"] == json.loads(fit_shape_model.OUT.read_text())["about"]
    np.testing.assert_allclose(new.sigma, old.sigma, rtol=1e-6)
    assert abs(new.max_distance - old.max_distance) < 1e-6
    for a, b in zip(new.modes, old.modes):  # a mode's sign is arbitrary
        assert min(np.abs(a - b).max(), np.abs(a + b).max()) < 1e-4
    # the same mean face; the shipped one sits where an older aligned frame put the eyes
    shift = (new.mean - old.mean).mean(axis=0)
    np.testing.assert_allclose(new.mean - shift, old.mean, atol=1e-4)
