//! Every inversion with a centring spring on random stable sprung
//! equilibria across the domain: the spring's mode 1 (angles
//! and length), mode 2 (length) and fused fit, and mode 3 (the right arm,
//! which needs no spring), recover the weight the equilibrium was built
//! for, to their condition numbers, wherever the balance is stable, the
//! right tip below the horizontal included.

use elastica_core::invert::{Observation, Readings};
use elastica_core::range::p2_min;
use elastica_core::spring::SpringScale;
use elastica_core::{Error, Scale, axial_state};
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, max_global_rejects: 8192, ..ProptestConfig::default() })]

    #[test]
    fn every_mode_recovers_a_stable_sprung_weight(
        alpha_deg in 0.0f64..89.0,
        log_flex in -3.0f64..1.0,
        load in 1.05f64..8.0,
        at in 0.1f64..0.9,
        log_margin in -1.0f64..1.0,
    ) {
        let (p1, lbar) = (5.0, 0.5);
        let s = Scale::new(alpha_deg.to_radians(), p1, libm::pow(10.0, log_flex) * p1 * lbar * lbar, lbar, 0.1).unwrap();
        let p2 = p2_min(&s).unwrap().map_or(load * 0.2 * p1, |m| load * m);
        let a = at * lbar;
        let x = axial_state(&s, p2, a).unwrap();
        // A spring stiffer than dF/da, at the rest length that balances
        // the arms' force here: a stable equilibrium at (P2, a).
        let mut k = x.stiffness_n_per_m.max(0.0) + libm::pow(10.0, log_margin) * (x.stiffness_n_per_m.abs() + p1 / lbar);
        // Stiff enough that its rest length lies on the rod.
        let room = if x.force_n > 0.0 { a } else { lbar - a };
        k = k.max(1.1 * x.force_n.abs() / room);
        let rest = a - x.force_n / k;
        prop_assume!((0.0..=lbar).contains(&rest));
        let sp = SpringScale::new(s, k, rest).unwrap();
        let eps = f64::EPSILON;

        // Mode 1: P2 = (k (a - rest) - P1 cos psi0) / cos psie.
        let ce = libm::cos(x.psie_rad);
        let kappa1 = (x.psi0_rad * p1 * libm::sin(x.psi0_rad) / ce).abs() / p2
            + (x.psie_rad * libm::tan(x.psie_rad)).abs()
            + (a * k / ce).abs() / p2;
        let m1 = sp.angles(x.psi0_rad, x.psie_rad, a).unwrap();
        prop_assert!(rel(m1, p2) <= 1e-12 + 64.0 * eps * kappa1, "mode 1 {m1} for {p2} (kappa {kappa1}, psie {})", x.psie_rad);

        // Mode 2: the stable weight at a, unless two weights rest there.
        let kappa2 = (a * (k - x.stiffness_n_per_m) / (x.dforce_dp2 * p2)).abs();
        match sp.length(a) {
            Ok(m2) => prop_assert!(rel(m2, p2) <= 1e-10 + 1e3 * eps * kappa2, "mode 2 {m2} for {p2} (kappa {kappa2})"),
            Err(Error::Indeterminate) => {}
            Err(e) => prop_assert!(false, "mode 2: {e:?} for {p2} at {a} (psie {})", x.psie_rad),
        }

        // Mode 3 needs no spring (the right arm alone): the same weight.
        let m3 = elastica_core::invert::right_arm(&s, a, x.psie_rad);
        // (A tip that rounds to pi is over range for it: no arm bends that far.)
        if x.psie_rad >= core::f64::consts::FRAC_PI_2 && x.psie_rad < core::f64::consts::PI - 1e-9 {
            let m3 = m3.unwrap();
            prop_assert!(rel(m3.value, p2) <= 1e-12 + 64.0 * eps * m3.condition, "mode 3 {m3:?} for {p2}");
        }

        // The fused fit of all three (the balance nearest the length read:
        // a spring can hold a rod stably at two lengths under one weight).
        let eq = sp.equilibrium_near(p2, a);
        prop_assume!(eq.is_ok_and(|e| (e.a_eq_m - a).abs() < 1e-9 * lbar));
        let o = |v: f64, sd: f64| Some(Observation { value: v, sigma: sd });
        let r = Readings { psi0_rad: o(x.psi0_rad, 1e-6), psie_rad: o(x.psie_rad, 1e-6), a_eq_m: o(a, 1e-7) };
        let f = sp.fused(&r).unwrap();
        prop_assert!(rel(f.p2_n, p2) <= 1e-8 + 1e3 * eps * kappa2.min(kappa1), "fused {f:?} for {p2}");
        prop_assert!(f.chi2 < 1e-6, "{f:?}");
    }
}

/// The case: the spring tilts the balance to psie = 65.17 deg
/// (below the horizontal), a stable equilibrium that length and angles
/// modes refused; both read 22.168410827047 N.
#[test]
fn a_right_tip_below_the_horizontal_is_read() {
    let s = Scale::new(60f64.to_radians(), 20.0, 2.88, 1.2, 0.1).unwrap();
    let sp = SpringScale::new(s, 60.013754324094876, 0.5534972565063226).unwrap();
    let a = 1.0386657429230826;
    let p2 = sp.length(a).unwrap();
    assert!(rel(p2, 22.168410827047) < 1e-11, "{p2}");
    let x = axial_state(&s, p2, a).unwrap();
    assert!((x.psie_rad.to_degrees() - 65.17).abs() < 0.01, "{x:?}");
    let m1 = sp.angles(x.psi0_rad, x.psie_rad, a).unwrap();
    assert!(rel(m1, 22.168410827047) < 1e-11, "{m1}");
}

/// A reading on an unstable balance (the spring softer than dF/da there)
/// is said to be one, not inverted without a word.
#[test]
fn a_reading_on_an_unstable_balance_is_refused() {
    let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
    let (p2, a) = (8.0, 0.3);
    let x = axial_state(&s, p2, a).unwrap();
    // A spring at half of dF/da, rested so that (P2, a) balances.
    let k = 0.5 * x.stiffness_n_per_m;
    let sp = SpringScale::new(s, k, a - x.force_n / k).unwrap();
    assert_eq!(sp.angles(x.psi0_rad, x.psie_rad, a), Err(Error::Unstable));
    assert!(matches!(sp.length(a), Err(Error::Unstable) | Ok(_)));
    if let Ok(p) = sp.length(a) {
        // Another weight rests stably at a; never the unstable 8 N.
        assert!(rel(p, p2) > 1e-6, "{p}");
    }
}

/// At alpha = 0 (the left arm hangs straight) the
/// fused fit with a spring found 20.0 N for a truth of 84.214 N with a
/// chi-square of 2.9e5 and said nothing; it now finds the weight, and the
/// start that misled it is restarted from.
#[test]
fn the_fused_fit_with_a_spring_finds_the_weight_at_alpha_zero() {
    let s = Scale::new(0.0, 20.0, 0.5, 0.6, 0.1).unwrap();
    let pmin = p2_min(&s).unwrap().unwrap();
    for (load, at) in [(1.5, 0.2), (4.2, 0.35), (6.0, 0.45)] {
        let (p2, a) = (load * pmin, at);
        let x = axial_state(&s, p2, a).unwrap();
        let k = x.stiffness_n_per_m.max(0.0) + 2.0 * (x.stiffness_n_per_m.abs() + 20.0 / 0.6);
        let k = k.max(1.1 * x.force_n.abs() / if x.force_n > 0.0 { a } else { 0.6 - a });
        let sp = SpringScale::new(s, k, a - x.force_n / k).unwrap();
        let o = |v: f64, sd: f64| {
            Some(Observation {
                value: v,
                sigma: sd,
            })
        };
        let r = Readings {
            psi0_rad: o(x.psi0_rad, 1e-4),
            psie_rad: o(x.psie_rad, 1e-4),
            a_eq_m: o(a, 1e-5),
        };
        let f = sp.fused(&r).unwrap();
        assert!(rel(f.p2_n, p2) < 1e-8 && f.chi2 < 1e-6, "{p2} N: {f:?}");
    }
}
