//! The physics edges an independent reference check found (hardening
//! issue, item 8): each case failed before its fix.

use elastica_core::invert::{Observation, Readings, fused, fused_with_friction, length, right_arm};
use elastica_core::range::p2_min;
use elastica_core::{Error, Scale, derivatives, equilibrium};

fn obs(v: f64, sd: f64) -> Option<Observation> {
    Some(Observation {
        value: v,
        sigma: sd,
    })
}

/// The friction fit and the right-arm mode read the right tip alike: a tip
/// at pi exactly is over range (the fit used to clamp it and return a
/// finite wrong weight), beyond pi or short of alpha invalid, and a tip
/// short of the horizontal (a rod held by friction) a weight.
#[test]
fn the_friction_fit_and_the_right_arm_judge_the_right_tip_alike() {
    let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
    let a = 0.27824;
    let fit = |psie: f64| {
        let r = Readings {
            psi0_rad: None,
            psie_rad: obs(psie, 1e-3),
            a_eq_m: obs(a, 1e-4),
        };
        fused_with_friction(&s, &r).map(|f| f.p2_n)
    };
    assert_eq!(fit(180f64.to_radians()), Err(Error::OverRange));
    assert_eq!(
        right_arm(&s, a, 180f64.to_radians()).map(|e| e.value),
        Err(Error::OverRange)
    );
    for deg in [181.0f64, 29.0, -1.0] {
        let (f, r) = (fit(deg.to_radians()), right_arm(&s, a, deg.to_radians()));
        assert!(matches!(f, Err(Error::Invalid { .. })), "{deg}: {f:?}");
        assert!(matches!(r, Err(Error::Invalid { .. })), "{deg}: {r:?}");
    }
    let (f, r) = (
        fit(89f64.to_radians()).unwrap(),
        right_arm(&s, a, 89f64.to_radians()).unwrap().value,
    );
    assert!((f / r - 1.0).abs() < 1e-12, "{f} vs {r}");
}

/// Readings within 1e-10 of the minimum weight: the fused fit returns the
/// weight every single mode returns (it used to call them below range, or
/// stop at a wrong minimum 10 times too heavy).
#[test]
fn the_fused_fit_reads_weights_just_above_the_minimum() {
    for (alpha, group) in [
        (60.0f64, 0.01),
        (75.0, 0.05),
        (85.0, 0.001),
        (85.0, 0.05),
        (89.9, 0.2),
        (0.5, 0.2),
    ] {
        let s = Scale::new(alpha.to_radians(), 5.0, group * 5.0 * 0.25, 0.5, 0.1).unwrap();
        let pmin = p2_min(&s).unwrap().unwrap();
        for rel in [1e-9, 1e-10, 1e-11] {
            let p2 = pmin * (1.0 + rel);
            let e = equilibrium(&s, p2).unwrap();
            for with_a in [false, true] {
                let r = Readings {
                    psi0_rad: obs(e.psi0_rad, 1e-4),
                    psie_rad: obs(e.psie_rad, 1e-4),
                    a_eq_m: if with_a { obs(e.a_eq_m, 1e-5) } else { None },
                };
                let f = fused(&s, &r)
                    .unwrap_or_else(|x| panic!("alpha {alpha} group {group} rel {rel}: {x:?}"));
                assert!(
                    (f.p2_n / p2 - 1.0).abs() < 1e-8,
                    "alpha {alpha} group {group} rel {rel}: {}",
                    f.p2_n / p2 - 1.0
                );
            }
        }
    }
}

/// At the horizontal a weight of 1e-17 P1 still has its equilibrium (a_eq
/// = lbar P2 / P1 = 1e-17 m, S = lbar / P1): it used to come out 0 and 0.
#[test]
fn a_tiny_weight_at_the_horizontal_has_its_equilibrium() {
    let s = Scale::new(std::f64::consts::FRAC_PI_2, 5.0, 0.1, 0.5, 0.1).unwrap();
    let e = equilibrium(&s, 1e-16).unwrap();
    assert!((e.a_eq_m / 1e-17 - 1.0).abs() < 1e-6, "{}", e.a_eq_m);
    let d = derivatives(&s, &e);
    assert!((d.da_dp2 / 0.1 - 1.0).abs() < 1e-6, "{}", d.da_dp2);
}

/// Near the horizontal the complement keeps its digits: the minimum weight
/// grows with it, step by step, where an f64 alpha would round three
/// complements to one.
#[test]
fn the_complement_keeps_its_digits_near_the_horizontal() {
    let c = 1.7e-12;
    let m: Vec<f64> = [1.0, 1.0 + 1e-6, 1.0 + 2e-6]
        .iter()
        .map(|f| {
            p2_min(&Scale::from_complement(c * f, 5.0, 0.1, 0.5, 0.1).unwrap())
                .unwrap()
                .unwrap()
        })
        .collect();
    assert!(m[0] < m[1] && m[1] < m[2], "{m:?}");
    assert!(m[0] > 5.0 * libm::sin(c), "above P1 cos alpha: {m:?}");
    // An f64 alpha cannot tell them apart.
    let a: Vec<f64> = [1.0, 1.0 + 1e-6]
        .iter()
        .map(|f| std::f64::consts::FRAC_PI_2 - c * f)
        .collect();
    assert_eq!(a[0], a[1]);
}

/// A sliding length of 1e-200 m is the minimum weight, not a failure.
#[test]
fn a_vanishing_left_arm_reads_the_minimum_weight() {
    let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
    let pmin = p2_min(&s).unwrap().unwrap();
    for a in [1e-200, 1e-300, 5e-324] {
        let e = length(&s, a).unwrap();
        assert!((e.value / pmin - 1.0).abs() < 1e-14, "{a}: {}", e.value);
    }
}

/// Absurd rods are refused by name (B), not left to fail to converge.
#[test]
fn absurd_rods_are_refused_by_name() {
    for (p1, b, lbar) in [
        (1e300, 0.1, 0.5),
        (5.0, 1e-300, 0.5),
        (5.0, 0.1, 1e300),
        (5e-320, 0.1, 0.5),
    ] {
        let e = Scale::new(0.5, p1, b, lbar, 0.1);
        assert!(
            matches!(
                e,
                Err(Error::Invalid {
                    quantity: elastica_core::Quantity::B,
                    ..
                })
            ),
            "P1 {p1} B {b} lbar {lbar}: {e:?}"
        );
    }
}

/// The edges that gave a wrong answer or exit code.
#[test]
fn the_edges_of_issue_18_give_no_weight_or_the_right_one() {
    use elastica_core::invert::{LengthInverter, angles};
    // A horizontal left tip at a horizontal sleeve: cos(pi/2) rounds to
    // 6e-17, a "weight" of 6e-16 N with a condition of 1e16: none.
    let psie = 128.2042f64.to_radians();
    assert_eq!(
        angles(5.0, core::f64::consts::FRAC_PI_2, psie).err(),
        Some(Error::BelowRange)
    );
    // Just short of it, a true (small) weight: P2 = P1 cos psi0 / -cos psie.
    let e = angles(5.0, 89.99f64.to_radians(), psie).unwrap();
    let want = 5.0 * 89.99f64.to_radians().cos() / -psie.cos();
    assert!((e.value / want - 1.0).abs() < 1e-14, "{e:?}");
    // a_eq = 0 is the rod against the weight's end stop, not the minimum
    // weight; just above it, the minimum weight.
    let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
    assert_eq!(length(&s, 0.0).err(), Some(Error::BelowRange));
    assert_eq!(
        LengthInverter::new(&s).p2(0.0).err(),
        Some(Error::BelowRange)
    );
    let pmin = p2_min(&s).unwrap().unwrap();
    let near = length(&s, 1e-9).unwrap();
    assert!(
        near.value > pmin && near.value < pmin * (1.0 + 1e-6),
        "{near:?}"
    );
    // A rod exactly at B/(P1 lbar^2) = 1e-4, whose quotient rounds an ulp
    // under, is accepted.
    let b = 0.0021097;
    assert!(b / 7.3 / 1.7 / 1.7 < 1e-4);
    assert!(Scale::new(3e-6f64.to_radians(), 7.3, b, 1.7, 0.1).is_ok());
    assert!(Scale::new(3e-6f64.to_radians(), 7.3, b * (1.0 - 1e-9), 1.7, 0.1).is_err());
    // Sigmas of 1e-300 (weights of 1e600): the fused fit still answers,
    // from a_eq alone the forward model's weight, its sigma floored at the
    // reading's own rounding.
    let eq = equilibrium(&s, 8.0).unwrap();
    let f = fused(
        &s,
        &Readings {
            psi0_rad: None,
            psie_rad: None,
            a_eq_m: obs(eq.a_eq_m, 1e-300),
        },
    )
    .unwrap();
    assert!((f.p2_n - 8.0).abs() < 1e-12, "{f:?}");
    assert!(
        f.sigma_n > 0.0 && f.sigma_n < 1e-12 && f.chi2 < 1.0,
        "{f:?}"
    );
    // All three at 1e-300: the exact readings fit (chi-square finite).
    let f = fused(
        &s,
        &Readings {
            psi0_rad: obs(eq.psi0_rad, 1e-300),
            psie_rad: obs(eq.psie_rad, 1e-300),
            a_eq_m: obs(eq.a_eq_m, 1e-300),
        },
    )
    .unwrap();
    assert!((f.p2_n - 8.0).abs() < 1e-12 && f.chi2.is_finite(), "{f:?}");
}

/// On a horizontal sleeve mode 2 reads the weight of
/// an absurdly short left arm too (P2 = P1^2 a / ... in the parabola
/// limit: at P1 5 N, B 0.1 N m^2, lbar 0.5 m, a_eq 1e-60 m weighs 1e-59 N,
/// as 1e-50 m weighs 1e-49 N, which the solvers always reached).
#[test]
fn a_horizontal_sleeve_reads_the_shortest_arms() {
    let s = Scale::new(core::f64::consts::FRAC_PI_2, 5.0, 0.1, 0.5, 0.1).unwrap();
    for (a, p2) in [
        (1e-50, 1e-49),
        (1e-60, 1e-59),
        (1e-100, 1e-99),
        (1e-140, 1e-139),
    ] {
        let e = length(&s, a).unwrap();
        assert!((e.value / p2 - 1.0).abs() < 1e-12, "{a}: {e:?}");
    }
}

/// The sliding stiffness at the balance near and at
/// the horizontal, against tools/reference/stiffness_edges.py (mpmath, 60
/// digits, no code shared). At 89.999999 deg dF/da's condition in 90 -
/// alpha is 2.5e6, so about 1e-9 is due (the issue's figure of 8.3024e-5
/// there disagrees with this reference, which matches core); at 90 deg
/// with P2 = 1e9 N the right arm is 1.4e-6 m of a 100 m rod, and dF/da
/// re-solved from a_eq kept only 3.9e-9 of it; from the balance's own
/// tip angles it is right to rounding.
#[test]
fn the_sliding_stiffness_near_the_horizontal_matches_the_reference() {
    use elastica_core::sliding_stiffness;
    let c = (90.0f64 - 89.999999).to_radians();
    let s = Scale::from_complement(c, 1000.0, 1000.0, 100.0, 0.1).unwrap();
    let e = equilibrium(&s, 0.0018683758134016022).unwrap();
    assert!(
        (e.a_eq_m / 8.320_406_748_019_004e-8 - 1.0).abs() < 3e-9,
        "{e:?}"
    );
    let k = sliding_stiffness(&s, &e).unwrap();
    assert!((k / 8.355_310_156_088_262e-5 - 1.0).abs() < 3e-9, "{k}");
    let s = Scale::new(core::f64::consts::FRAC_PI_2, 1000.0, 1000.0, 100.0, 0.1).unwrap();
    let e = equilibrium(&s, 1e9).unwrap();
    assert!(
        (e.a_eq_m / 99.999_998_585_786_44 - 1.0).abs() < 1e-15,
        "{e:?}"
    );
    let k = sliding_stiffness(&s, &e).unwrap();
    assert!((k / 1_414_213_562.371_209_4 - 1.0).abs() < 1e-13, "{k}");
}
