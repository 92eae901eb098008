//! Property tests: forward model -> every inversion over the whole domain.
//!
//! Domain: alpha in [0, 90] deg (both ends included), P1 in [0.1, 100] N,
//! the stiffness group B / (P1 lbar^2) from 1e-3 (very flexible) to 10
//! (stiff), lbar in [0.05, 2] m, and P2 from within 1e-6 of the minimum
//! measurable weight to 1000 times above it (at 90 deg: 1e-3 to 1e3 P1).
//!
//! Bound: relative error on P2 (or B) at most `C eps (1 + kappa)` with
//! C = 32 and kappa the mode's reported condition number, which is below
//! 1e-12 wherever kappa < 140 (well conditioned).

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_core::invert::{self, Observation, Readings};
use elastica_core::range::p2_min;
use elastica_core::{Scale, equilibrium};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

const C: f64 = 32.0;

fn bound(kappa: f64) -> f64 {
    C * f64::EPSILON * (1.0 + kappa)
}

fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(FRAC_PI_2), 6 => 0.0..FRAC_PI_2, 1 => 0.0..1e-3]
}

prop_compose! {
    fn case()(a in alpha(), p1 in 0.1f64..100.0, lg in -3.0f64..1.0, lbar in 0.05f64..2.0, lx in -6.0f64..3.0)
        -> (Scale, f64) {
        let b = 10f64.powf(lg) * p1 * lbar * lbar;
        let s = Scale::new(a, p1, b, lbar, 0.1).unwrap();
        let p2 = match p2_min(&s).unwrap() {
            Some(pm) => pm * (1.0 + 10f64.powf(lx)),
            None => p1 * 10f64.powf(lx / 3.0 * 2.0 - 1.0).clamp(1e-3, 1e3),
        };
        (s, p2)
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn every_mode_recovers_p2((s, p2) in case()) {
        let e = equilibrium(&s, p2).unwrap();
        let m1 = invert::angles(s.p1_n(), e.psi0_rad, e.psie_rad).unwrap();
        prop_assert!(rel(m1.value, p2) <= bound(m1.condition), "angles {} kappa {}", rel(m1.value, p2), m1.condition);
        let m2 = invert::length(&s, e.a_eq_m).unwrap();
        prop_assert!(rel(m2.value, p2) <= bound(m2.condition), "length {} kappa {}", rel(m2.value, p2), m2.condition);
        let m3 = invert::right_arm(&s, e.a_eq_m, e.psie_rad).unwrap();
        prop_assert!(rel(m3.value, p2) <= bound(m3.condition), "right arm {} kappa {}", rel(m3.value, p2), m3.condition);
        if s.alpha_rad() > 0.0 && e.a_eq_m > 0.0 && e.psi0_rad < s.alpha_rad() {
            let m4 = invert::stiffness(&s, e.a_eq_m, e.psi0_rad).unwrap();
            prop_assert!(rel(m4.value, s.b_nm2()) <= bound(m4.condition), "stiffness {} kappa {}", rel(m4.value, s.b_nm2()), m4.condition);
        }
        let o = |v: f64, sd: f64| Some(Observation { value: v, sigma: sd });
        let r = Readings { psi0_rad: o(e.psi0_rad, 1e-3), psie_rad: o(e.psie_rad, 1e-3), a_eq_m: o(e.a_eq_m, 1e-4 * s.lbar_m()) };
        let f = invert::fused(&s, &r).unwrap();
        prop_assert!(rel(f.p2_n, p2) <= bound(f.condition), "fused {} kappa {}", rel(f.p2_n, p2), f.condition);
        prop_assert!(f.chi2 < 1e-12, "chi2 {}", f.chi2);
    }

    #[test]
    fn length_inverter_matches_plain_mode_2((s, p2) in case(), frac in 0.0f64..1.0) {
        let inv = invert::LengthInverter::new(&s);
        let e = equilibrium(&s, p2).unwrap();
        // At the equilibrium's a_eq and at an arbitrary a_eq of the rod.
        for a in [e.a_eq_m, frac * s.lbar_m()] {
            match (invert::length(&s, a), inv.p2(a)) {
                // Both solve the same equations to a few ulp of the unknowns.
                (Ok(x), Ok(y)) => prop_assert!(rel(x.value, y) <= 16.0 * f64::EPSILON * (1.0 + x.condition), "a {a}: {x:?} vs {y}"),
                (x, y) => prop_assert_eq!(x.map(|e| e.value), y),
            }
        }
    }

    #[test]
    fn fused_subsets_recover_p2((s, p2) in case(), mask in 1u8..8) {
        let e = equilibrium(&s, p2).unwrap();
        let pick = |bit: u8, v: f64, sd: f64| (mask & bit != 0).then_some(Observation { value: v, sigma: sd });
        let r = Readings {
            psi0_rad: pick(1, e.psi0_rad, 2e-3),
            psie_rad: pick(2, e.psie_rad, 2e-3),
            a_eq_m: pick(4, e.a_eq_m, 1e-4 * s.lbar_m()),
        };
        // psi0 alone does not determine P2 at alpha = 0 (it is always 0).
        prop_assume!(!(mask == 1 && s.alpha_rad() == 0.0));
        let f = invert::fused(&s, &r);
        // A single angle may not determine P2; then the fit must say so.
        if mask == 1 || mask == 2 {
            prop_assume!(f != Err(elastica_core::Error::Indeterminate));
        }
        prop_assert!(f.is_ok(), "mask {mask}: {f:?}");
        let f = f.unwrap();
        // The fit reproduces the readings (a single angle to 1e-3 of its
        // sigma: where psie(P2) turns, its slope vanishes and Gauss-Newton
        // converges only linearly) ...
        let chi2_max = if mask.count_ones() == 1 { 1e-6 } else { 1e-12 };
        prop_assert!(f.chi2 < chi2_max, "mask {mask}: chi2 {}", f.chi2);
        // ... and is P2 itself wherever the readings determine P2 uniquely:
        // a_eq(P2) is monotone, and so is the balance with both angles. A
        // single angle need not be (psie(P2) turns near the minimum weight
        // of very flexible rods), so there only the fit is required.
        if mask & 4 != 0 || mask == 3 {
            prop_assert!(rel(f.p2_n, p2) <= bound(f.condition), "mask {mask}: {} kappa {}", rel(f.p2_n, p2), f.condition);
        }
    }
}
