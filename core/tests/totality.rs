//! Arbitrary f64 (NaN, infinities, subnormals, negatives, huge) into every
//! public function: no panic, and no NaN or infinite weight ever returned.

use elastica_core::elliptic;
use elastica_core::invert::{self, Observation, Readings, Sigmas};
use elastica_core::range::{p2_max_for_sensitivity, p2_min, steelyard_crossover};
use elastica_core::shape::{Point, rod_shape};
use elastica_core::{
    Scale, derivatives, equilibrium, sensitivity, steelyard_a_eq, steelyard_sensitivity,
};
use proptest::prelude::*;

/// Any f64, weighted toward the awkward ones and toward plausible values.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MIN_POSITIVE / 4.0),
        1 => Just(f64::MAX),
        1 => Just(1.0),
        1 => Just(std::f64::consts::FRAC_PI_2),
        4 => -2.0f64..4.0,
        2 => (-300.0f64..300.0).prop_map(|e| 10f64.powf(e)),
    ]
}

fn ok_weight(v: &Result<f64, elastica_core::Error>) -> bool {
    v.as_ref().map_or(true, |w| w.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn elliptic_functions_are_total(x in wild(), k in wild()) {
        for v in [elliptic::ellip_k(k), elliptic::ellip_e(k), elliptic::ellip_f(x, k),
                  elliptic::ellip_e_inc(x, k), elliptic::k_minus_f(x, k), elliptic::am(x, k),
                  elliptic::sn(x, k), elliptic::cn(x, k), elliptic::dn(x, k)].into_iter().flatten() {
            prop_assert!(!v.is_nan(), "NaN at x={x:e} k={k:e}");
        }
    }

    #[test]
    fn model_is_total(a in wild(), p1 in wild(), b in wild(), lbar in wild(), ls in wild(),
                      p2 in wild(), r0 in wild(), r1 in wild(), r2 in wild(), sg in wild()) {
        // Either the arbitrary scale, or a valid one so that the readings
        // reach the solvers.
        let scales = [Scale::new(a, p1, b, lbar, ls).ok(), Scale::new(0.5, 5.0, 0.1, 0.5, 0.1).ok()];
        for s in scales.into_iter().flatten() {
            let e = equilibrium(&s, p2);
            if let Ok(e) = &e {
                prop_assert!(e.a_eq_m.is_finite() && e.psie_rad.is_finite() && e.m2_nm.is_finite());
                let d = derivatives(&s, e);
                prop_assert!(!d.da_dp2.is_nan() && !d.dpsi0_dp2.is_nan() && !d.dpsie_dp2.is_nan());
                let mut pts = [Point::default(); 16];
                if let Ok(n) = rod_shape(&s, e, &mut pts) {
                    prop_assert!(pts[..n].iter().all(|p| !p.x_m.is_nan() && !p.y_m.is_nan()));
                }
            }
            if let Ok(x) = elastica_core::axial_state(&s, p2, r2) {
                prop_assert!(x.force_n.is_finite() && x.stiffness_n_per_m.is_finite() && x.psie_rad.is_finite());
            }
            prop_assert!(ok_weight(&sensitivity(&s, p2)));
            prop_assert!(ok_weight(&steelyard_sensitivity(&s, p2)));
            prop_assert!(ok_weight(&steelyard_a_eq(&s, p2)));
            if let Ok(Some(p)) = p2_min(&s) { prop_assert!(p.is_finite()); }
            let sig = Sigmas { psi0_rad: sg.abs(), psie_rad: sg.abs(), a_eq_m: sg.abs() };
            for m in [invert::angles(p1, r0, r1), invert::length(&s, r2), invert::right_arm(&s, r2, r1),
                      invert::stiffness(&s, r2, r0)].into_iter().flatten() {
                prop_assert!(m.value.is_finite(), "{m:?}");
                prop_assert!(!m.condition.is_nan() && !m.sigma(&sig).is_nan());
            }
            prop_assert!(ok_weight(&invert::length_p2(&s, r2)));
            let o = |v: f64| Some(Observation { value: v, sigma: sg });
            let r = Readings { psi0_rad: o(r0), psie_rad: o(r1), a_eq_m: o(r2) };
            if let Ok(f) = invert::fused_with_friction(&s, &r) {
                prop_assert!(f.p2_n.is_finite() && f.friction_n.is_finite() && f.sigma_n.is_finite(), "{f:?}");
            }
            if let Ok(f) = invert::fused(&s, &r) {
                prop_assert!(f.p2_n.is_finite() && f.sigma_n.is_finite() && !f.chi2.is_nan(), "{f:?}");
            }
        }
    }
}

proptest! {
    // The range scans run hundreds of forward solves each: fewer cases.
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn range_is_total(a in wild(), p1 in wild(), b in wild(), lbar in wild(), smin in wild()) {
        for s in [Scale::new(a, p1, b, lbar, 0.1).ok(), Scale::new(0.3, 2.0, 0.05, 0.4, 0.1).ok()].into_iter().flatten() {
            prop_assert!(ok_weight(&p2_max_for_sensitivity(&s, smin)));
            if let Ok(Some(x)) = steelyard_crossover(&s) { prop_assert!(x.is_finite()); }
        }
    }
}

#[test]
fn scale_rejects_each_bad_field_by_name() {
    use elastica_core::{Error, Problem, Quantity};
    let bad = |q, p| {
        Err(Error::Invalid {
            quantity: q,
            problem: p,
        })
    };
    assert_eq!(
        Scale::new(f64::NAN, 1.0, 1.0, 1.0, 1.0),
        bad(Quantity::Alpha, Problem::NotFinite)
    );
    assert_eq!(
        Scale::new(-0.1, 1.0, 1.0, 1.0, 1.0),
        bad(Quantity::Alpha, Problem::OutOfRange)
    );
    assert_eq!(
        Scale::new(1.6, 1.0, 1.0, 1.0, 1.0),
        bad(Quantity::Alpha, Problem::OutOfRange)
    );
    assert_eq!(
        Scale::new(0.1, 0.0, 1.0, 1.0, 1.0),
        bad(Quantity::P1, Problem::NotPositive)
    );
    assert_eq!(
        Scale::new(0.1, 1.0, -1.0, 1.0, 1.0),
        bad(Quantity::B, Problem::NotPositive)
    );
    assert_eq!(
        Scale::new(0.1, 1.0, 1.0, f64::INFINITY, 1.0),
        bad(Quantity::Lbar, Problem::NotFinite)
    );
    assert_eq!(
        Scale::new(0.1, 1.0, 1.0, 1.0, 0.0),
        bad(Quantity::LStar, Problem::NotPositive)
    );
}
