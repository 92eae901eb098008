//! The friction-aware fit against states held off equilibrium by friction.

use elastica_core::invert::{Observation, Readings, fused_with_friction};
use elastica_core::{Scale, axial_state, equilibrium};
use proptest::prelude::*;

fn obs(v: f64, sd: f64) -> Option<Observation> {
    Some(Observation {
        value: v,
        sigma: sd,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    /// Noise-free readings of a rod held anywhere in the middle of its
    /// travel: the fit returns the true weight and the held force.
    #[test]
    fn recovers_weight_and_held_force(alpha in 0.05f64..=std::f64::consts::FRAC_PI_2, lg in -1.5f64..0.5,
                                      f in 1.05f64..4.0, off in -0.3f64..0.3, with_psi0 in any::<bool>()) {
        let s = Scale::new(alpha, 5.0, 10f64.powf(lg) * 1.25, 0.5, 0.1).unwrap();
        let p2 = elastica_core::range::p2_min(&s).unwrap().map_or(5.0 * f, |p| p * f);
        let e = equilibrium(&s, p2).unwrap();
        let a = (e.a_eq_m * (1.0 + off)).clamp(0.02, 0.48);
        let x = axial_state(&s, p2, a).unwrap();
        let r = Readings { psi0_rad: if with_psi0 { obs(x.psi0_rad, 1e-3) } else { None }, psie_rad: obs(x.psie_rad, 1e-3), a_eq_m: obs(a, 1e-4) };
        let fit = fused_with_friction(&s, &r).unwrap();
        prop_assert!(((fit.p2_n - p2) / p2).abs() < 1e-9, "P2 {} vs {p2}", fit.p2_n);
        prop_assert!((fit.friction_n - x.force_n).abs() < 1e-8 * (5.0 + p2), "F {} vs {}", fit.friction_n, x.force_n);
        prop_assert!(fit.chi2 < 1e-12);
        prop_assert_eq!(fit.dof, with_psi0 as u8);
    }
}

/// The reported sigma is the spread of the estimate under the stated noise.
#[test]
fn sigma_matches_the_scatter_of_noisy_readings() {
    let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
    let (p2, a) = (8.0, 0.27);
    let x = axial_state(&s, p2, a).unwrap();
    let (sp, sa) = (5e-4, 5e-5);
    // A small deterministic generator (Box-Muller over an LCG) keeps the test reproducible.
    let mut state = 12345u64;
    let mut uni = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut gauss = || (-2.0 * uni().ln()).sqrt() * (2.0 * std::f64::consts::PI * uni()).cos();
    let n = 600;
    let (mut ps, mut fs, mut sig, mut fsig, mut chi) = (vec![], vec![], 0.0, 0.0, 0.0);
    for _ in 0..n {
        let r = Readings {
            psi0_rad: obs(x.psi0_rad + sp * gauss(), sp),
            psie_rad: obs(x.psie_rad + sp * gauss(), sp),
            a_eq_m: obs(a + sa * gauss(), sa),
        };
        let fit = fused_with_friction(&s, &r).unwrap();
        ps.push(fit.p2_n);
        fs.push(fit.friction_n);
        sig += fit.sigma_n / n as f64;
        fsig += fit.friction_sigma_n / n as f64;
        chi += fit.chi2 / n as f64;
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        ((v.iter().map(|x| (x - m).powi(2)).sum::<f64>()) / (v.len() - 1) as f64).sqrt()
    };
    let mean_p = ps.iter().sum::<f64>() / n as f64;
    assert!(
        (sd(&ps) / sig - 1.0).abs() < 0.12,
        "scatter {} vs sigma {sig}",
        sd(&ps)
    );
    assert!(
        (sd(&fs) / fsig - 1.0).abs() < 0.12,
        "friction scatter {} vs sigma {fsig}",
        sd(&fs)
    );
    assert!(
        (mean_p - p2).abs() < 4.0 * sig / (n as f64).sqrt(),
        "bias {}",
        mean_p - p2
    );
    assert!(
        (chi - 1.0).abs() < 0.2,
        "mean chi2 {chi} for 1 degree of freedom"
    );
}

#[test]
fn needs_the_right_arm_readings() {
    let s = Scale::new(0.5, 5.0, 0.1, 0.5, 0.1).unwrap();
    let r = Readings {
        psi0_rad: obs(0.3, 1e-3),
        psie_rad: obs(2.0, 1e-3),
        a_eq_m: None,
    };
    assert_eq!(
        fused_with_friction(&s, &r),
        Err(elastica_core::Error::NoReadings)
    );
}
