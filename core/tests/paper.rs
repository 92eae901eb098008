//! The figures and claims of section 7 of the notes, and the reference
//! values recorded in PHYSICS.md.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_core::range::{p2_min, steelyard_crossover};
use elastica_core::{Error, Scale, equilibrium, sensitivity, steelyard_sensitivity};

fn scale(alpha_deg: f64, p1: f64, b: f64, lbar: f64) -> Scale {
    Scale::new(alpha_deg.to_radians(), p1, b, lbar, 0.1).unwrap()
}

/// Fig. 39: alpha = 0, theta_end = 131.81 deg. Erratum: the caption says
/// "P2 = 2 N and P1 = 3 N", but (217) `P2 cos(theta_end) + P1 = 0` with
/// (218) `P1/P2 <= 1` gives cos(theta_end) = -2/3 only for P1 = 2 N and
/// P2 = 3 N: the caption swaps the loads (PHYSICS.md, "Checks and errata").
#[test]
fn fig39_vertical_sleeve() {
    let s = scale(0.0, 2.0, 0.1, 0.5);
    let e = equilibrium(&s, 3.0).unwrap();
    assert!((e.theta_end_rad.to_degrees() - 131.81).abs() < 0.01);
    assert!((e.theta_end_rad.to_degrees() - 131.810_314_895_779).abs() < 1e-10);
    assert!((e.a_eq_m - 0.072_685_653_263_4).abs() < 1e-12);
    assert_eq!(e.psi0_rad, 0.0);
    // With the loads as printed there is no equilibrium at all (218).
    let swapped = scale(0.0, 3.0, 0.1, 0.5);
    assert_eq!(equilibrium(&swapped, 2.0), Err(Error::BelowRange));
}

#[test]
fn physics_md_reference_point() {
    let s = scale(30.0, 5.0, 0.1, 0.5);
    let e = equilibrium(&s, 8.0).unwrap();
    assert!((e.psi0_rad.to_degrees() - 8.292_126_844_127_48).abs() < 1e-11);
    assert!((e.psie_rad.to_degrees() - 128.204_200_731_32).abs() < 1e-10);
    assert!((e.theta0_rad - -0.378_873_860_175_268).abs() < 1e-13);
    assert!((e.theta_end_rad - 1.713_986_642_050_96).abs() < 1e-13);
    assert!((e.a_eq_m - 0.278_240_709_009_155).abs() < 1e-13);
    assert!((sensitivity(&s, 8.0).unwrap() - 0.024_678_826_828_496_4).abs() < 1e-13);
}

#[test]
fn minimum_measurable_weight_exists_below_90_deg_only() {
    let expected = [
        (0.0, 5.129_390_544_87),
        (30.0, 4.438_386_565_52),
        (60.0, 2.665_130_479_87),
    ];
    for (alpha, p) in expected {
        let s = scale(alpha, 5.0, 0.1, 0.5);
        let pmin = p2_min(&s).unwrap().unwrap();
        assert!((pmin - p).abs() < 1e-10, "alpha {alpha}: {pmin}");
        assert!(pmin > 5.0 * alpha.to_radians().cos());
        assert_eq!(equilibrium(&s, pmin * (1.0 - 1e-9)), Err(Error::BelowRange));
        let e = equilibrium(&s, pmin * (1.0 + 1e-9)).unwrap();
        assert!(
            e.a_eq_m < 1e-6,
            "a_eq at the minimum should vanish: {}",
            e.a_eq_m
        );
    }
    let s = scale(90.0, 5.0, 0.1, 0.5);
    assert_eq!(p2_min(&s).unwrap(), None);
    for p2 in [1e-3, 0.1, 1.0, 100.0] {
        assert!(equilibrium(&s, p2).is_ok(), "P2 = {p2} at 90 deg");
    }
}

#[test]
fn flexible_rod_minimum_tends_to_p1_cos_alpha() {
    for alpha in [0.0, 30.0, 60.0] {
        let bound = 5.0 * f64::to_radians(alpha).cos();
        let mut prev = f64::INFINITY;
        for b in [0.2, 0.1, 0.05, 0.03] {
            let pmin = p2_min(&scale(alpha, 5.0, b, 0.5)).unwrap().unwrap();
            assert!(pmin > bound && pmin < prev, "alpha {alpha} B {b}: {pmin}");
            prev = pmin;
        }
        assert!(prev / bound - 1.0 < 0.01, "alpha {alpha}: {prev}");
        // Very flexible: the excess over P1 cos alpha falls below one ulp.
        let pmin = p2_min(&scale(alpha, 5.0, 1e-3, 0.5)).unwrap().unwrap();
        assert!(pmin >= bound && pmin / bound - 1.0 < 1e-12);
    }
}

#[test]
fn sensitivity_grows_as_alpha_goes_to_zero() {
    for p2 in [6.0, 8.0, 12.0, 30.0] {
        let mut prev = 0.0;
        for alpha in [90.0, 75.0, 60.0, 45.0, 30.0, 15.0, 0.0] {
            let v = sensitivity(&scale(alpha, 5.0, 0.1, 0.5), p2).unwrap();
            assert!(v > prev, "P2 {p2} alpha {alpha}: S {v} not above {prev}");
            prev = v;
        }
    }
}

/// Fig. 42: a lower B/lbar^2 widens the range (lower minimum weight) and
/// raises the sensitivity, which peaks at the bottom of the range. Far above
/// the minimum (P2 of a few P1) the stiffer rod's curve is the steeper one
/// in this model, so the claim is checked where the figure makes it: at the
/// bottom of each range.
#[test]
fn lower_stiffness_widens_range_and_raises_sensitivity() {
    for alpha in [0.0, 30.0, 60.0] {
        let mut prev: Option<(f64, f64)> = None;
        for b in [0.2, 0.1, 0.05, 0.02] {
            let s = scale(alpha, 5.0, b, 0.5);
            let pmin = p2_min(&s).unwrap().unwrap();
            let peak = sensitivity(&s, pmin * (1.0 + 1e-9)).unwrap();
            // S is largest at the bottom of the range.
            assert!(peak > sensitivity(&s, pmin * 1.05).unwrap());
            if let Some((p, k)) = prev {
                assert!(
                    pmin < p && peak > k,
                    "alpha {alpha} B {b}: range {pmin} vs {p}, S {peak} vs {k}"
                );
            }
            prev = Some((pmin, peak));
        }
    }
    // Longer rod, same B: also a lower B/lbar^2.
    let long = scale(30.0, 5.0, 0.1, 0.7);
    assert!(
        p2_min(&long).unwrap().unwrap() < p2_min(&scale(30.0, 5.0, 0.1, 0.5)).unwrap().unwrap()
    );
}

#[test]
fn against_the_steelyard() {
    // 15-26 times more sensitive at the minimum weight (PHYSICS.md).
    for alpha in [0.0, 30.0, 60.0] {
        let s = scale(alpha, 5.0, 0.1, 0.5);
        let p = p2_min(&s).unwrap().unwrap() * (1.0 + 1e-9);
        let ratio = sensitivity(&s, p).unwrap() / steelyard_sensitivity(&s, p).unwrap();
        assert!(
            (14.5..27.0).contains(&ratio),
            "alpha {alpha}: ratio {ratio}"
        );
    }
    // ... and less sensitive above about 11-14 N for alpha >= 30 deg.
    for alpha in [30.0, 60.0] {
        let x = steelyard_crossover(&scale(alpha, 5.0, 0.1, 0.5))
            .unwrap()
            .unwrap();
        assert!((11.0..14.5).contains(&x), "alpha {alpha}: crossover {x}");
    }
}

#[test]
fn at_90_deg_sensitivity_peaks_near_p1() {
    let s = scale(90.0, 5.0, 0.1, 0.5);
    let at = |p: f64| sensitivity(&s, p).unwrap();
    // A local maximum near P2 = P1 between a dip near 3 N and the fall above.
    assert!(at(5.0) > at(3.0) && at(5.0) > at(4.0) && at(5.0) > at(6.0) && at(5.0) > at(25.0));
    assert!(at(3.0) < at(1.0));
}

/// The analytic slopes (implicit differentiation with the one-R_D arm
/// derivative) against central finite differences of the forward model.
#[test]
fn derivatives_match_finite_differences() {
    use elastica_core::derivatives;
    for alpha in [0.0, 10.0, 30.0, 60.0, 89.0, 90.0] {
        for (b, factor) in [(0.1, 1.05), (0.1, 2.0), (0.02, 1.5), (1.0, 3.0)] {
            let s = scale(alpha, 5.0, b, 0.5);
            let p2 = p2_min(&s).unwrap().unwrap_or(0.5) * factor;
            let e = equilibrium(&s, p2).unwrap();
            let d = derivatives(&s, &e);
            let h = 1e-5 * p2;
            let (up, dn) = (
                equilibrium(&s, p2 + h).unwrap(),
                equilibrium(&s, p2 - h).unwrap(),
            );
            let fd = |f: fn(&elastica_core::Equilibrium) -> f64| (f(&up) - f(&dn)) / (2.0 * h);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(b.abs()) + 1e-12;
            assert!(
                close(d.da_dp2, fd(|e| e.a_eq_m)),
                "alpha {alpha} B {b}: S {} vs {}",
                d.da_dp2,
                fd(|e| e.a_eq_m)
            );
            assert!(
                close(d.dpsi0_dp2, fd(|e| e.psi0_rad)),
                "alpha {alpha} B {b}: dpsi0 {} vs {}",
                d.dpsi0_dp2,
                fd(|e| e.psi0_rad)
            );
            assert!(
                close(d.dpsie_dp2, fd(|e| e.psie_rad)),
                "alpha {alpha} B {b}: dpsie {} vs {}",
                d.dpsie_dp2,
                fd(|e| e.psie_rad)
            );
        }
    }
}
