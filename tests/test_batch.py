"""rdm.load of a URDF (tip=, base=) and the batch calls of every generated function."""
from __future__ import annotations

import numpy as np
import pytest

import rdm
from rdm import urdf
from rdm.errors import RdmInputError
from conftest import ROOT


def test_load_urdf_with_tip_is_the_model_of_its_chain(tmp_path):
    path = ROOT / "robots" / "ur5.urdf"
    direct = rdm.load(path, tip="tool0", out=tmp_path)
    via_model = rdm.load(urdf.model(path, tip="tool0"), out=tmp_path)
    assert direct.directory == via_model.directory          # the same model: the same cache entry
    assert direct.model == via_model.model and direct.n == 6
    q = np.linspace(-1.0, 1.2, 6)
    assert np.array_equal(direct.mass_matrix(q), via_model.mass_matrix(q))
    base = rdm.load(path, tip="tool0", base="base_link", out=tmp_path)
    assert np.array_equal(base.mass_matrix(q), direct.mass_matrix(q))
    with pytest.raises(RdmInputError, match="tip and base select a URDF's chain"):
        rdm.load("planar3", tip="tool0")
