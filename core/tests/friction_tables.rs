//! The table-driven friction fit against core's exact fit, over the whole
//! domain of the round-trip tests, with noisy readings of rods held off
//! equilibrium by friction.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_core::invert::{
    Bounded, FrictionInverter, Observation, Readings, Start, fused_with_friction,
};
use elastica_core::range::p2_min;
use elastica_core::{Error, Scale, axial_state, equilibrium};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn obs(v: f64, sd: f64) -> Option<Observation> {
    Some(Observation {
        value: v,
        sigma: sd,
    })
}

fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(FRAC_PI_2), 6 => 0.0..FRAC_PI_2, 1 => 0.0..1e-3]
}

/// A scale, a weight, a held length, and readings with noise.
#[derive(Debug, Clone)]
struct Case {
    s: Scale,
    p2: f64,
    r: Readings,
}

prop_compose! {
    fn case()(a in alpha(), p1 in 0.1f64..100.0, lg in -3.0f64..1.0, lbar in 0.05f64..2.0, lx in -4.0f64..3.0,
              off in -0.2f64..0.2, n in prop::array::uniform3(-3.0f64..3.0), with_psi0 in any::<bool>(),
              sd in prop::array::uniform3(-4.5f64..-2.5))
        -> Option<Case> {
        let b = 10f64.powf(lg) * p1 * lbar * lbar;
        let s = Scale::new(a, p1, b, lbar, 0.1).unwrap();
        let p2 = match p2_min(&s).unwrap() {
            Some(pm) => pm * (1.0 + 10f64.powf(lx)),
            None => p1 * 10f64.powf(lx / 3.0 * 2.0 - 1.0).clamp(1e-3, 1e3),
        };
        let e = equilibrium(&s, p2).ok()?;
        let at = (e.a_eq_m * (1.0 + off)).clamp(0.01 * lbar, 0.99 * lbar);
        let x = axial_state(&s, p2, at).ok()?;
        let sd = sd.map(|v| 10f64.powf(v));
        let r = Readings {
            psi0_rad: with_psi0.then(|| obs(x.psi0_rad + n[0] * sd[0], sd[0])).flatten(),
            psie_rad: obs(x.psie_rad + n[1] * sd[1], sd[1]),
            a_eq_m: obs(at + n[2] * sd[2] * lbar, sd[2] * lbar),
        };
        Some(Case { s, p2, r })
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]
    /// Same weight as the exact fit to 1e-9 relative, the same held force,
    /// chi-square to 1e-5, the sigmas to 1e-5 relative.
    #[test]
    fn matches_the_exact_fit(c in case()) {
        let Some(c) = c else { return Ok(()) };
        let fast = FrictionInverter::new(&c.s);
        let exact = fused_with_friction(&c.s, &c.r);
        let got = fast.fit(&c.r);
        // The tables cover every psie from pi/2 to within 1e-9 of pi.
        let psie = c.r.psie_rad.map_or(0.0, |o| o.value);
        if exact.is_ok() && psie >= FRAC_PI_2.max(c.s.alpha_rad()) && psie < std::f64::consts::PI - 1e-9 {
            prop_assert!(matches!(fast.from_tables(&c.r), Ok(Some(_))), "not covered: {:?}", c.r);
        }
        match (exact, got) {
            (Ok(x), Ok(f)) => {
                // The exact fit resolves P2 no better than eps times its
                // condition number (1e8 with psie within 1e-8 of pi).
                let tol = 1e-9 + 8.0 * f64::EPSILON * x.condition;
                prop_assert!(rel(f.p2_n, x.p2_n) < tol, "P2 {} vs {} (true {})", f.p2_n, x.p2_n, c.p2);
                // Sigmas use single-precision slopes: 1e-5 relative (they go out as f32).
                prop_assert!(rel(f.sigma_n, x.sigma_n) < 1e-5, "sigma {} vs {}", f.sigma_n, x.sigma_n);
                let scale = c.s.p1_n() + x.p2_n;
                // The held force agrees far inside its own uncertainty.
                prop_assert!((f.friction_n - x.friction_n).abs() < 1e-8 * scale + 1e-6 * x.friction_sigma_n, "F {} vs {}", f.friction_n, x.friction_n);
                prop_assert!((f.chi2 - x.chi2).abs() < 1e-5 * (1.0 + x.chi2), "chi2 {} vs {}", f.chi2, x.chi2);
                prop_assert!(rel(f.friction_sigma_n, x.friction_sigma_n) < 1e-5 || (f.friction_sigma_n - x.friction_sigma_n).abs() < 1e-9 * scale);
                prop_assert_eq!(f.dof, x.dof);
                // The slopes carry each reading's sigma to P2's, in both fits,
                // and agree between them.
                let sd = |o: Option<Observation>| o.map_or(0.0, |o| o.sigma);
                let (se, sa, s0) = (sd(c.r.psie_rad), sd(c.r.a_eq_m), sd(c.r.psi0_rad));
                prop_assert!(rel(x.slopes.sigma_n(se, sa, s0), x.sigma_n) < 1e-5, "{:?} {} {}", x.slopes, x.sigma_n, x.slopes.sigma_n(se, sa, s0));
                prop_assert!(rel(f.slopes.sigma_n(se, sa, s0), f.sigma_n) < 1e-5, "{:?} {} {}", f.slopes, f.sigma_n, f.slopes.sigma_n(se, sa, s0));
                for (a, b, sdv) in [
                    (f.slopes.psie_n_per_rad, x.slopes.psie_n_per_rad, se),
                    (f.slopes.a_eq_n_per_m, x.slopes.a_eq_n_per_m, sa),
                    (f.slopes.psi0_n_per_rad, x.slopes.psi0_n_per_rad, s0),
                ] {
                    prop_assert!((a - b).abs() * sdv < 1e-5 * x.sigma_n + 1e-12 * x.p2_n, "slopes {:?} vs {:?}", f.slopes, x.slopes);
                }
                // Started from a nearby length (the previous sample's fit),
                // the same minimum.
                let near = fast.fit_near(&c.r, Some(x.a_eq_m + 0.3 * c.r.a_eq_m.map_or(0.0, |o| o.sigma))).unwrap();
                prop_assert!(rel(near.p2_n, x.p2_n) < tol, "warm start P2 {} vs {}", near.p2_n, x.p2_n);
                // Bounded to two to four table evaluations a call and
                // resumed where it stopped (as the instrument's tick
                // does), the same minimum.
                let budget = 2 + (c.p2.to_bits() % 3) as u16;
                let (mut start, mut calls) = (Start::Cold, 0);
                let bounded = loop {
                    calls += 1;
                    match fast.fit_bounded(&c.r, start, budget).unwrap() {
                        Some(Bounded::Fit(f)) => break Some(f),
                        Some(Bounded::Unfinished(p)) if calls < 400 => start = Start::Resume(p),
                        _ => break None,
                    }
                };
                match (bounded, fast.from_tables(&c.r).unwrap()) {
                    (Some(b), _) => prop_assert!(rel(b.p2_n, x.p2_n) < tol, "bounded ({budget}, {calls} calls) P2 {} vs {}", b.p2_n, x.p2_n),
                    (None, Some(_)) => prop_assert!(false, "bounded to {budget} never finished"),
                    (None, None) => {}
                }
            }
            (Err(a), Err(b)) => prop_assert_eq!(a, b),
            (x, f) => prop_assert!(false, "exact {x:?} fast {f:?}"),
        }
    }
}

/// Any f64, weighted toward the awkward ones.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(f64::MIN_POSITIVE / 4.0),
        1 => Just(std::f64::consts::PI),
        1 => Just(FRAC_PI_2),
        4 => -2.0f64..4.0,
        2 => (-300.0f64..300.0).prop_map(|e| 10f64.powf(e)),
    ]
}

fn inverters() -> &'static [FrictionInverter] {
    static ALL: std::sync::OnceLock<Vec<FrictionInverter>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        [(0.0, 0.1), (0.5, 0.1), (FRAC_PI_2, 0.1), (0.5, 1.25e-4)]
            .iter()
            .map(|&(a, b)| FrictionInverter::new(&Scale::new(a, 5.0, b, 0.5, 0.1).unwrap()))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// Arbitrary readings: no panic, the exact fit's verdict, never a NaN.
    #[test]
    fn any_readings_give_the_exact_verdict(r0 in wild(), r1 in wild(), r2 in wild(), sg in wild(), some in any::<[bool; 3]>()) {
        let o = |on: bool, v: f64| on.then_some(Observation { value: v, sigma: sg });
        let r = Readings { psi0_rad: o(some[0], r0), psie_rad: o(some[1], r1), a_eq_m: o(some[2], r2) };
        for inv in inverters() {
            match (inv.fit(&r), fused_with_friction(inv.scale(), &r)) {
                (Ok(f), Ok(x)) => {
                    prop_assert!(f.p2_n.is_finite() && f.sigma_n.is_finite() && f.friction_n.is_finite(), "{f:?}");
                    // Absurd readings (sigma of radians, a at an end stop) can
                    // stop the exact two-parameter Gauss-Newton at the end of
                    // the travel; the one-dimensional fit then finds a lower
                    // chi-square, which is the better answer.
                    // (or run out of iterations short of the minimum).
                    let better = f.chi2 < x.chi2 * (1.0 - 1e-9) || (x.iterations >= 50 && f.chi2 <= x.chi2 * (1.0 + 1e-12));
                    prop_assert!(better || rel(f.p2_n, x.p2_n) < 1e-9 + 8.0 * f64::EPSILON * x.condition, "{f:?} {x:?}");
                }
                (Err(a), Err(b)) => prop_assert_eq!(a, b),
                // Where the exact iteration gives up (a at 1e-217 m, say),
                // the one-dimensional fit may still converge: finite values.
                (Ok(f), Err(Error::NoConvergence)) => {
                    prop_assert!(f.p2_n.is_finite() && f.p2_n > 0.0 && f.sigma_n.is_finite(), "{f:?}");
                }
                (f, x) => prop_assert!(false, "fast {f:?} exact {x:?}"),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Arbitrary valid scales: the tables build, or are left out and the
    /// fit is the exact one; plausible scales always have them.
    #[test]
    fn every_valid_scale_builds(a in 0.0..=FRAC_PI_2, p1 in wild(), b in wild(), lbar in wild(), lg in -3.0f64..1.0) {
        if let Ok(s) = Scale::new(a, p1, b, lbar, 0.1) {
            let inv = FrictionInverter::new(&s);
            let r = Readings { psi0_rad: None, psie_rad: obs(2.5, 1e-3), a_eq_m: obs(0.5 * s.lbar_m(), 1e-4 * s.lbar_m()) };
            // The table path itself (`fit` would fall back to the exact
            // fit where the tables do not reach, and agree by construction).
            if let (Ok(Some(f)), Ok(x)) = (inv.from_tables(&r), fused_with_friction(&s, &r)) {
                prop_assert!(rel(f.p2_n, x.p2_n) < 1e-9 + 8.0 * f64::EPSILON * x.condition, "{f:?} {x:?}");
            }
        }
        let s = Scale::new(a, 5.0, 10f64.powf(lg) * 5.0 * 0.25, 0.5, 0.1).unwrap();
        let inv = FrictionInverter::new(&s);
        prop_assert!(inv.has_tables());
        // A plausible scale answers a reading in the middle of its range
        // from the tables, not by falling back (where the tables reach:
        // psie from pi/2 to within 1e-9 of pi; a flexible rod's tip comes
        // closer to pi than that).
        let e = equilibrium(&s, p2_min(&s).unwrap().map_or(5.0, |p| 1.5 * p)).unwrap();
        let r = Readings { psi0_rad: obs(e.psi0_rad, 1e-3), psie_rad: obs(e.psie_rad, 1e-3), a_eq_m: obs(e.a_eq_m, 1e-4) };
        if e.psie_rad < std::f64::consts::PI - 1e-9 {
            prop_assert!(matches!(inv.from_tables(&r), Ok(Some(_))), "{r:?}");
        }
    }
}

/// The zero storage value has no tables and answers every reading without
/// a panic or a NaN weight (it is only ever filled before use).
#[test]
fn empty_storage_has_no_tables_and_never_panics() {
    let empty = FrictionInverter::EMPTY;
    assert!(!empty.has_tables());
    let r = Readings {
        psi0_rad: obs(0.3, 1e-3),
        psie_rad: obs(2.2, 1e-3),
        a_eq_m: obs(0.2, 1e-4),
    };
    assert_eq!(empty.from_tables(&r), Ok(None));
    // Its zero scale refuses every fit.
    assert!(empty.fit(&r).is_err());
    let mut filled = FrictionInverter::EMPTY;
    let s = Scale::new(0.5, 5.0, 0.1, 0.5, 0.1).unwrap();
    filled.rebuild(&s);
    assert!(filled.has_tables());
    assert_eq!(filled, FrictionInverter::new(&s));
}

/// The case a run of the unchanged main found (psi0
/// absent, psie 2.872 rad, a_eq 4.7e-271 m, sigma 3.9e-78), where the
/// tables answered and the exact fit said Indeterminate. Without psi0 the
/// fit is mode 3, the right arm's length equation, which does not rest on
/// the axial balance, so a rod against its end stop is weighed by it (the
/// pipeline flags the stop besides); the exact fit's refusal was its 2x2
/// determinant overflowing with weights of 1e155. Both now give mode 3's
/// weight.
#[test]
fn a_reading_with_tiny_sigmas_gets_the_same_answer_from_both() {
    let (psie, a) = (2.872360401471167, 4.6848013450591417e-271);
    let sigma = 3.9056578114893365e-78;
    let r = Readings {
        psi0_rad: None,
        psie_rad: Some(Observation { value: psie, sigma }),
        a_eq_m: Some(Observation { value: a, sigma }),
    };
    for inv in inverters() {
        let (f, x) = (
            inv.fit(&r).unwrap(),
            fused_with_friction(inv.scale(), &r).unwrap(),
        );
        let mode3 = elastica_core::invert::right_arm(inv.scale(), a, psie).unwrap();
        assert!(rel(f.p2_n, mode3.value) < 1e-12, "{f:?} {mode3:?}");
        assert!(rel(x.p2_n, mode3.value) < 1e-12, "{x:?} {mode3:?}");
        assert!(rel(f.sigma_n, x.sigma_n) < 1e-6, "{f:?} {x:?}");
    }
}

/// The slopes are the fit's own: P2 refitted on a reading moved by a
/// hundredth of its sigma moves by the slope times that, to 1 %.
#[test]
fn slopes_are_the_fits_derivatives() {
    let s = Scale::new(0.5, 5.0, 0.1, 0.5, 0.1).unwrap();
    let x = axial_state(&s, 8.0, 0.27).unwrap();
    let r = Readings {
        psi0_rad: obs(x.psi0_rad + 2e-4, 3e-4),
        psie_rad: obs(x.psie_rad - 1e-4, 2e-4),
        a_eq_m: obs(0.27 + 5e-5, 1e-4),
    };
    let fast = FrictionInverter::new(&s);
    for fit in [
        |s: &Scale, r: &Readings| fused_with_friction(s, r),
        |s: &Scale, r: &Readings| FrictionInverter::new(s).fit(r),
    ] {
        let f = fit(&s, &r).unwrap();
        let moved = |which: usize| {
            let mut q = r;
            let o = [&mut q.psie_rad, &mut q.a_eq_m, &mut q.psi0_rad][which]
                .as_mut()
                .unwrap();
            let h = 0.01 * o.sigma;
            o.value += h;
            (fit(&s, &q).unwrap().p2_n - f.p2_n) / h
        };
        let sl = f.slopes;
        for (i, want) in [sl.psie_n_per_rad, sl.a_eq_n_per_m, sl.psi0_n_per_rad]
            .into_iter()
            .enumerate()
        {
            let got = moved(i);
            assert!(
                want != 0.0 && rel(got, want) < 1e-2,
                "reading {i}: {got} vs {want}"
            );
        }
    }
    let _ = fast;
}
