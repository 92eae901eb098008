"""The package against the committed mpmath tables (core/tests/data,
written by tools/reference/scale_table.py): the same references core's
tests use, through the arrays API in one call each."""

import numpy as np

import elastica_scale as es


def rel(a, b):
    return np.abs(np.asarray(a) - b) / np.abs(b)


def test_forward_matches_the_mpmath_table(scale_table):
    eq, _ = scale_table
    assert len(eq["p2_n"]) >= 100
    r = es.forward(eq["alpha_deg"], eq["p1_n"], eq["b_nm2"], eq["lbar_m"], eq["p2_n"])
    assert np.max(np.abs(r["psi0_deg"] - eq["psi0_deg"])) < 1e-10
    assert np.max(np.abs(r["psie_deg"] - eq["psie_deg"])) < 1e-10
    assert np.max(rel(r["a_eq_m"], eq["a_eq_m"])) < 1e-11
    assert np.max(rel(r["m2_nm"], eq["m2_nm"])) < 1e-10
    assert np.max(np.abs(r["m1_nm"] - eq["m1_nm"]) / np.maximum(eq["m1_nm"], eq["m2_nm"])) < 1e-10
    assert np.max(rel(r["sensitivity_m_per_n"], eq["s_m_per_n"])) < 1e-8


def test_the_minimum_weight_matches_the_mpmath_table(scale_table):
    _, mins = scale_table
    assert len(mins["p2_n"]) >= 30
    r = es.measuring_range(mins["alpha_deg"], mins["p1_n"], mins["b_nm2"], mins["lbar_m"])
    assert np.max(rel(r["p2_min_n"], mins["p2_n"])) < 1e-11


def test_every_inversion_recovers_the_tables_weight(scale_table):
    eq, _ = scale_table
    a, p1, b, lbar = eq["alpha_deg"], eq["p1_n"], eq["b_nm2"], eq["lbar_m"]
    psi0, psie, a_eq, p2 = eq["psi0_deg"], eq["psie_deg"], eq["a_eq_m"], eq["p2_n"]

    def tol(cond):
        return np.maximum(1e-12, 64 * np.finfo(float).eps * (1 + cond)) * 4

    m1 = es.invert_angles(a, p1, np.minimum(psi0, a), psie)
    assert np.all(rel(m1["p2_n"], p2) < tol(m1["condition"]))
    m2 = es.invert_length(a, p1, b, lbar, a_eq)
    assert np.all(rel(m2["p2_n"], p2) < tol(m2["condition"]))
    m3 = es.invert_right_arm(a, p1, b, lbar, a_eq, psie)
    assert np.all(rel(m3["p2_n"], p2) < tol(m3["condition"]))
    tilted = a > 0
    m4 = es.invert_stiffness(a[tilted], p1[tilted], lbar[tilted], a_eq[tilted],
                             np.minimum(psi0, a)[tilted])
    assert np.all(rel(m4["b_nm2"], b[tilted]) < tol(m4["condition"]))
    f = es.invert_fused(a, p1, b, lbar, psi0_deg=np.minimum(psi0, a), psie_deg=psie,
                        a_eq=a_eq, sigma_psi_deg=np.degrees(1e-3), sigma_a_eq=1e-4)
    assert np.all(rel(f["p2_n"], p2) < tol(f["condition"]))
    # Fusing more readings can only lower mode 2's Cramer-Rao sigma.
    assert np.all(f["p2_sigma_n"] <= 1e-4 / eq["s_m_per_n"] * (1 + 1e-6))
