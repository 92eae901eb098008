//! Complete elliptic integrals K(k) and E(k) (modulus convention).

use super::{EllipticError, check_modulus, rd};
use core::f64::consts::FRAC_PI_2;

/// Complete elliptic integral of the first kind,
/// `K(k) = int_0^{pi/2} dphi / sqrt(1 - k^2 sin^2 phi)`.
///
/// `K(+-1) = +inf`. Computed as `pi / (2 AGM(1, k'))` with
/// `k' = sqrt((1-k)(1+k))`, which stays accurate as `k -> 1`.
///
/// ```
/// # fn main() -> Result<(), elastica_core::elliptic::EllipticError> {
/// let k = elastica_core::elliptic::ellip_k(0.5)?;
/// assert!((k - 1.685_750_354_812_596).abs() < 1e-15);
/// # Ok(())
/// # }
/// ```
pub fn ellip_k(k: f64) -> Result<f64, EllipticError> {
    let (_, kc2) = check_modulus(k)?;
    Ok(k_from_kc(libm::sqrt(kc2)))
}

/// K from the complementary modulus `kc = k'` by the AGM.
pub(crate) fn k_from_kc(kc: f64) -> f64 {
    if kc == 0.0 {
        return f64::INFINITY;
    }
    let (mut a, mut b) = (1.0_f64, kc);
    // Quadratic convergence: at most ~12 steps even for kc near 1e-300.
    for _ in 0..40 {
        if a - b <= 4.0 * f64::EPSILON * a {
            break;
        }
        let an = 0.5 * (a + b);
        b = libm::sqrt(a * b);
        a = an;
    }
    FRAC_PI_2 / (0.5 * (a + b))
}

/// Complete elliptic integral of the second kind,
/// `E(k) = int_0^{pi/2} sqrt(1 - k^2 sin^2 phi) dphi`.
///
/// `E(+-1) = 1`. Computed as `k'^2 [R_F(0, k'^2, 1) + k^2/3 R_D(0, 1, k'^2)]`
/// (DLMF 19.25.10 at phi = pi/2), a sum of positive terms.
///
/// ```
/// # fn main() -> Result<(), elastica_core::elliptic::EllipticError> {
/// let e = elastica_core::elliptic::ellip_e(0.5)?;
/// assert!((e - 1.467_462_209_339_427).abs() < 1e-15);
/// # Ok(())
/// # }
/// ```
pub fn ellip_e(k: f64) -> Result<f64, EllipticError> {
    let (k, kc2) = check_modulus(k)?;
    if kc2 == 0.0 {
        return Ok(1.0);
    }
    Ok(e_from(k, kc2))
}

/// E(k) for a checked modulus with `k'^2 > 0`. `R_F(0, k'^2, 1)` is K,
/// taken from the AGM (about 1 ulp, better than the duplication).
pub(crate) fn e_from(k: f64, kc2: f64) -> f64 {
    let kc = libm::sqrt(kc2);
    let kk = k_from_kc(kc);
    if k < 0.5 {
        // Small k: the classical form has no cancellation here and one
        // fewer division.
        kk - k * k / 3.0 * rd(0.0, kc2, 1.0)
    } else if k < 0.9 {
        kc2 * (kk + k * k / 3.0 * rd(0.0, 1.0, kc2))
    } else {
        // Near k = 1 the R_D above needs many duplication steps. Legendre's
        // relation E K' + E' K - K K' = pi/2 gives E = (pi/2 + K (K' - E')) / K'
        // with K' = K(k'), and K' - E' = k'^2 R_D(0, k^2, 1) / 3 (arguments
        // near (0, 1, 1): few steps): positive terms only.
        let kp = k_from_kc(k);
        let kp_minus_ep = kc2 / 3.0 * rd(0.0, k * k, 1.0);
        (FRAC_PI_2 + kk * kp_minus_ep) / kp
    }
}
