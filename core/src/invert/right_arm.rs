//! Mode 3: the weight from the right arm alone, `(lbar - a_eq) sqrt(P2/B) =
//! Lambda_R(psie)` (215)2. Independent of P1 and of the axial balance, so
//! sleeve friction does not bias it.

use super::length::check_a_eq;
use super::{Estimate, Gradient};
use crate::error::{Error, Quantity, Result, within};
use crate::forward::right_from_psie;
use crate::params::Scale;
use core::f64::consts::{FRAC_PI_2, PI};

/// `P2 = B [Lambda_R(psie) / (lbar - a_eq)]^2` (N) from `a_eq_m` (m) and
/// `psie_rad` in `[max(pi/2, alpha), pi)` (rad).
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, invert::right_arm};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let e = right_arm(&s, 0.278_240_709_009_155, 128.204_200_731_32f64.to_radians())?;
/// assert!((e.value - 8.0).abs() < 1e-9);
/// # Ok(())
/// # }
/// ```
pub fn right_arm(s: &Scale, a_eq_m: f64, psie_rad: f64) -> Result<Estimate> {
    let a = check_a_eq(s, a_eq_m)?;
    let psie = within(psie_rad, FRAC_PI_2.max(s.alpha_rad()), PI, Quantity::Psie)?;
    if psie == PI {
        return Err(Error::OverRange);
    }
    let arm = right_from_psie(s, psie).arm;
    let lr = arm.length();
    let r = s.lbar_m() - a;
    let p2 = s.b_nm2() * (lr / r) * (lr / r);
    if !p2.is_finite() {
        return Err(Error::OverRange);
    }
    let dlr = -arm.dlength_dtip();
    let g_psie = if lr > 0.0 { 2.0 * p2 * dlr / lr } else { 0.0 };
    let gradient = Gradient {
        psi0: 0.0,
        psie: g_psie,
        a_eq: 2.0 * p2 / r,
    };
    Ok(Estimate::new(p2, gradient, [0.0, psie, a]))
}
