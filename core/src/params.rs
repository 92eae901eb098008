//! The validated parameters of one scale.

use crate::error::{Error, Problem, Quantity, Result, positive};
use core::f64::consts::FRAC_PI_2;

/// A validated elastica arm scale: sleeve inclination, counterweight, rod
/// stiffness and lengths, with the trigonometry of alpha precomputed.
///
/// Units: alpha in rad (from the upward vertical, in `[0, pi/2]`), P1 in N,
/// B in N m^2, lbar and l* in m. The f64 nearest pi/2 is taken as exactly
/// horizontal (`cos alpha = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    alpha: f64,
    p1: f64,
    b: f64,
    lbar: f64,
    l_star: f64,
    /// sin(alpha/2), cos(alpha/2).
    pub(crate) sa: f64,
    pub(crate) ca: f64,
    /// cos(alpha), exactly 0 at 90 deg.
    pub(crate) cos_alpha: f64,
    /// pi/2 - alpha, exactly 0 at 90 deg.
    pub(crate) comp_alpha: f64,
    /// sin, cos of (pi/2 - alpha)/2.
    pub(crate) half_comp: (f64, f64),
    /// sin, cos of pi/4 + (pi/2 - alpha)/2.
    pub(crate) far_comp: (f64, f64),
}

impl Scale {
    /// All zero bits: not a valid scale, only a placeholder in storage
    /// that is filled before use (see `FrictionInverter::EMPTY`).
    pub(crate) const ZERO: Scale = Scale {
        alpha: 0.0,
        p1: 0.0,
        b: 0.0,
        lbar: 0.0,
        l_star: 0.0,
        sa: 0.0,
        ca: 0.0,
        cos_alpha: 0.0,
        comp_alpha: 0.0,
        half_comp: (0.0, 0.0),
        far_comp: (0.0, 0.0),
    };

    /// Validates and builds a scale.
    ///
    /// Errors name the first offending field: non-finite values, zero or
    /// negative P1, B, lbar, l*, and alpha outside `[0, pi/2]`.
    ///
    /// ```
    /// # fn main() -> Result<(), elastica_core::Error> {
    /// use elastica_core::Scale;
    /// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
    /// assert_eq!(s.p1_n(), 5.0);
    /// assert!(Scale::new(2.0, 5.0, 0.1, 0.5, 0.1).is_err()); // alpha > pi/2
    /// # Ok(())
    /// # }
    /// ```
    pub fn new(alpha_rad: f64, p1_n: f64, b_nm2: f64, lbar_m: f64, l_star_m: f64) -> Result<Self> {
        if !alpha_rad.is_finite() {
            return Err(Error::invalid(Quantity::Alpha, Problem::NotFinite));
        }
        if !(0.0..=FRAC_PI_2).contains(&alpha_rad) {
            return Err(Error::invalid(Quantity::Alpha, Problem::OutOfRange));
        }
        let p1 = positive(p1_n, Quantity::P1)?;
        let b = positive(b_nm2, Quantity::B)?;
        let lbar = positive(lbar_m, Quantity::Lbar)?;
        let l_star = positive(l_star_m, Quantity::LStar)?;
        let half = 0.5 * alpha_rad;
        let horizontal = alpha_rad == FRAC_PI_2;
        let comp_alpha = FRAC_PI_2 - alpha_rad;
        Ok(Scale {
            alpha: alpha_rad,
            p1,
            b,
            lbar,
            l_star,
            sa: libm::sin(half),
            ca: libm::cos(half),
            cos_alpha: if horizontal {
                0.0
            } else {
                libm::cos(alpha_rad)
            },
            comp_alpha,
            half_comp: libm::sincos(0.5 * comp_alpha),
            far_comp: libm::sincos(0.5 * FRAC_PI_2 + 0.5 * comp_alpha),
        })
    }

    /// Sleeve inclination alpha from the upward vertical (rad).
    pub fn alpha_rad(&self) -> f64 {
        self.alpha
    }
    /// Counterweight P1 (N).
    pub fn p1_n(&self) -> f64 {
        self.p1
    }
    /// Bending stiffness B = E I (N m^2).
    pub fn b_nm2(&self) -> f64 {
        self.b
    }
    /// Free rod length outside the sleeve, lbar (m).
    pub fn lbar_m(&self) -> f64 {
        self.lbar
    }
    /// Sleeve length l* (m); enters only the drawn shape.
    pub fn l_star_m(&self) -> f64 {
        self.l_star
    }
    /// Whether the sleeve is horizontal (alpha = 90 deg): no minimum weight.
    pub fn is_horizontal(&self) -> bool {
        self.cos_alpha == 0.0
    }
    /// The same scale with another bending stiffness (N m^2), e.g. after an
    /// in-situ stiffness estimate.
    pub fn with_b(&self, b_nm2: f64) -> Result<Self> {
        Scale::new(self.alpha, self.p1, b_nm2, self.lbar, self.l_star)
    }
}
