//! Design numbers of a scale, for the person who builds one: at a weight
//! P2, how stiffly the rod is pushed away from its balance when it slides
//! (dF/da), how wide the band is in which the sleeve's friction holds it,
//! the smallest centring spring that would make the balance stable, and
//! the sensitivity the rod then has.
//!
//! With the net axial force F(a, P2) on the rod (positive toward a longer
//! left arm, [`crate::axial_state`]) and a centring spring of stiffness k
//! pulling the rod back toward its rest length `a_r` with `-k (a - a_r)`:
//! * without the spring the balance F = 0 is unstable (dF/da > 0,
//!   PHYSICS.md, "Stability in sliding"); a sleeve holding up to `F_s`
//!   keeps the rod anywhere with |F| <= F_s, a band about
//!   `2 F_s / (dF/da)` wide around the balance;
//! * with the spring the rod rests where `F - k (a - a_r) = 0`, stable when
//!   `k > dF/da`; its sensitivity is then
//!   `da/dP2 = (dF/dP2) / (k - dF/da)` (negative: a heavier weight moves
//!   the rod toward a shorter left arm, where the free rod's unstable
//!   balance moves the other way), largest in size just above `dF/da`.

use crate::axial::axial_state;
use crate::error::{Error, Problem, Quantity, Result, finite, positive};
use crate::forward::{equilibrium, sensitivity};
use crate::params::Scale;

/// The design numbers at one weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignPoint {
    /// The weight P2 (N).
    pub p2_n: f64,
    /// The balance length a_eq, where F = 0 without a spring (m).
    pub a_eq_m: f64,
    /// The sliding stiffness dF/da there (N/m): positive, the balance is
    /// unstable without a spring.
    pub stiffness_n_per_m: f64,
    /// dF/dP2 at fixed a (N/N): negative.
    pub dforce_dp2: f64,
    /// The band of lengths in which a sleeve holding `friction_n` keeps
    /// the rod at rest, where |F(a)| <= F_s (m): from its shorter end...
    pub band_from_m: f64,
    /// ... to its longer end (m), within the travel [0, lbar].
    pub band_to_m: f64,
    /// Its width (m); about `2 F_s / (dF/da)` while that is small.
    pub resting_band_m: f64,
    /// The smallest centring-spring stiffness that makes this balance
    /// stable: dF/da (N/m); a spring must be stiffer.
    pub spring_min_n_per_m: f64,
    /// The sensitivity of the free rod's balance, da_eq/dP2 (m/N): what
    /// the sliding length tells of the weight.
    pub sensitivity_m_per_n: f64,
    /// With the spring asked for: the sensitivity of the rod's rest length
    /// `(dF/dP2) / (k - dF/da)` (m/N), `None` without a spring or with one
    /// too soft to make the balance stable.
    pub spring_sensitivity_m_per_n: Option<f64>,
}

/// The design numbers at weight `p2_n` (N) for a sleeve that holds up to
/// `friction_n` (N, >= 0) and an optional centring spring of stiffness
/// `spring_n_per_m` (N/m, > 0). Errors as [`equilibrium`]'s (a weight below
/// the minimum has no balance) and for a negative friction or a spring
/// that is not positive.
pub fn design_point(
    s: &Scale,
    p2_n: f64,
    friction_n: f64,
    spring_n_per_m: Option<f64>,
) -> Result<DesignPoint> {
    let friction_n = finite(friction_n)?;
    if friction_n < 0.0 {
        return Err(Error::invalid(Quantity::Friction, Problem::OutOfRange));
    }
    let k = match spring_n_per_m {
        Some(k) => Some(positive(k, Quantity::Spring)?),
        None => None,
    };
    let e = equilibrium(s, p2_n)?;
    let x = axial_state(s, p2_n, e.a_eq_m)?;
    let kf = crate::axial::sliding_stiffness(s, &e)?;
    let (from, to) = resting_band(s, p2_n, e.a_eq_m, friction_n)?;
    let spring = k.and_then(|k| (k > kf).then(|| x.dforce_dp2 / (k - kf)));
    Ok(DesignPoint {
        p2_n,
        a_eq_m: e.a_eq_m,
        stiffness_n_per_m: kf,
        dforce_dp2: x.dforce_dp2,
        band_from_m: from,
        band_to_m: to,
        resting_band_m: to - from,
        spring_min_n_per_m: kf,
        sensitivity_m_per_n: sensitivity(s, p2_n)?,
        spring_sensitivity_m_per_n: spring,
    })
}

/// The sliding stiffness dF/da (N/m) at the balance of weight `p2_n` (N).
pub fn sliding_stiffness(s: &Scale, p2_n: f64) -> Result<f64> {
    crate::axial::sliding_stiffness(s, &equilibrium(s, p2_n)?)
}

/// The largest sliding stiffness over a range of weights: the smallest
/// centring spring that makes the balance stable at every weight of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringOverRange {
    /// The largest dF/da over the range (N/m): a spring must be stiffer.
    pub spring_min_n_per_m: f64,
    /// The weight where dF/da is largest (N).
    pub at_p2_n: f64,
}

/// Weights scanned by [`spring_min_over_range`] before it refines.
pub const SPRING_SCAN: usize = 10_000;

/// The largest dF/da for P2 from `lo_n` to `hi_n` (N, `0 < lo < hi`):
/// dF/da is not monotone in P2 (it can peak inside the range), so the
/// range is scanned at [`SPRING_SCAN`] weights spaced geometrically and
/// the best one refined by golden-section search on its two neighbours,
/// to 1e-12 of P2 there (the maximum's value to far better than 1e-9,
/// since dF/da is flat at its peak). Errors as [`equilibrium`]'s for a
/// weight of the range that has no balance, and for a range that is not
/// one.
pub fn spring_min_over_range(s: &Scale, lo_n: f64, hi_n: f64) -> Result<SpringOverRange> {
    let (lo, hi) = (finite(lo_n)?, finite(hi_n)?);
    if !(lo > 0.0 && hi > lo) {
        return Err(Error::invalid(Quantity::P2, Problem::OutOfRange));
    }
    let ratio = hi / lo;
    let at = |i: usize| {
        if i + 1 >= SPRING_SCAN {
            hi
        } else {
            lo * libm::pow(ratio, i as f64 / (SPRING_SCAN - 1) as f64)
        }
    };
    let (mut best_i, mut best) = (0, f64::NEG_INFINITY);
    for i in 0..SPRING_SCAN {
        let k = sliding_stiffness(s, at(i))?;
        if k > best {
            (best_i, best) = (i, k);
        }
    }
    // Golden section on [p(i-1), p(i+1)], in ln P2.
    let k_at = |x: f64| sliding_stiffness(s, libm::exp(x)).unwrap_or(f64::NEG_INFINITY);
    let (x, neg_k) = crate::roots::golden_min(
        |x| -k_at(x),
        libm::log(at(best_i.saturating_sub(1))),
        libm::log(at((best_i + 1).min(SPRING_SCAN - 1))),
        1e-12,
    );
    let (mut out_p, mut out_k) = (at(best_i), best);
    if -neg_k > out_k {
        (out_p, out_k) = (libm::exp(x), -neg_k);
    }
    Ok(SpringOverRange {
        spring_min_n_per_m: out_k,
        at_p2_n: out_p,
    })
}

/// The lengths around the balance `a_eq` where |F(a)| <= `friction_n`:
/// F grows with a (PHYSICS.md), so each end is the root of F = -F_s below
/// the balance and F = +F_s above it, or the end of the travel when F never
/// gets there.
fn resting_band(s: &Scale, p2_n: f64, a_eq_m: f64, friction_n: f64) -> Result<(f64, f64)> {
    let lbar = s.lbar_m();
    // The arms are solved for lengths strictly inside the travel.
    let (lo, hi) = (lbar * 1e-9, lbar * (1.0 - 1e-9));
    let force = |a: f64| axial_state(s, p2_n, a).map_or(f64::NAN, |x| x.force_n);
    let end = |target: f64, from: f64, to: f64, stop: f64| -> Result<f64> {
        let (f_from, f_to) = (force(from) - target, force(to) - target);
        if !(f_to.is_finite() && f_from.is_finite()) || f_from * f_to > 0.0 {
            // F does not reach the target within the travel: the band
            // runs to the end stop itself.
            return Ok(stop);
        }
        crate::roots::brent(|a| force(a) - target, from, to, f_from, f_to, 1e-15)
    };
    if friction_n == 0.0 {
        return Ok((a_eq_m, a_eq_m));
    }
    let from = end(-friction_n, a_eq_m, lo, 0.0)?;
    let to = end(friction_n, a_eq_m, hi, lbar)?;
    Ok((from.min(a_eq_m), to.max(a_eq_m)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::range::p2_min;

    /// Where the sleeve's friction holds the rod
    /// anywhere up to an end of the travel, the band reaches that end
    /// exactly (it used to stop 1e-9 lbar short); with no friction it is
    /// the balance alone.
    #[test]
    fn a_band_that_reaches_an_end_stops_there() {
        let s = scale(30.0);
        let pmin = p2_min(&s).unwrap().unwrap();
        // Just above the minimum the balance is near a = 0: 2 N holds the
        // rod all the way to the weight's stop.
        let d = design_point(&s, pmin * 1.02, 2.0, None).unwrap();
        assert_eq!(d.band_from_m, 0.0, "{d:?}");
        // A huge friction holds it anywhere on the travel.
        let d = design_point(&s, pmin * 2.0, 1e3, None).unwrap();
        assert_eq!((d.band_from_m, d.band_to_m), (0.0, 0.5), "{d:?}");
        let d = design_point(&s, pmin * 2.0, 0.0, None).unwrap();
        assert_eq!(d.resting_band_m, 0.0);
        assert_eq!(d.band_from_m, d.a_eq_m);
    }

    /// On a rod where dF/da peaks inside the range,
    /// the headline is that peak (35.617 N/m at P2 = 1.087 N, from an
    /// independent mpmath computation), not the largest of a coarse table
    /// (35.523 N/m at 21 points, 33.009 at 4); and it is at least dF/da at
    /// every weight of a dense check grid.
    #[test]
    fn the_smallest_spring_is_the_peak_over_the_range() {
        let s = Scale::new(75f64.to_radians(), 2.0, 0.0018, 0.3, 0.1).unwrap();
        let pmin = p2_min(&s).unwrap().unwrap();
        let r = spring_min_over_range(&s, pmin * (1.0 + 1e-9), 4.0 * pmin).unwrap();
        assert!((r.spring_min_n_per_m - 35.617).abs() < 5e-4, "{r:?}");
        assert!((r.at_p2_n - 1.087).abs() < 5e-4, "{r:?}");
        for i in 0..=997 {
            let p = pmin * (1.0 + 1e-9) * libm::pow(4.0 / (1.0 + 1e-9), i as f64 / 997.0);
            let k = sliding_stiffness(&s, p).unwrap();
            assert!(
                k <= r.spring_min_n_per_m * (1.0 + 1e-12),
                "{p}: {k} > {r:?}"
            );
        }
        // A peak: dF/da falls on both sides.
        let k = |p: f64| sliding_stiffness(&s, p).unwrap();
        assert!(k(r.at_p2_n * 0.99) < r.spring_min_n_per_m);
        assert!(k(r.at_p2_n * 1.01) < r.spring_min_n_per_m);
    }

    fn scale(alpha_deg: f64) -> Scale {
        Scale::new(alpha_deg.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap()
    }

    /// PHYSICS.md's table of dF/da (N/m) for P1 5 N, B 0.1 N m^2, lbar
    /// 0.5 m, from an independent ODE-shooting computation (to its two or
    /// three digits).
    #[test]
    fn stiffness_matches_the_independent_table() {
        let rows = [
            (0.0, [3.4f64, 19.2, 119.0, 512.0]),
            (30.0, [4.2, 11.9, 75.0, 319.0]),
            (60.0, [5.2, 14.1, 19.0, 102.0]),
        ];
        for (alpha, want) in rows {
            let s = scale(alpha);
            let pmin = p2_min(&s).unwrap().unwrap();
            for (f, w) in [1.02, 1.2, 2.0, 4.0].iter().zip(want) {
                let d = design_point(&s, f * pmin, 2.0, None).unwrap();
                let tol = 0.051 * w.abs().max(1.0);
                assert!(
                    (d.stiffness_n_per_m - w).abs() <= tol,
                    "alpha {alpha}, {f} Pmin: {} vs {w}",
                    d.stiffness_n_per_m
                );
            }
        }
        // 90 deg at P2 = 0.5, 1, 2, 4 P1.
        let s = Scale::new(core::f64::consts::FRAC_PI_2, 5.0, 0.1, 0.5, 0.1).unwrap();
        for (f, w) in [(0.5, 28.6), (1.0, 20.8), (2.0, 71.0), (4.0, 184.0)] {
            let d = design_point(&s, f * 5.0, 2.0, None).unwrap();
            assert!(
                (d.stiffness_n_per_m - w).abs() <= 0.051 * w,
                "90 deg, {f} P1: {}",
                d.stiffness_n_per_m
            );
        }
        // And at 30 deg, 8 N: +56 N/m.
        let d = design_point(&scale(30.0), 8.0, 2.0, None).unwrap();
        assert!((d.stiffness_n_per_m - 56.0).abs() < 1.0, "{d:?}");
    }

    /// dF/da against a central difference of the axial force itself.
    #[test]
    fn stiffness_is_the_slope_of_the_axial_force() {
        let s = scale(30.0);
        for p2 in [4.6, 6.0, 8.0, 12.0] {
            let d = design_point(&s, p2, 2.0, None).unwrap();
            let h = 1e-6;
            let f = |a: f64| axial_state(&s, p2, a).unwrap().force_n;
            let fd = (f(d.a_eq_m + h) - f(d.a_eq_m - h)) / (2.0 * h);
            assert!(
                (fd - d.stiffness_n_per_m).abs() <= 1e-5 * d.stiffness_n_per_m,
                "{p2} N: {fd} vs {}",
                d.stiffness_n_per_m
            );
            // The force vanishes at the balance.
            assert!(f(d.a_eq_m).abs() < 1e-9, "{}", f(d.a_eq_m));
            // The band: F = -F_s and +F_s at its ends (or the travel's end),
            // about 2 F_s / (dF/da) wide where that is small.
            for (a, want) in [(d.band_from_m, -2.0), (d.band_to_m, 2.0)] {
                let at_end = a <= 1e-6 || a >= 0.5 - 1e-6;
                assert!(
                    at_end || (f(a) - want).abs() < 1e-6,
                    "{p2} N: F({a}) = {}",
                    f(a)
                );
            }
            let linear = 4.0 / d.stiffness_n_per_m;
            if linear < 0.02 {
                assert!((d.resting_band_m / linear - 1.0).abs() < 0.1, "{d:?}");
            }
        }
    }

    /// The spring's sensitivity against the rest length found directly:
    /// the root of F(a, P2) - k (a - a_r) at two weights.
    #[test]
    fn the_spring_sensitivity_is_the_rest_lengths_slope() {
        let s = scale(30.0);
        let p2 = 8.0;
        let d0 = design_point(&s, p2, 2.0, None).unwrap();
        let k = 2.0 * d0.stiffness_n_per_m;
        let d = design_point(&s, p2, 2.0, Some(k)).unwrap();
        let a_r = d0.a_eq_m; // the spring at rest at the free balance
        let rest = |p: f64| {
            let g = |a: f64| axial_state(&s, p, a).unwrap().force_n - k * (a - a_r);
            let (mut lo, mut hi) = (a_r - 0.05, a_r + 0.05);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                // g decreases through the root (stable: dg/da < 0).
                if g(m) > 0.0 { lo = m } else { hi = m }
            }
            0.5 * (lo + hi)
        };
        let h = 1e-4;
        let fd = (rest(p2 + h) - rest(p2 - h)) / (2.0 * h);
        let got = d.spring_sensitivity_m_per_n.unwrap();
        assert!(got < 0.0, "{got}");
        assert!((fd - got).abs() <= 1e-4 * got.abs(), "{fd} vs {got}");
        // Too soft a spring leaves the balance unstable: no sensitivity.
        let soft = design_point(&s, p2, 2.0, Some(0.5 * d0.stiffness_n_per_m)).unwrap();
        assert_eq!(soft.spring_sensitivity_m_per_n, None);
        assert!(design_point(&s, p2, -1.0, None).is_err());
        assert!(design_point(&s, p2, 1.0, Some(0.0)).is_err());
        assert!(
            design_point(&s, 1.0, 1.0, None).is_err(),
            "below the minimum"
        );
    }
}
