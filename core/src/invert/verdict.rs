//! Whether a least-squares fit is believed: the one rule every fit of the
//! readings is judged by (the fused fit, the fit with friction, the fit
//! with a spring), so that no reading that no state of the scale fits is
//! given a confident weight.
//!
//! A fit with `dof` degrees of freedom is rejected when its chi-square
//! lies in the upper [`REJECT_P`] tail of the chi-square distribution of
//! `dof` degrees of freedom; one with none (as many readings as unknowns)
//! must reproduce its readings, to within [`EXACT_CHI2`]: there is nothing
//! else to judge it by.

/// The tail probability beyond which a fit is rejected: readings as far
/// from the model happen this rarely by noise alone.
pub const REJECT_P: f64 = 1e-4;

/// The chi-square a fit with no degrees of freedom may leave (its
/// residuals are rounding, not noise).
pub const EXACT_CHI2: f64 = 1e-6;

/// Upper `REJECT_P` quantiles of chi-square for 1 to 4 degrees of freedom
/// (1: the square of the normal quantile 3.8906; 2: -2 ln p exactly; 3, 4:
/// the tables of Abramowitz & Stegun 26.4).
const QUANTILE: [f64; 4] = [15.137, 18.421, 21.108, 23.513];

/// The chi-square above which a fit with `dof` degrees of freedom is
/// rejected: [`EXACT_CHI2`] for none, the upper `REJECT_P` quantile
/// otherwise (beyond 4, the Wilson-Hilferty approximation, within 3 % of
/// the quantile there and above it: it rejects a little less).
pub fn chi2_limit(dof: u8) -> f64 {
    match dof {
        0 => EXACT_CHI2,
        1..=4 => QUANTILE[dof as usize - 1],
        _ => {
            // The normal quantile of 1 - REJECT_P.
            let z = 3.719_016;
            let k = dof as f64;
            let c = 2.0 / (9.0 * k);
            let b = 1.0 - c + z * libm::sqrt(c);
            k * b * b * b
        }
    }
}

/// Whether a fit with this chi-square and these degrees of freedom is
/// believed (a chi-square that is not a finite number never is).
pub fn fit_accepted(chi2: f64, dof: u8) -> bool {
    chi2.is_finite() && chi2 <= chi2_limit(dof)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The survival function of chi-square at the limit is REJECT_P: for
    /// 2 dof it is exp(-x/2); for 1 dof erfc(sqrt(x/2)); for 4 dof
    /// exp(-x/2)(1 + x/2): closed forms, independent of the table.
    #[test]
    fn the_limits_are_the_upper_tail_quantiles() {
        let x2 = chi2_limit(2);
        assert!((libm::exp(-x2 / 2.0) / REJECT_P - 1.0).abs() < 1e-3);
        let x1 = chi2_limit(1);
        assert!((libm::erfc(libm::sqrt(x1 / 2.0)) / REJECT_P - 1.0).abs() < 1e-3);
        let x4 = chi2_limit(4);
        assert!((libm::exp(-x4 / 2.0) * (1.0 + x4 / 2.0) / REJECT_P - 1.0).abs() < 1e-3);
        // Wilson-Hilferty continues the table upward, a little above the
        // quantile (5 dof: erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2)(1 + x/3)).
        let x5 = chi2_limit(5);
        let sf5 = |x: f64| {
            libm::erfc(libm::sqrt(x / 2.0))
                + libm::sqrt(2.0 * x / core::f64::consts::PI)
                    * libm::exp(-x / 2.0)
                    * (1.0 + x / 3.0)
        };
        assert!(sf5(x5) < REJECT_P && sf5(x5) > 0.5 * REJECT_P, "{x5}");
    }

    #[test]
    fn a_fit_is_rejected_beyond_its_limit_or_when_not_finite() {
        assert!(fit_accepted(0.0, 0));
        assert!(!fit_accepted(1e-3, 0));
        assert!(fit_accepted(15.0, 1) && !fit_accepted(15.2, 1));
        assert!(!fit_accepted(2.6e7, 2));
        assert!(!fit_accepted(f64::INFINITY, 1));
        assert!(!fit_accepted(f64::NAN, 2));
    }
}
