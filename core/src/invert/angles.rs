//! Mode 1: the weight from the two tip angles by the axial balance (213).

use super::{Estimate, Gradient};
use crate::error::{Error, Quantity, Result, positive, within};
use core::f64::consts::{FRAC_PI_2, PI};

/// `P2 = -P1 cos psi0 / cos psie` (eq. 213), no B, alpha or lbar needed.
///
/// Inputs: P1 (N), psi0 in [0, pi/2] and psie in [pi/2, pi] (rad).
/// [`Error::OverRange`] when the right tip is horizontal (cos psie >= 0),
/// [`Error::BelowRange`] when the left tip is (psi0 = pi/2: no weight).
/// Valid only without sleeve friction (which breaks the balance).
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::invert::angles;
/// let e = angles(2.0, 0.0, (-2.0f64 / 3.0).acos())?;
/// assert!((e.value - 3.0).abs() < 1e-14);
/// # Ok(())
/// # }
/// ```
pub fn angles(p1_n: f64, psi0_rad: f64, psie_rad: f64) -> Result<Estimate> {
    let p1 = positive(p1_n, Quantity::P1)?;
    let psi0 = within(psi0_rad, 0.0, FRAC_PI_2, Quantity::Psi0)?;
    let psie = within(psie_rad, FRAC_PI_2, PI, Quantity::Psie)?;
    let ce = libm::cos(psie);
    if ce >= 0.0 {
        return Err(Error::OverRange);
    }
    // A horizontal left tip (psi0 = 90 deg, as a double) has no
    // horizontal pull: P2 would be the rounding of cos(pi/2), 6e-17 P1,
    // with a condition number of 1e16, a zero that is no weight.
    if psi0 >= FRAC_PI_2 {
        return Err(Error::BelowRange);
    }
    let c0 = libm::cos(psi0);
    let p2 = p1 * c0 / -ce;
    if !p2.is_finite() {
        return Err(Error::OverRange);
    }
    // dP2/dpsi0 = P1 sin psi0 / cos psie;
    // dP2/dpsie = -P1 cos psi0 sin psie / cos^2 psie = P2 sin psie / cos psie.
    let gradient = Gradient {
        psi0: p1 * libm::sin(psi0) / ce,
        psie: p2 * libm::sin(psie) / ce,
        a_eq: 0.0,
    };
    Ok(Estimate::new(p2, gradient, [psi0, psie, 0.0]))
}
