//! The axial (sliding) force on the rod away from equilibrium, with each arm
//! in quasi-static equilibrium for its current length: the force law of the
//! sliding dynamics, and its slope, which decides stability.
//!
//! With the left arm of length `a` under P1 and the right arm of length
//! `lbar - a` under P2, each solved as a free-tip elastica, the net force
//! on the rod along the sleeve, positive toward a longer left arm, is
//!
//! `F(a) = (P1 + P2) cos alpha + (M1^2 - M2^2) / (2B) = P1 cos psi0(a) + P2 cos psie(a)`
//!
//! (eq. 212 away from its root), and `F = -dPi/da` for the total potential
//! energy Pi (bending plus the loads' height), which the tests check against
//! an independent integration. Its slope
//!
//! `dF/da = -P1 sin psi0 dpsi0/da - P2 sin psie dpsie/da`
//!
//! is positive everywhere (a longer left arm bends more and is ejected
//! harder, a shorter right arm less): **the frictionless equilibrium is a
//! maximum of Pi, unstable in sliding**. A rod at rest there is held only by
//! sleeve friction, within the band `|F(a)| <= F_static`.

use crate::arms::{Right, Side, right_at};
use crate::error::{Error, Quantity, Result, positive};
use crate::forward::Equilibrium;
use crate::invert::solve_left_arm;
use crate::params::Scale;
use crate::roots::brent;
use core::f64::consts::{FRAC_PI_2, PI};

/// The rod at a sliding length that need not be an equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialState {
    /// Net axial force on the rod, positive toward a longer left arm (N).
    pub force_n: f64,
    /// dF/da (N/m); positive means the position is unstable in sliding.
    pub stiffness_n_per_m: f64,
    /// Left-tip angle of the quasi-static left arm (rad).
    pub psi0_rad: f64,
    /// Right-tip angle of the quasi-static right arm (rad).
    pub psie_rad: f64,
    /// d psi0 / d a (rad/m).
    pub dpsi0_da: f64,
    /// d psie / d a at fixed P2 (rad/m).
    pub dpsie_da: f64,
    /// d psie / d P2 at fixed a (rad/N).
    pub dpsie_dp2: f64,
    /// d F / d P2 at fixed a (N/N).
    pub dforce_dp2: f64,
}

/// Solves the right arm for its tip from its normalised length
/// `Lambda_R(psie) = target`, psie in `[alpha, pi)`, split at
/// `(alpha + pi)/2`: near side in `w = sqrt((psie - alpha)/2)`, far side in
/// `eps = pi - psie`.
fn right_from_length(s: &Scale, target: f64) -> Result<Right> {
    let alpha = s.alpha_rad();
    let span = PI - alpha; // psie - alpha ranges over [0, span)
    let near = |w: f64| {
        let d = 2.0 * w * w; // psie - alpha
        let psie = alpha + d;
        let (se, ce) = libm::sincos(0.5 * (PI - psie));
        crate::arms::right_from_parts(s, psie - FRAC_PI_2, se, ce, d)
    };
    if target == 0.0 {
        return Ok(near(0.0));
    }
    let w_mid = libm::sqrt(0.25 * span);
    let f_mid = near(w_mid).arm.length() - target;
    if f_mid >= 0.0 {
        let w = brent(
            |w| near(w).arm.length() - target,
            0.0,
            w_mid,
            -target,
            f_mid,
            1e-300,
        )?;
        Ok(near(w))
    } else {
        let far = |e: f64| right_at(s, Side::Far, e);
        let f = |e: f64| target - far(e).arm.length();
        let e = brent(f, 0.0, 0.5 * span, f64::NEG_INFINITY, -f_mid, 1e-300)?;
        Ok(far(e))
    }
}

/// The axial force and its slope at sliding length `a_m` (m) under the
/// weight `p2_n` (N). `a_m` must lie in `[0, lbar]`; at the ends one arm has
/// zero length (an end stop of the rod).
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, equilibrium, axial_state};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let e = equilibrium(&s, 8.0)?;
/// let at = axial_state(&s, 8.0, e.a_eq_m)?;
/// assert!(at.force_n.abs() < 1e-12);           // balanced ...
/// assert!(at.stiffness_n_per_m > 0.0);          // ... but unstable
/// # Ok(())
/// # }
/// ```
pub fn axial_state(s: &Scale, p2_n: f64, a_m: f64) -> Result<AxialState> {
    let p2 = positive(p2_n, Quantity::P2)?;
    let a = crate::error::within(a_m, 0.0, s.lbar_m(), Quantity::AEq)?;
    let (p1, b) = (s.p1_n(), s.b_nm2());
    let (c1, c2) = (libm::sqrt(b / p1), libm::sqrt(b / p2));
    // Left arm: psi0 and its slope dpsi0/da = 1 / (c1 dLambda_L/dpsi0).
    let (psi0, cos0, dpsi0_da) = if s.alpha_rad() == 0.0 {
        (0.0, 1.0, 0.0)
    } else {
        let l = solve_left_arm(s, a / c1)?;
        let d = l.arm.dlength_dtip();
        let slope = if d.is_finite() { 1.0 / (c1 * d) } else { 0.0 };
        (l.psi0, l.cos_psi0, slope)
    };
    let left_term = -p1 * libm::sin(psi0) * dpsi0_da;
    let r = right_from_length(s, (s.lbar_m() - a) / c2)?;
    let psie = FRAC_PI_2 + r.q;
    let dlr = -r.arm.dlength_dtip(); // dLambda_R/dpsie > 0
    let sin_psie = 2.0 * r.se * r.ce;
    // The right arm (lbar - a) = c2 Lambda_R(psie): dpsie/da = -1/(c2 L'),
    // and at fixed length dpsie/dP2 = Lambda_R / (2 P2 L').
    let (dpsie_da, dpsie_dp2) = if dlr.is_finite() && dlr > 0.0 {
        (-1.0 / (c2 * dlr), r.arm.length() / (2.0 * p2 * dlr))
    } else {
        (0.0, 0.0)
    };
    let right_term = -p2 * sin_psie * dpsie_da;
    let cos_psie = -libm::sin(r.q);
    let force = p1 * cos0 + p2 * cos_psie;
    let k = left_term + right_term;
    let dforce_dp2 = cos_psie - p2 * sin_psie * dpsie_dp2;
    if !(force.is_finite() && k.is_finite() && dforce_dp2.is_finite()) {
        return Err(Error::NoConvergence);
    }
    Ok(AxialState {
        force_n: force,
        stiffness_n_per_m: k,
        psi0_rad: psi0,
        psie_rad: psie,
        dpsi0_da,
        dpsie_da,
        dpsie_dp2,
        dforce_dp2,
    })
}

/// dF/da at an equilibrium (N/m): the negative curvature of the potential
/// energy along the sliding coordinate. Positive: the frictionless
/// equilibrium is unstable, and a perturbation grows like
/// `exp(t sqrt(k / m))` for a sliding mass m.
///
/// Computed from the equilibrium's own arms (the differences delta =
/// alpha - psi0 and q = psie - pi/2 it carries exactly), not re-solved
/// from a_eq: where one arm is far shorter than the rod (a_eq within 1e-6
/// of lbar, say), its length `lbar - a_eq` keeps only the digits a_eq's
/// double leaves it, while its tip angle from the balance keeps them all.
pub fn sliding_stiffness(s: &Scale, e: &Equilibrium) -> Result<f64> {
    let (p1, p2, b) = (s.p1_n(), positive(e.p2_n, Quantity::P2)?, s.b_nm2());
    let (c1, c2) = (libm::sqrt(b / p1), libm::sqrt(b / p2));
    let left = if s.alpha_rad() == 0.0 {
        0.0
    } else {
        let d = crate::arms::left_arm(s, e.psi0_rad, e.delta)
            .arm
            .dlength_dtip();
        // dpsi0/da = 1 / (c1 dLambda_L/dpsi0).
        if d.is_finite() {
            -p1 * libm::sin(e.psi0_rad) / (c1 * d)
        } else {
            0.0
        }
    };
    let r = crate::arms::right_from_half_eps(s, e.q, e.se, e.ce);
    let dlr = -r.arm.dlength_dtip();
    // dpsie/da = -1 / (c2 dLambda_R/dpsie); sin psie = 2 se ce.
    let right = if dlr.is_finite() && dlr > 0.0 {
        p2 * 2.0 * e.se * e.ce / (c2 * dlr)
    } else {
        0.0
    };
    crate::error::finite(left + right).map_err(|_| Error::NoConvergence)
}
