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
