"""An independent check: the package against the notes' equations solved
with scipy (python/bench/vs_scipy.py, the benchmark's own scipy side)."""

import importlib.util

import numpy as np

import elastica_scale as es
from conftest import REPO

spec = importlib.util.spec_from_file_location("vs_scipy", REPO / "python/bench/vs_scipy.py")
vs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(vs)


def test_mode_2_agrees_with_scipy():
    a = np.linspace(0.02, 0.46, 2000)
    for alpha in (10.0, 30.0, 60.0, 85.0):
        mine = es.invert_length(alpha, vs.P1, vs.B, vs.LBAR, a)["p2_n"]
        theirs = vs.scipy_length(np.radians(alpha), a)
        assert np.max(np.abs(mine - theirs) / mine) < 1e-11, alpha


def test_the_forward_model_agrees_with_scipy():
    al = np.linspace(10.0, 80.0, 15)[:, None] * np.ones((1, 20))
    p2 = np.linspace(1.2 * vs.P1, 6 * vs.P1, 20)[None, :] * np.ones((15, 1))
    mine = es.forward(al, vs.P1, vs.B, vs.LBAR, p2)["a_eq_m"]
    theirs = vs.scipy_forward(np.radians(al), p2)
    assert np.max(np.abs(mine - theirs) / mine) < 1e-11
