//! The model against the independent mpmath reference
//! (`data/scale_reference.csv`, `tools/reference/scale_table.py`): forward
//! equilibria, moments, sensitivity, minimum weights, and every inversion
//! fed the reference readings.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{rel, scale_reference};
use elastica_core::invert::{self, Observation, Readings};
use elastica_core::range::p2_min;
use elastica_core::{derivatives, equilibrium};

#[test]
fn table_has_at_least_100_equilibria() {
    let n = scale_reference().iter().filter(|r| r.kind == "eq").count();
    assert!(n >= 100, "only {n} reference equilibria");
}

#[test]
fn forward_matches_reference() {
    let mut worst = [0.0f64; 6];
    for r in scale_reference().iter().filter(|r| r.kind == "eq") {
        let s = r.scale();
        let e = equilibrium(&s, r.p2).unwrap_or_else(|err| panic!("{r:?}: {err}"));
        let d = derivatives(&s, &e);
        let errs = [
            (e.psi0_rad.to_degrees() - r.psi0_deg).abs(),
            (e.psie_rad.to_degrees() - r.psie_deg).abs(),
            rel(e.a_eq_m, r.a_eq),
            (e.m1_nm - r.m1).abs() / r.m1.max(r.m2),
            rel(e.m2_nm, r.m2),
            rel(d.da_dp2, r.s),
        ];
        for (w, v) in worst.iter_mut().zip(errs) {
            *w = w.max(v);
        }
        assert!(errs[0] < 1e-10 && errs[1] < 1e-10, "angles {r:?}: {errs:?}");
        assert!(errs[2] < 1e-11, "a_eq {r:?}: {errs:?}");
        assert!(
            errs[3] < 1e-10 && errs[4] < 1e-10,
            "moments {r:?}: {errs:?}"
        );
        assert!(errs[5] < 1e-8, "S {r:?}: {errs:?}");
    }
    println!(
        "worst: psi0 {:.1e} deg, psie {:.1e} deg, a_eq {:.1e}, M1 {:.1e}, M2 {:.1e}, S {:.1e} (relative)",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
}

#[test]
fn minimum_weight_matches_reference() {
    let mut n = 0;
    for r in scale_reference().iter().filter(|r| r.kind == "min") {
        let got = p2_min(&r.scale()).unwrap().unwrap();
        assert!(rel(got, r.p2) < 1e-11, "{r:?}: {got}");
        n += 1;
    }
    assert!(n >= 30);
}

#[test]
fn inversions_recover_reference_weight() {
    for r in scale_reference().iter().filter(|r| r.kind == "eq") {
        let s = r.scale();
        let (psi0, psie) = (r.psi0_deg.to_radians(), r.psie_deg.to_radians());
        // Readings rounded to f64 carry relative errors of ~1e-16; the
        // tolerance scales with each mode's condition number.
        let tol = |k: f64| 1e-12_f64.max(64.0 * f64::EPSILON * (1.0 + k));
        let m1 = invert::angles(r.p1, psi0, psie).unwrap();
        assert!(
            rel(m1.value, r.p2) < tol(m1.condition),
            "angles {r:?} {m1:?}"
        );
        let m2 = invert::length(&s, r.a_eq).unwrap();
        assert!(
            rel(m2.value, r.p2) < tol(m2.condition),
            "length {r:?} {m2:?}"
        );
        let m3 = invert::right_arm(&s, r.a_eq, psie).unwrap();
        assert!(
            rel(m3.value, r.p2) < tol(m3.condition),
            "right arm {r:?} {m3:?}"
        );
        if r.alpha_deg > 0.0 {
            let m4 = invert::stiffness(&s, r.a_eq, psi0.min(s.alpha_rad())).unwrap();
            assert!(
                rel(m4.value, r.b) < tol(m4.condition),
                "stiffness {r:?} {m4:?}"
            );
        }
        let o = |v: f64, sd: f64| {
            Some(Observation {
                value: v,
                sigma: sd,
            })
        };
        let rd = Readings {
            psi0_rad: o(psi0, 1e-3),
            psie_rad: o(psie, 1e-3),
            a_eq_m: o(r.a_eq, 1e-4),
        };
        let f = invert::fused(&s, &rd).unwrap();
        assert!(rel(f.p2_n, r.p2) < tol(f.condition), "fused {r:?} {f:?}");
        // With S from the reference, the Cramer-Rao sigma of mode 2 alone is
        // sigma_a / S; fusing more readings can only lower it.
        assert!(
            f.sigma_n <= 1e-4 / r.s * (1.0 + 1e-6),
            "fused sigma {r:?} {f:?}"
        );
    }
}
