//! The measuring range: the minimum measurable weight (alpha < 90 deg), the
//! weight beyond which the sensitivity falls below a threshold, and the
//! weight above which a steelyard of the same P1 and lbar is more sensitive.

use crate::error::{Error, Problem, Quantity, Result, positive};
use crate::forward::{sensitivity, steelyard_sensitivity};
use crate::invert::solve_right_q;
use crate::params::Scale;
use crate::roots::brent;

/// Minimum measurable weight P2 (N): the weight at which the left arm has
/// zero length (a_eq = 0, psi0 = alpha). Below it no equilibrium fits on the
/// rod and it slides out. `None` at alpha = 90 deg, where every P2 > 0 has
/// an equilibrium. Always above `P1 cos alpha`.
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, range::p2_min};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// assert!((p2_min(&s)?.unwrap_or(f64::NAN) - 4.438_386_565_52).abs() < 1e-9);
/// # Ok(())
/// # }
/// ```
pub fn p2_min(s: &Scale) -> Result<Option<f64>> {
    if s.is_horizontal() {
        return Ok(None);
    }
    let t1 = s.p1_n() * s.cos_alpha;
    let (_, sin_q, _) = solve_right_q(s, s.lbar_m() * libm::sqrt(t1 / s.b_nm2()))?;
    crate::error::finite(t1 / sin_q).map(Some)
}

/// The lowest weight at which the forward model can be evaluated: just
/// above the minimum (or a tiny fraction of P1 at 90 deg).
fn lowest(s: &Scale) -> Result<f64> {
    Ok(match p2_min(s)? {
        Some(p) => p * (1.0 + 1e-9),
        None => s.p1_n() * 1e-6,
    })
}

/// Scans a geometric grid from the bottom of the range for the last
/// sign change of `f` (positive below, negative above), then refines it.
fn last_crossing<F: Fn(f64) -> Result<f64>>(s: &Scale, f: F) -> Result<Option<f64>> {
    let mut p = lowest(s)?;
    let mut fp = f(p)?;
    let mut last: Option<(f64, f64, f64, f64)> = None;
    for _ in 0..400 {
        let next = p * 1.2;
        let fnext = f(next)?;
        if fp >= 0.0 && fnext < 0.0 {
            last = Some((p, next, fp, fnext));
        }
        p = next;
        fp = fnext;
        // Past a hundred times the largest natural scale nothing turns back.
        if p > 1e4 * s.p1_n().max(lowest(s)?) {
            break;
        }
    }
    match last {
        None => Ok(None),
        Some((a, b, fa, fb)) => {
            let g = |x: f64| f(x).unwrap_or(f64::NAN);
            brent(g, a, b, fa, fb, 0.0).map(Some)
        }
    }
}

/// The largest weight P2 (N) at which the sensitivity S is still at least
/// `s_min` (m/N): the top of the useful range for a required resolution.
/// Error when S never reaches `s_min` on this scale.
pub fn p2_max_for_sensitivity(s: &Scale, s_min_m_per_n: f64) -> Result<f64> {
    let s_min = positive(s_min_m_per_n, Quantity::Sensitivity)?;
    let f = |p: f64| sensitivity(s, p).map(|v| v - s_min);
    last_crossing(s, f)?.ok_or(Error::invalid(Quantity::Sensitivity, Problem::OutOfRange))
}

/// The weight P2 (N) above which the steelyard of the same P1 and lbar is
/// more sensitive than this scale (`None` if the elastica scale stays more
/// sensitive over the whole range scanned, up to 10^4 P1).
pub fn steelyard_crossover(s: &Scale) -> Result<Option<f64>> {
    let f = |p: f64| Ok(sensitivity(s, p)? - steelyard_sensitivity(s, p)?);
    last_crossing(s, f)
}

/// One weight where the scale and the steelyard of the same P1 and lbar
/// are equally sensitive ([`steelyard_crossings`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The weight (N).
    pub p2_n: f64,
    /// Above it (up to the next crossing) the steelyard is the more
    /// sensitive; else the elastica scale is.
    pub steelyard_above: bool,
}

/// Every weight P2 (N) where the elastica scale's sensitivity crosses the
/// steelyard's, in increasing order, into `out` (the count is returned;
/// crossings beyond `out`'s length are left out): S can fall below the
/// steelyard's and rise above it again at larger weights. Scanned on the
/// grid of [`steelyard_crossover`] (a factor 1.2, from the bottom of the
/// range to 10^4 P1) and each refined by Brent's method.
pub fn steelyard_crossings(s: &Scale, out: &mut [Crossing]) -> Result<usize> {
    let f = |p: f64| Ok(sensitivity(s, p)? - steelyard_sensitivity(s, p)?);
    let g = |x: f64| f(x).unwrap_or(f64::NAN);
    let top = 1e4 * s.p1_n().max(lowest(s)?);
    let mut p = lowest(s)?;
    let mut fp = f(p)?;
    let mut n = 0;
    for _ in 0..400 {
        let next = p * 1.2;
        let fnext = f(next)?;
        if (fp >= 0.0) != (fnext >= 0.0) {
            let x = brent(g, p, next, fp, fnext, 0.0)?;
            if let Some(slot) = out.get_mut(n) {
                *slot = Crossing {
                    p2_n: x,
                    steelyard_above: fp >= 0.0,
                };
                n += 1;
            }
        }
        p = next;
        fp = fnext;
        if p > top {
            break;
        }
    }
    Ok(n)
}

#[cfg(test)]
mod crossing_tests {
    use super::*;

    /// On the reference rod S falls below the
    /// steelyard's and rises above it again; both crossings are reported
    /// (the rise at 32.7 N at alpha 0 and 75.5 N at 30 deg, the issue's
    /// independent figures), and at each the two sensitivities agree.
    #[test]
    fn every_crossing_with_the_steelyard_is_reported() {
        for (alpha, rise) in [(0.0f64, 32.7), (30.0, 75.5)] {
            let s = Scale::new(alpha.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
            let mut out = [Crossing {
                p2_n: 0.0,
                steelyard_above: false,
            }; 8];
            let n = steelyard_crossings(&s, &mut out).unwrap();
            let c = &out[..n];
            assert!(n >= 2, "{alpha}: {c:?}");
            assert!(
                c.windows(2)
                    .all(|w| w[0].p2_n < w[1].p2_n && w[0].steelyard_above != w[1].steelyard_above)
            );
            let up = c.iter().find(|x| !x.steelyard_above).unwrap();
            assert!((up.p2_n - rise).abs() < 0.05, "{alpha}: {c:?}");
            for x in c {
                let (e, y) = (
                    sensitivity(&s, x.p2_n).unwrap(),
                    steelyard_sensitivity(&s, x.p2_n).unwrap(),
                );
                assert!((e / y - 1.0).abs() < 1e-9, "{x:?}");
            }
            // The old single figure is the last crossing where the
            // steelyard becomes the more sensitive.
            let last_down = c.iter().rev().find(|x| x.steelyard_above).unwrap();
            assert_eq!(steelyard_crossover(&s).unwrap(), Some(last_down.p2_n));
        }
    }
}
