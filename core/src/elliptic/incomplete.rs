//! Incomplete elliptic integrals F(phi, k), E(phi, k) for every real phi, and
//! the complementary integral K(k) - F(m, k) without cancellation.
//!
//! Argument reduction: for `x >= 0` (the integrals are odd) write
//! `x = j pi/2 + t` with `|t| <= pi/4` (up to rounding), where sin t and
//! cos t are obtained by rotating libm's accurately reduced `sin x`, `cos x`
//! (no subtraction of a rounded multiple of pi). Then, for F:
//! * j even, t >= 0: `F = j K + F(t)`;
//! * j odd, t >= 0:  `F = j K + G(t)`, `G(t) = int_0^t du / sqrt(k'^2 + k^2 sin^2 u)`;
//! * j odd, t < 0:   `F = (j-1) K + F(pi/2 - |t|)`;
//! * j even, t < 0:  `F = (j-1) K + G(pi/2 - |t|)`.
//!
//! Every branch adds positive terms only, so the error stays at a few ulp
//! of the result. E is reduced the same way, with
//! `G_E(t) = int_0^t sqrt(k'^2 + k^2 sin^2 u) du`.

use super::complete::{e_from, k_from_kc};
use super::{EllipticError, check_modulus, rd, rf};
use core::f64::consts::FRAC_PI_2;

/// `x = j pi/2 + t`, with `(sin t, cos t)` rotated from `(sin x, cos x)`.
struct Quadrant {
    /// Number of quarter periods, a non-negative whole number.
    j: f64,
    /// Whether j is odd.
    odd: bool,
    /// sin t (its sign picks the branch).
    s: f64,
    /// cos t (positive).
    c: f64,
}

/// Reduces `x >= 0` given its exact sine and cosine.
fn quadrant(x: f64, sx: f64, cx: f64) -> Quadrant {
    let j = libm::round(x / FRAC_PI_2);
    let (s, c) = match libm::fmod(j, 4.0) as u8 {
        0 => (sx, cx),
        1 => (-cx, sx),
        2 => (-sx, -cx),
        _ => (cx, -sx),
    };
    Quadrant {
        j,
        odd: libm::fmod(j, 2.0) != 0.0,
        s,
        c: c.abs(),
    }
}

/// `F(t)` for |t| < pi/2 from sin t, cos t >= 0 (odd in s).
fn f_core(s: f64, c: f64, k: f64, kc2: f64) -> f64 {
    if s == 0.0 {
        return 0.0;
    }
    s * rf(c * c, kc2 + k * k * c * c, 1.0)
}

/// `G(t) = K - F(pi/2 - t)` for |t| < pi/2 (odd in s).
fn g_core(s: f64, c: f64, k: f64, kc2: f64) -> f64 {
    if s == 0.0 {
        return 0.0;
    }
    s * rf(kc2 * c * c, kc2 + k * k * s * s, kc2)
}

/// `E(t)` for |t| < pi/2 (odd in s). For k < 1/2 the classical
/// `s R_F(c^2, D^2, 1) - k^2 s^3 R_D(c^2, D^2, 1) / 3` (its subtraction loses
/// at most a factor 4/3 there, and it skips the rounding of k'^2); above,
/// DLMF 19.25.10 scaled by sin^2 t, three positive terms.
fn e_core(s: f64, c: f64, k: f64, kc2: f64) -> f64 {
    if kc2 == 0.0 || s == 0.0 {
        return s;
    }
    let a = s.abs();
    let d2 = kc2 + k * k * c * c;
    let k2 = k * k;
    let v = if k < 0.5 {
        a * rf(c * c, d2, 1.0) - k2 * a * a * a * rd(c * c, d2, 1.0) / 3.0
    } else {
        kc2 * a * rf(c * c, d2, 1.0)
            + k2 * kc2 * a * a * a * rd(c * c, 1.0, d2) / 3.0
            + k2 * a * c / libm::sqrt(d2)
    };
    if s < 0.0 { -v } else { v }
}

/// `G_E(t) = E(pi/2 + t) - E(k)` for |t| < pi/2 (odd in s): the
/// imaginary-modulus form, two positive Carlson terms.
fn ge_core(s: f64, c: f64, k: f64, kc2: f64) -> f64 {
    if s == 0.0 {
        return 0.0;
    }
    let a = s.abs();
    let v = if kc2 == 0.0 {
        // 1 - cos t without cancellation.
        a * a / (1.0 + c)
    } else {
        let (x, y, z) = (kc2 * c * c, kc2 + k * k * a * a, kc2);
        kc2 * a * rf(x, y, z) + kc2 * k * k * a * a * a * rd(x, y, z) / 3.0
    };
    if s < 0.0 { -v } else { v }
}

/// `j * v()`, with no evaluation (and `0 * inf` taken as 0) when there are
/// no whole quarter periods.
fn periods(j: f64, v: impl FnOnce() -> f64) -> f64 {
    if j == 0.0 { 0.0 } else { j * v() }
}

/// An integrand's reduced pieces, as functions of (sin t, cos t, k, k'^2).
type Piece = fn(f64, f64, f64, f64) -> f64;

/// The reduction of the module docs for an odd integral of a pi-periodic
/// integrand: `x = j pi/2 + t` (`x >= 0` with its exact sine and cosine),
/// `quarter` the integral over a quarter period, `inner` the integral from
/// 0 and `outer` the one from the odd multiple of pi/2; `m` is `(k, k'^2)`.
fn assemble(
    x: (f64, f64, f64),
    quarter: impl FnOnce() -> f64,
    inner: Piece,
    outer: Piece,
    m: (f64, f64),
) -> f64 {
    let (k, kc2) = m;
    let q = quadrant(x.0, x.1, x.2);
    match (q.odd, q.s >= 0.0) {
        (false, true) => periods(q.j, quarter) + inner(q.s, q.c, k, kc2),
        (true, true) => periods(q.j, quarter) + outer(q.s, q.c, k, kc2),
        // Just below a multiple of pi/2 step back one quarter period and
        // add the complementary piece, so that only positive terms meet
        // (j K - G(|t|) would cancel where G has its singularity).
        (true, false) => periods(q.j - 1.0, quarter) + inner(q.c, -q.s, k, kc2),
        (false, false) => periods(q.j - 1.0, quarter) + outer(q.c, -q.s, k, kc2),
    }
}

/// Incomplete elliptic integral of the first kind,
/// `F(phi, k) = int_0^phi dt / sqrt(1 - k^2 sin^2 t)`, for every real `phi`.
///
/// For `|phi| < pi/2` and `|k| = 1` the value is finite
/// (`atanh(sin phi)`); from `pi/2` on at `|k| = 1` it is infinite and
/// returned as `+-inf`.
///
/// ```
/// # fn main() -> Result<(), elastica_core::elliptic::EllipticError> {
/// use elastica_core::elliptic::ellip_f;
/// let f = ellip_f(1.0, 0.8)?;
/// assert!((f - 1.114_267_714_667_189_8).abs() < 1e-15);
/// # Ok(())
/// # }
/// ```
pub fn ellip_f(phi: f64, k: f64) -> Result<f64, EllipticError> {
    if !phi.is_finite() {
        return Err(EllipticError::NotFinite);
    }
    let (k, kc2) = check_modulus(k)?;
    let x = phi.abs();
    if kc2 == 0.0 {
        // k = 1: finite below pi/2 only (F = atanh(sin phi)).
        let v = if x < FRAC_PI_2 {
            let (sx, cx) = libm::sincos(x);
            f_core(sx, cx, k, kc2)
        } else {
            f64::INFINITY
        };
        return Ok(if phi < 0.0 { -v } else { v });
    }
    let (sx, cx) = libm::sincos(x);
    let kk = || k_from_kc(libm::sqrt(kc2));
    let v = assemble((x, sx, cx), kk, f_core, g_core, (k, kc2));
    Ok(if phi < 0.0 { -v } else { v })
}

/// Incomplete elliptic integral of the second kind,
/// `E(phi, k) = int_0^phi sqrt(1 - k^2 sin^2 t) dt`, for every real `phi`.
///
/// Near multiples of pi/2 it uses DLMF 19.25.10 scaled by `sin^2`:
/// `E = k'^2 s R_F(c^2, D^2, 1) + k^2 k'^2 s^3 R_D(c^2, 1, D^2) / 3 + k^2 s c / D`
/// with `D^2 = k'^2 + k^2 c^2` (three positive terms), and beyond odd
/// multiples the complementary form in the module docs.
///
/// ```
/// # fn main() -> Result<(), elastica_core::elliptic::EllipticError> {
/// use elastica_core::elliptic::ellip_e_inc;
/// let e = ellip_e_inc(1.0, 0.8)?;
/// assert!((e - 0.904_988_327_674_137_0).abs() < 1e-15);
/// # Ok(())
/// # }
/// ```
pub fn ellip_e_inc(phi: f64, k: f64) -> Result<f64, EllipticError> {
    if !phi.is_finite() {
        return Err(EllipticError::NotFinite);
    }
    let (k, kc2) = check_modulus(k)?;
    let x = phi.abs();
    let (sx, cx) = libm::sincos(x);
    let ee = || if kc2 == 0.0 { 1.0 } else { e_from(k, kc2) };
    let v = assemble((x, sx, cx), ee, e_core, ge_core, (k, kc2));
    Ok(if phi < 0.0 { -v } else { v })
}

/// `K(k) - F(m, k) = int_m^{pi/2} dt / sqrt(1 - k^2 sin^2 t)` as one
/// integral, for every real `m`.
///
/// This is the arm-length integral of the scale (eq. 215). With
/// `tau = pi/2 - m` it equals `G(tau) = int_0^tau du / sqrt(k'^2 + k^2 sin^2 u)`,
/// evaluated as `sin tau R_F(k'^2 cos^2 tau, k'^2 + k^2 sin^2 tau, k'^2)`,
/// where `sin tau = cos m` and `cos tau = sin m` come from libm on `m`.
/// It keeps full relative accuracy as `k -> 1` and `m -> pi/2`, where the
/// difference of the two library values loses every digit. Larger `|tau|`
/// is reduced like [`ellip_f`] (G(pi/2 + t) = K + F(t)).
///
/// ```
/// # fn main() -> Result<(), elastica_core::elliptic::EllipticError> {
/// use elastica_core::elliptic::k_minus_f;
/// // k = 1 - 1e-12, m = pi/2 - 1e-9: the naive difference is noise here.
/// let v = k_minus_f(core::f64::consts::FRAC_PI_2 - 1e-9, 1.0 - 1e-12)?;
/// assert!((v / 7.071_146_454_033_19e-4 - 1.0).abs() < 1e-12);
/// # Ok(())
/// # }
/// ```
pub fn k_minus_f(m: f64, k: f64) -> Result<f64, EllipticError> {
    if !m.is_finite() {
        return Err(EllipticError::NotFinite);
    }
    let (k, kc2) = check_modulus(k)?;
    if kc2 == 0.0 {
        // k = 1: K is infinite, F(m) finite for |m| < pi/2.
        return Ok(if m <= FRAC_PI_2 {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        });
    }
    let tau = FRAC_PI_2 - m;
    // sin tau = cos m, cos tau = sin m; reduce |tau| (G is odd).
    let (ct, st) = libm::sincos(m);
    let (x, sx) = if tau < 0.0 { (-tau, -st) } else { (tau, st) };
    let kk = || k_from_kc(libm::sqrt(kc2));
    // G has the roles of F's pieces swapped: G(pi/2 + t) = K + F(t).
    let v = assemble((x, sx, ct), kk, g_core, f_core, (k, kc2));
    Ok(if tau < 0.0 { -v } else { v })
}
