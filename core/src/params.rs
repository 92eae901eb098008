//! The validated parameters of one scale.

use crate::error::{Error, Problem, Quantity, Result, positive};
use core::f64::consts::FRAC_PI_2;

/// The smallest `B / (P1 lbar^2)` a scale may have.
pub const MIN_FLEXIBILITY: f64 = 1e-4;
/// The largest `B / (P1 lbar^2)` a scale may have.
pub const MAX_FLEXIBILITY: f64 = 1e12;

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
    /// negative P1, B, lbar, l*, alpha outside `[0, pi/2]`, and a rod
    /// whose `B / (P1 lbar^2)` lies outside [`MIN_FLEXIBILITY`] to
    /// [`MAX_FLEXIBILITY`] (named as B).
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
        let cos_alpha = if alpha_rad == FRAC_PI_2 {
            0.0
        } else {
            libm::cos(alpha_rad)
        };
        let comp = FRAC_PI_2 - alpha_rad;
        Scale::build(
            (alpha_rad, comp, cos_alpha),
            (p1_n, b_nm2, lbar_m, l_star_m),
        )
    }

    /// As [`Scale::new`] from the complement `pi/2 - alpha` (rad), in
    /// `[0, pi/2]`: near the horizontal the complement carries digits that
    /// alpha itself cannot (89.9999999999 deg leaves 1.7e-12 rad, of which
    /// an f64 alpha keeps only four digits).
    ///
    /// ```
    /// # fn main() -> Result<(), elastica_core::Error> {
    /// use elastica_core::Scale;
    /// let c = (90.0f64 - 89.999_999_999_9).to_radians();
    /// let s = Scale::from_complement(c, 5.0, 0.1, 0.5, 0.1)?;
    /// assert!(!s.is_horizontal());
    /// # Ok(())
    /// # }
    /// ```
    pub fn from_complement(
        comp_alpha_rad: f64,
        p1_n: f64,
        b_nm2: f64,
        lbar_m: f64,
        l_star_m: f64,
    ) -> Result<Self> {
        if !comp_alpha_rad.is_finite() {
            return Err(Error::invalid(Quantity::Alpha, Problem::NotFinite));
        }
        if !(0.0..=FRAC_PI_2).contains(&comp_alpha_rad) {
            return Err(Error::invalid(Quantity::Alpha, Problem::OutOfRange));
        }
        // cos alpha is the sine of the complement, which keeps its digits
        // (and is exactly 0 at the horizontal).
        let alpha = FRAC_PI_2 - comp_alpha_rad;
        let cos_alpha = libm::sin(comp_alpha_rad);
        Scale::build(
            (alpha, comp_alpha_rad, cos_alpha),
            (p1_n, b_nm2, lbar_m, l_star_m),
        )
    }

    /// The scale of inclination `alpha` with its complement and cosine
    /// (all checked), and `(P1, B, lbar, l*)`.
    fn build(
        (alpha, comp, cos_alpha): (f64, f64, f64),
        (p1_n, b_nm2, lbar_m, l_star_m): (f64, f64, f64, f64),
    ) -> Result<Self> {
        let p1 = positive(p1_n, Quantity::P1)?;
        let b = positive(b_nm2, Quantity::B)?;
        let lbar = positive(lbar_m, Quantity::Lbar)?;
        let l_star = positive(l_star_m, Quantity::LStar)?;
        // The rod's flexibility B / (P1 lbar^2): below 1e-4 (a rod whose
        // arms hang like strings, lbar sqrt(P1/B) above 100) the arm
        // solutions lose their footing, and above 1e12 (a counterweight of
        // nothing) no weight has an equilibrium; refused rather than left
        // to fail.
        let group = b / p1 / lbar / lbar;
        // A few ulp of slack: a rod exactly at a limit is accepted however
        // the quotient rounds.
        let slack = 8.0 * f64::EPSILON;
        if !(MIN_FLEXIBILITY * (1.0 - slack)..=MAX_FLEXIBILITY * (1.0 + slack)).contains(&group) {
            return Err(Error::invalid(Quantity::B, Problem::OutOfRange));
        }
        let half = 0.5 * alpha;
        Ok(Scale {
            alpha,
            p1,
            b,
            lbar,
            l_star,
            sa: libm::sin(half),
            ca: libm::cos(half),
            cos_alpha,
            comp_alpha: comp,
            half_comp: libm::sincos(0.5 * comp),
            far_comp: libm::sincos(0.5 * FRAC_PI_2 + 0.5 * comp),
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
        Scale::build(
            (self.alpha, self.comp_alpha, self.cos_alpha),
            (self.p1, b_nm2, self.lbar, self.l_star),
        )
    }
}
