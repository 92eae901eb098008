//! Elliptic integrals and Jacobi elliptic functions in double precision.
//!
//! # Convention: the MODULUS k
//! Every function here takes the modulus `k`, as the lecture notes do:
//! `K(k) = int_0^{pi/2} dphi / sqrt(1 - k^2 sin^2 phi)`. scipy, mpmath and
//! the `ellip` crate take the parameter `m = k^2` instead; convert
//! explicitly at that boundary. The amplitude `phi` and the argument `u` are
//! in radians (u is dimensionless, phi an angle).
//!
//! # Domain
//! `|k| <= 1` (the integrals are even in k); every real `phi` by the
//! periodic extension `F(phi + n pi, k) = F(phi, k) + 2 n K(k)` (likewise for
//! E). At `|k| = 1` the complete integral K is `+inf`, which is returned as
//! a value. Non-finite arguments and `|k| > 1` give a typed [`EllipticError`].
//!
//! # Method
//! Carlson's duplication algorithm for R_F and R_D (Carlson 1995) with every
//! Legendre form written as a sum of positive Carlson terms, so that no
//! subtraction cancels: `1 - k^2 sin^2 phi` is formed as `k'^2 + k^2 cos^2 phi`
//! with `k'^2 = (1-k)(1+k)`; `E(phi, k)` uses DLMF 19.25.10 (three positive
//! terms); `K(k) - F(m, k)` is the single integral from `m` to `pi/2`
//! ([`k_minus_f`]). K is computed by the arithmetic-geometric mean. Jacobi
//! functions come from the descending Landen (AGM) recurrence, polished by
//! one Newton step on `F(am(u), k) = u`. Measured accuracy against mpmath is
//! tabulated in BENCHMARKS.md and asserted by `core/tests/elliptic_reference.rs`.

mod carlson;
mod complete;
mod incomplete;
mod jacobi;

pub(crate) use carlson::{rd, rf};
pub use complete::{ellip_e, ellip_k};
pub use incomplete::{ellip_e_inc, ellip_f, k_minus_f};
pub use jacobi::{Jacobi, am, cn, dn, jacobi, sn};

/// Why an elliptic function could not return a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EllipticError {
    /// An argument was NaN or infinite.
    NotFinite,
    /// The modulus was outside `[-1, 1]`.
    ModulusOutOfRange,
}

impl core::fmt::Display for EllipticError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EllipticError::NotFinite => f.write_str("argument is NaN or infinite"),
            EllipticError::ModulusOutOfRange => f.write_str("modulus k is outside [-1, 1]"),
        }
    }
}

/// Checks `k` and returns `(|k|, k'^2)` with `k'^2 = (1-|k|)(1+|k|)` formed
/// without cancellation.
pub(crate) fn check_modulus(k: f64) -> Result<(f64, f64), EllipticError> {
    if !k.is_finite() {
        return Err(EllipticError::NotFinite);
    }
    let k = k.abs();
    if k > 1.0 {
        return Err(EllipticError::ModulusOutOfRange);
    }
    Ok((k, (1.0 - k) * (1.0 + k)))
}
