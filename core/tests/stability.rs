//! The sliding force law and the stability of the equilibrium.
//!
//! Independent check: the total potential energy Pi(a) (bending energy of
//! both arms plus the loads' gravitational energy), integrated by RK4 from
//! the arm equations, must have F = -dPi/da; and its curvature decides
//! stability. Finding: Pi has a MAXIMUM at the frictionless equilibrium, so
//! the scale is unstable in sliding and only sleeve friction holds the rod.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::scale_reference;
use elastica_core::{Scale, axial_state, equilibrium, sliding_stiffness};
use proptest::prelude::*;

/// RK4 over (psi, psi', y, U) along an arm: B psi'' = load * sin(psi).
fn arm(psi: f64, dpsi: f64, load_over_b: f64, b: f64, len: f64) -> [f64; 4] {
    let f = |s: [f64; 4]| {
        [
            s[1],
            load_over_b * s[0].sin(),
            s[0].cos(),
            0.5 * b * s[1] * s[1],
        ]
    };
    let n = 4000;
    let h = len / n as f64;
    let mut s = [psi, dpsi, 0.0, 0.0];
    for _ in 0..n {
        let k1 = f(s);
        let k2 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
        let k3 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
        let k4 = f(std::array::from_fn(|i| s[i] + h * k3[i]));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    s
}

/// Pi(a) with the arms in their quasi-static shapes (tip angles from core,
/// everything else integrated here).
fn energy(s: &Scale, p2: f64, a: f64) -> f64 {
    let st = axial_state(s, p2, a).unwrap();
    let (p1, b, alpha) = (s.p1_n(), s.b_nm2(), s.alpha_rad());
    let l = arm(st.psi0_rad, 0.0, p1 / b, b, a);
    assert!(
        (l[0] - alpha).abs() < 1e-8,
        "left arm must end on the sleeve axis"
    );
    let m2 = (2.0 * p2 * (alpha.cos() - st.psie_rad.cos()) / b)
        .max(0.0)
        .sqrt();
    let r = arm(alpha, m2, -p2 / b, b, s.lbar_m() - a);
    assert!(
        (r[0] - st.psie_rad).abs() < 1e-7 && r[1].abs() < 1e-5,
        "right arm must end free"
    );
    let y_left = -l[2];
    let y_right = s.l_star_m() * alpha.cos() + r[2];
    l[3] + r[3] + p1 * y_left + p2 * y_right
}

#[test]
fn force_is_minus_energy_slope_and_equilibrium_is_an_energy_maximum() {
    for (alpha, p2) in [(30.0, 8.0), (0.0, 6.0), (60.0, 4.0), (90.0, 3.0)] {
        let s = Scale::new(f64::to_radians(alpha), 5.0, 0.1, 0.5, 0.1).unwrap();
        let e = equilibrium(&s, p2).unwrap();
        let h = 2e-3;
        let (lo, mid, hi) = (
            energy(&s, p2, e.a_eq_m - h),
            energy(&s, p2, e.a_eq_m),
            energy(&s, p2, e.a_eq_m + h),
        );
        assert!(
            mid > lo && mid > hi,
            "alpha {alpha}: Pi is not a maximum: {lo} {mid} {hi}"
        );
        let k = sliding_stiffness(&s, &e).unwrap();
        let curvature = (lo - 2.0 * mid + hi) / (h * h);
        assert!(
            (curvature + k).abs() < 1e-3 * k,
            "alpha {alpha}: -Pi'' {} vs dF/da {k}",
            -curvature
        );
        for a in [e.a_eq_m - 0.02, e.a_eq_m + 0.03] {
            let dpi = (energy(&s, p2, a + 1e-4) - energy(&s, p2, a - 1e-4)) / 2e-4;
            let f = axial_state(&s, p2, a).unwrap().force_n;
            assert!(
                (f + dpi).abs() < 1e-5 * (1.0 + f.abs()),
                "alpha {alpha} a {a}: F {f} vs -dPi/da {}",
                -dpi
            );
        }
    }
}

#[test]
fn force_vanishes_at_every_reference_equilibrium() {
    for r in scale_reference().iter().filter(|r| r.kind == "eq") {
        let s = r.scale();
        let st = axial_state(&s, r.p2, r.a_eq).unwrap();
        assert!(
            st.force_n.abs() < 1e-9 * (r.p1 + r.p2),
            "{r:?}: F = {}",
            st.force_n
        );
        assert!(
            (st.psie_rad.to_degrees() - r.psie_deg).abs() < 1e-8,
            "{r:?}: {st:?}"
        );
    }
}

#[test]
fn stiffness_matches_finite_differences() {
    for (alpha, p2, a) in [
        (30.0, 8.0, 0.2),
        (30.0, 8.0, 0.35),
        (0.0, 6.0, 0.1),
        (75.0, 2.0, 0.3),
        (90.0, 12.0, 0.45),
    ] {
        let s = Scale::new(f64::to_radians(alpha), 5.0, 0.1, 0.5, 0.1).unwrap();
        let h = 1e-6;
        let f = |a: f64| axial_state(&s, p2, a).unwrap().force_n;
        let fd = (f(a + h) - f(a - h)) / (2.0 * h);
        let k = axial_state(&s, p2, a).unwrap().stiffness_n_per_m;
        assert!(
            (k - fd).abs() < 1e-5 * k.abs().max(1.0),
            "alpha {alpha} a {a}: {k} vs {fd}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    /// Unstable everywhere: both arms' terms of dF/da are positive.
    #[test]
    fn every_equilibrium_is_unstable_in_sliding(alpha in 0.0f64..=std::f64::consts::FRAC_PI_2, lg in -2.5f64..0.5, x in -4.0f64..2.0) {
        let s = Scale::new(alpha, 5.0, 10f64.powf(lg) * 5.0 * 0.25, 0.5, 0.1).unwrap();
        let p2 = elastica_core::range::p2_min(&s).unwrap().map_or(5.0 * 10f64.powf(x), |p| p * (1.0 + 10f64.powf(x)));
        let e = equilibrium(&s, p2).unwrap();
        let k = sliding_stiffness(&s, &e).unwrap();
        prop_assert!(k > 0.0, "alpha {alpha} P2 {p2}: dF/da = {k}");
    }
}
