//! Mode 2: the weight from the sliding length a_eq alone (section 7.1,
//! steps i-iii).
//!
//! i) `a_eq sqrt(P1/B) = Lambda_L(psi0)` gives psi0 (one monotone root in
//!    `w = sqrt(alpha - psi0)`);
//! ii) the balance (213) gives `P2 = P1 cos psi0 / sin q`, `q = psie - pi/2`;
//! iii) the right arm (215)2 becomes, with that P2,
//!    `h(q) = Lambda_R(q) sqrt(sin q) - (lbar - a_eq) sqrt(P1 cos psi0 / B) = 0`,
//!    increasing from `h(0) < 0` to `+inf` at q = pi/2 (one root in
//!    `v = sqrt(q)`).

use super::{Estimate, Gradient};
use crate::error::{Error, Problem, Quantity, Result};
use crate::forward::{Left, Right, Side, derivatives, equilibrium_at, left_at, right_at};
use crate::params::Scale;
use crate::roots::brent;
use core::f64::consts::FRAC_PI_2;

/// Solves `Lambda_L = target` for the left arm (alpha > 0), in the
/// variable that keeps psi0 and delta exact (see [`left_at`]).
fn solve_left(s: &Scale, target: f64) -> Result<Left> {
    let alpha = s.alpha_rad();
    if target == 0.0 {
        return Ok(left_at(s, Side::Near, 0.0));
    }
    let half = 0.5 * alpha;
    let w_mid = libm::sqrt(half);
    let f_mid = left_at(s, Side::Near, w_mid).arm.length() - target;
    if f_mid >= 0.0 {
        let f = |w: f64| left_at(s, Side::Near, w).arm.length() - target;
        let w = brent(f, 0.0, w_mid, -target, f_mid, 1e-300)?;
        Ok(left_at(s, Side::Near, w))
    } else {
        // Lambda_L decreases in psi0.
        let f = |p: f64| target - left_at(s, Side::Far, p).arm.length();
        let p = brent(f, 0.0, half, f64::NEG_INFINITY, -f_mid, 1e-300)?;
        Ok(left_at(s, Side::Far, p))
    }
}

/// Solves `Lambda_R(q) sqrt(sin q) = target` for q = psie - pi/2 and
/// returns `(q, sin q, arm)`, split at q = pi/4 (see [`right_at`]).
pub(crate) fn solve_right_q(s: &Scale, target: f64) -> Result<(f64, f64, Right)> {
    let quarter = 0.25 * core::f64::consts::PI;
    let h_near = |v: f64| {
        let q = v * v;
        right_at(s, Side::Near, v).arm.length() * libm::sqrt(libm::sin(q)) - target
    };
    let v_mid = libm::sqrt(quarter);
    let h_mid = h_near(v_mid);
    if h_mid >= 0.0 {
        let v = brent(h_near, 0.0, v_mid, -target, h_mid, 1e-300)?;
        let q = v * v;
        Ok((q, libm::sin(q), right_at(s, Side::Near, v)))
    } else {
        // On the far side the unknown is eps = pi/2 - q; h decreases in eps.
        let h_far =
            |e: f64| target - right_at(s, Side::Far, e).arm.length() * libm::sqrt(libm::cos(e));
        let e = brent(h_far, 0.0, quarter, f64::NEG_INFINITY, -h_mid, 1e-300)?;
        Ok((FRAC_PI_2 - e, libm::cos(e), right_at(s, Side::Far, e)))
    }
}

/// Checks a sliding length: in [0, lbar); lbar itself is over range.
pub(crate) fn check_a_eq(s: &Scale, a_eq_m: f64) -> Result<f64> {
    if !a_eq_m.is_finite() {
        return Err(Error::invalid(Quantity::AEq, Problem::NotFinite));
    }
    if a_eq_m < 0.0 || a_eq_m > s.lbar_m() {
        return Err(Error::invalid(Quantity::AEq, Problem::OutOfRange));
    }
    if a_eq_m == s.lbar_m() {
        return Err(Error::OverRange);
    }
    Ok(a_eq_m)
}

/// Steps i-iii: returns P2 and the two arms (left: `None` at alpha = 0).
fn solve(s: &Scale, a: f64) -> Result<(f64, Option<Left>, Right)> {
    let p1 = s.p1_n();
    let b = s.b_nm2();
    let (left, t1) = if s.alpha_rad() == 0.0 {
        (None, p1)
    } else {
        let l = solve_left(s, a * libm::sqrt(p1 / b))?;
        let t1 = p1 * l.cos_psi0;
        (Some(l), t1)
    };
    let (q, sin_q, right) = solve_right_q(s, (s.lbar_m() - a) * libm::sqrt(t1 / b))?;
    let p2 = t1 / sin_q;
    if !p2.is_finite() || q == 0.0 {
        return Err(Error::OverRange);
    }
    Ok((p2, left, right))
}

/// The weight P2 (N) from the sliding length `a_eq_m` (m), fast path
/// without gradient. See [`length`].
///
/// ```
/// use elastica_core::{Scale, invert::length_p2};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
/// let p2 = length_p2(&s, 0.278_240_709_009_155).unwrap();
/// assert!((p2 - 8.0).abs() < 1e-10);
/// ```
pub fn length_p2(s: &Scale, a_eq_m: f64) -> Result<f64> {
    let a = check_a_eq(s, a_eq_m)?;
    solve(s, a).map(|(p2, _, _)| p2)
}

/// Mode 2: P2 (N) from the sliding length `a_eq_m` (m), with
/// `dP2/da_eq = 1/S` and condition number `a_eq / (P2 S)`.
///
/// Needs P1, B, alpha and lbar; rests on the axial balance (no friction).
/// a_eq = 0 is the minimum measurable weight; a_eq = lbar is
/// [`Error::OverRange`].
pub fn length(s: &Scale, a_eq_m: f64) -> Result<Estimate> {
    let a = check_a_eq(s, a_eq_m)?;
    let (p2, left, right) = solve(s, a)?;
    let e = equilibrium_at(s, p2, left, right)?;
    let sens = derivatives(s, &e).da_dp2;
    let g = if sens > 0.0 {
        1.0 / sens
    } else {
        f64::INFINITY
    };
    Ok(Estimate::new(
        p2,
        Gradient {
            a_eq: g,
            ..Gradient::default()
        },
        [0.0, 0.0, a],
    ))
}
