//! Carlson's symmetric elliptic integrals R_F and R_D by the duplication
//! theorem (B. C. Carlson, "Numerical computation of real or complex elliptic
//! integrals", Numer. Algorithms 10 (1995) 13-26, algorithms 1 and 4).
//!
//! Both take non-negative arguments; every Legendre-form integral of this
//! crate is written as a sum of positive Carlson terms so that no
//! cancellation occurs. The functions here are internal building blocks:
//! they assume finite, non-negative arguments and are checked by the
//! public functions that call them.

/// Upper bound on duplication steps: each step divides the spread of the
/// arguments by four, so 60 steps shrink any finite ratio below f64 range.
const MAX_STEPS: usize = 60;

/// `(3 eps)^(-1/8)`: stopping factor for R_F with the seventh-order series
/// (Carlson 1995 eq. 2.2 with the terms to degree 7, as Boost.Math does).
/// Fewer duplication steps than the fifth-order rule means less rounding
/// accumulated in the loop.
const RF_Q: f64 = 78.895_969_078_640_8;

/// `(eps / 4)^(-1/8)`: stopping factor for R_D with the seventh-order series.
const RD_Q: f64 = 107.634_741_152_475_46;

/// Carlson's R_F(x, y, z) = 1/2 int_0^inf dt / sqrt((t+x)(t+y)(t+z)).
///
/// Returns +inf when two or more arguments are zero (the integral
/// diverges). Arguments must be finite and non-negative.
pub(crate) fn rf(x: f64, y: f64, z: f64) -> f64 {
    let zeros = (x == 0.0) as u8 + (y == 0.0) as u8 + (z == 0.0) as u8;
    if zeros >= 2 {
        return f64::INFINITY;
    }
    // Scale into a comfortable exponent range (R_F is homogeneous of
    // degree -1/2), so that sums and products below neither overflow nor
    // underflow.
    let big = x.max(y).max(z);
    let (x, y, z, scale) = rescale(x, y, z, big);
    let a0 = (x + y + z) / 3.0;
    let q = RF_Q * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let (mut xn, mut yn, mut zn, mut an) = (x, y, z, a0);
    let mut pow4 = 1.0;
    for _ in 0..MAX_STEPS {
        if q * pow4 < an.abs() {
            break;
        }
        let (sx, sy, sz) = (libm::sqrt(xn), libm::sqrt(yn), libm::sqrt(zn));
        let lam = sx * (sy + sz) + sy * sz;
        xn = 0.25 * (xn + lam);
        yn = 0.25 * (yn + lam);
        zn = 0.25 * (zn + lam);
        an = 0.25 * (an + lam);
        pow4 *= 0.25;
    }
    let xx = (a0 - x) * pow4 / an;
    let yy = (a0 - y) * pow4 / an;
    let zz = -(xx + yy);
    let e2 = xx * yy - zz * zz;
    let e3 = xx * yy * zz;
    let series = 1.0
        + e3 * (1.0 / 14.0 + 3.0 * e3 / 104.0)
        + e2 * (-1.0 / 10.0 + e2 / 24.0 - 3.0 * e3 / 44.0 - 5.0 * e2 * e2 / 208.0 + e2 * e3 / 16.0);
    series / libm::sqrt(an) * libm::sqrt(scale)
}

/// Carlson's R_D(x, y, z) = 3/2 int_0^inf dt / (sqrt((t+x)(t+y)) (t+z)^{3/2}).
///
/// Symmetric in x and y only. Returns +inf when z = 0 or x = y = 0.
/// Arguments must be finite and non-negative.
pub(crate) fn rd(x: f64, y: f64, z: f64) -> f64 {
    if z == 0.0 || (x == 0.0 && y == 0.0) {
        return f64::INFINITY;
    }
    let big = x.max(y).max(z);
    let (x, y, z, scale) = rescale(x, y, z, big);
    let a0 = (x + y + 3.0 * z) / 5.0;
    let q = RD_Q * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let (mut xn, mut yn, mut zn, mut an) = (x, y, z, a0);
    let mut pow4 = 1.0;
    let mut sum = 0.0;
    for _ in 0..MAX_STEPS {
        if q * pow4 < an.abs() {
            break;
        }
        let (sx, sy, sz) = (libm::sqrt(xn), libm::sqrt(yn), libm::sqrt(zn));
        let lam = sx * (sy + sz) + sy * sz;
        sum += pow4 / (sz * (zn + lam));
        xn = 0.25 * (xn + lam);
        yn = 0.25 * (yn + lam);
        zn = 0.25 * (zn + lam);
        an = 0.25 * (an + lam);
        pow4 *= 0.25;
    }
    let xx = (a0 - x) * pow4 / an;
    let yy = (a0 - y) * pow4 / an;
    let zz = -(xx + yy) / 3.0;
    let xy = xx * yy;
    let z2 = zz * zz;
    let e2 = xy - 6.0 * z2;
    let e3 = (3.0 * xy - 8.0 * z2) * zz;
    let e4 = 3.0 * (xy - z2) * z2;
    let e5 = xy * z2 * zz;
    let series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0
        - e2 * e2 * e2 / 16.0
        + 3.0 * e3 * e3 / 40.0
        + 3.0 * e2 * e4 / 20.0
        + 45.0 * e2 * e2 * e3 / 272.0
        - 9.0 * (e3 * e4 + e2 * e5) / 68.0;
    let s32 = scale * libm::sqrt(scale);
    (pow4 * series / (an * libm::sqrt(an)) + 3.0 * sum) * s32
}

/// Brings the arguments into [2^-500, 2^500] by a power of four and returns
/// the factor `scale` with R(x,y,z) = R(x/scale... ) bookkeeping: the
/// returned arguments are the inputs multiplied by `scale`, so that
/// R_F(inputs) = sqrt(scale) R_F(returned) and R_D(inputs) = scale^{3/2}
/// R_D(returned).
fn rescale(x: f64, y: f64, z: f64, big: f64) -> (f64, f64, f64, f64) {
    const HI: f64 = 1.0e150;
    const LO: f64 = 1.0e-150;
    let scale = if big > HI {
        // 2^-600 = (2^-300)^2 keeps the square root exact.
        libm::ldexp(1.0, -600)
    } else if big < LO {
        libm::ldexp(1.0, 600)
    } else {
        1.0
    };
    (x * scale, y * scale, z * scale, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms() {
        // R_F(0,1,2) and R_D(0,2,1) from Carlson (1995), table of test values.
        assert!((rf(1.0, 2.0, 0.0) - 1.311_028_777_146_059_9).abs() < 5e-16);
        assert!((rd(0.0, 2.0, 1.0) - 1.797_210_352_103_388_3).abs() < 5e-16);
        // R_F(x,x,x) = x^{-1/2}, R_D(x,x,x) = x^{-3/2}.
        assert!((rf(4.0, 4.0, 4.0) - 0.5).abs() < 1e-16);
        assert!((rd(4.0, 4.0, 4.0) - 0.125).abs() < 1e-16);
        // Homogeneity across the rescaling thresholds.
        let r = rf(1e-200, 2e-200, 3e-200) / rf(1.0, 2.0, 3.0);
        assert!((r / 1e100 - 1.0).abs() < 1e-15);
        let r = rd(1e200, 2e200, 3e200) / rd(1.0, 2.0, 3.0);
        assert!((r * 1e300 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn divergent_cases() {
        assert_eq!(rf(0.0, 0.0, 1.0), f64::INFINITY);
        assert_eq!(rd(1.0, 1.0, 0.0), f64::INFINITY);
        assert_eq!(rd(0.0, 0.0, 1.0), f64::INFINITY);
    }
}
