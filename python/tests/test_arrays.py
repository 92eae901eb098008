"""Arrays: broadcasting like numpy, scalars in and out, masks instead of
NaN, round trips."""

import numpy as np
import pytest

import elastica_scale as es


def test_scalars_in_give_python_scalars_out():
    r = es.forward(30, 5, 0.1, 0.5, 8)
    assert isinstance(r["a_eq_m"], float) and isinstance(r["psie_deg"], float)
    # The paper's case, as README's invert examples read it back.
    assert abs(r["a_eq_m"] - 0.278240709009155) < 1e-15
    m = es.invert_length(30, 5, 0.1, 0.5, 0.27824)
    assert m["mode"] == "length" and abs(m["p2_n"] - 8.0) < 1e-3


def test_inputs_broadcast_like_numpy():
    alpha = np.array([0.0, 30.0, 60.0, 90.0])[:, None]
    p2 = np.linspace(12.0, 30.0, 5)[None, :]
    r = es.forward(alpha, 5, 0.1, 0.5, p2)
    assert r["a_eq_m"].shape == (4, 5)
    for i, a in enumerate(alpha[:, 0]):
        for j, w in enumerate(p2[0]):
            one = es.forward(a, 5, 0.1, 0.5, w)
            assert r["a_eq_m"][i, j] == one["a_eq_m"]
            assert r["sensitivity_m_per_n"][i, j] == one["sensitivity_m_per_n"]
    with pytest.raises(es.InvalidInput, match="broadcast"):
        es.forward([30, 40], 5, 0.1, 0.5, [8, 9, 10])


def test_length_round_trip_over_the_domain():
    rng = np.random.default_rng(7)
    n = 2000
    alpha = rng.uniform(0, 90, n)
    p1 = rng.uniform(1, 20, n)
    lbar = rng.uniform(0.2, 1.0, n)
    b = p1 * lbar**2 * 10 ** rng.uniform(-2, 1, n)
    pmin = es.measuring_range(alpha, p1, b, lbar)["p2_min_n"]
    p2 = np.maximum(pmin, 1e-3 * p1) * rng.uniform(1.05, 5, n)
    f = es.forward(alpha, p1, b, lbar, p2, errors="mask")
    ok = ~np.ma.getmaskarray(f["a_eq_m"])
    assert ok.mean() > 0.99, "the forward model fails on more than 1 % of the draws"
    back = es.invert_length(alpha[ok], p1[ok], b[ok], lbar[ok], f["a_eq_m"][ok].data,
                            errors="mask")
    good = ~np.ma.getmaskarray(back["p2_n"])
    assert good.mean() > 0.99
    err = np.abs(back["p2_n"][good] - p2[ok][good]) / p2[ok][good]
    assert np.max(err * 1e-16 / (np.finfo(float).eps * (1 + back["condition"][good]))) < 1e-12 * 1e4


def test_a_failed_element_is_masked_never_nan():
    r = es.forward(30, 5, 0.1, 0.5, [8.0, 0.01, 9.0], errors="mask")
    a = r["a_eq_m"]
    assert isinstance(a, np.ma.MaskedArray)
    assert list(np.ma.getmaskarray(a)) == [False, True, False]
    assert not np.any(np.isnan(a.data))
    # An absent value (null in JSON) is masked too, and None for a scalar.
    fused = es.invert_fused(30, 5, 0.1, 0.5, a_eq=0.27824)
    assert fused["friction_n"] is None


def test_no_output_is_ever_nan_or_infinite():
    rng = np.random.default_rng(3)
    a_eq = rng.uniform(-0.1, 0.7, 500)
    for mode in ("length", "fused"):
        r = es.invert(mode, 30, 5, b=0.1, lbar=0.5, a_eq=a_eq, sigma_a_eq=1e-4,
                      errors="mask")
        for k, v in r.items():
            if v.dtype.kind == "f":
                assert np.all(np.isfinite(np.ma.filled(v, 0.0))), (mode, k)


def test_error_in_an_array_names_its_index():
    with pytest.raises(es.OutOfRange) as e:
        es.forward(30, 5, 0.1, 0.5, [[8.0, 9.0], [10.0, 0.01]])
    assert e.value.index == 3
    assert str(e.value).endswith("(at index (1, 1))")


def test_shape_and_design():
    x, y = es.shape(30, 5, 0.1, 0.5, 8, points=101)
    assert x.shape == y.shape == (101,)
    r = es.forward(30, 5, 0.1, 0.5, 8)
    # The left arm's length a_eq: the left tip hangs a_eq below the sleeve
    # entry at most (an arc no longer than its chord).
    assert np.hypot(x[0], y[0]) <= r["a_eq_m"] * (1 + 1e-12)
    d = es.design(30, 5, 0.1, 0.5, friction_n=2, points=5)
    assert len(d["points"]) == 5 and d["spring_min_over_range_n_per_m"] > 0
    row = d["points"][2]
    dp = es.design_point(30, 5, 0.1, 0.5, row["p2_n"], friction_n=2)
    assert dp["stiffness_n_per_m"] == row["stiffness_n_per_m"]
    assert dp["spring_sensitivity_m_per_n"] is None


def test_the_steelyard_is_the_rigid_lever():
    # A rigid lever at alpha = 0: P1 a = P2 (lbar - a), so a = P2 lbar / (P1 + P2).
    r = es.steelyard(0, 5, 0.1, 0.5, np.array([1.0, 8.0]))
    assert np.allclose(r["steelyard_a_eq_m"], [1 * 0.5 / 6, 8 * 0.5 / 13], rtol=1e-15)


def test_with_a_centring_spring_the_rest_weight_reads_back():
    # At the weight the spring's rest length is chosen for, the spring
    # pushes nothing: mode 2 with the spring reads that weight back from
    # the frictionless a_eq, and the fused fit agrees.
    d = es.design(30, 5, 0.1, 0.5, spring_n_per_m=400)
    p, rest = d["spring_rest_at_p2_n"], d["spring_rest_m"]
    a = es.forward(30, 5, 0.1, 0.5, p)["a_eq_m"]
    m = es.invert("length", 30, 5, b=0.1, lbar=0.5, a_eq=a, spring_n_per_m=400,
                  spring_rest_m=rest)
    assert abs(m["p2_n"] - p) < 1e-9 * p and m["spring_n_per_m"] == 400
    f = es.invert_fused(30, 5, 0.1, 0.5, a_eq=[a, a], spring_n_per_m=400, spring_rest_m=rest)
    assert np.allclose(f["p2_n"], p, rtol=1e-9)
    with pytest.raises(es.InvalidInput, match="spring-n-per-m is required"):
        es.invert("length", 30, 5, b=0.1, lbar=0.5, a_eq=a, spring_rest_m=rest)
