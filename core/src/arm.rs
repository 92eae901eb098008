//! The normalised length of one elastica arm and its derivative.
//!
//! An arm with a free tip (no moment) under a dead load P, with tangent
//! angle `t` at the tip and `s` at the sleeve (`0 <= t <= s <= pi`, angles of
//! the "left-arm" form, measured so that the load pulls toward psi = 0), has
//! length `l = sqrt(B/P) Lambda(t, s)` with
//!
//! `Lambda(t, s) = int_t^s dpsi / sqrt(2 (cos t - cos psi)) = K(k) - F(m, k)`,
//! `k = cos(t/2)`, `k sin m = cos(s/2)` (eq. 215 of the notes). The right arm
//! is the left-arm form of `(pi - psie, pi - alpha)`.
//!
//! With `x = t/2`, `a = s/2`, `d = a - x`, the substitution `phi -> pi/2 - phi`
//! gives the cancellation-free Carlson form
//!
//! `Lambda = sqrt(W) R_F(sin^2 x cos^2 a, cos^2 x sin^2 a, sin^2 x cos^2 x)`,
//! `W = sin d sin(a + x) = Y - X`,
//!
//! which we scale by `sin^2 a` (R_F is homogeneous of degree -1/2) so that
//! alpha -> 0 neither underflows nor divides zero by zero. The callers pass
//! the half-angle sines and cosines, formed from exactly carried
//! differences (alpha - psi0, pi - psie, psie - alpha).

use crate::elliptic::{rd, rf};

/// Half-angle trigonometry of one arm, scaled by `sin a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Arm {
    /// sin x / sin a, in [0, 1].
    pub rho: f64,
    /// cos x.
    pub cx: f64,
    /// sin a (> 0).
    pub sa: f64,
    /// cos a.
    pub ca: f64,
    /// sin d / sin a, in [0, 1].
    pub wd: f64,
}

impl Arm {
    /// `W / sin^2 a = (sin d / sin a)(cos x + cos a sin x / sin a)`.
    fn w(&self) -> f64 {
        self.wd * (self.cx + self.ca * self.rho)
    }

    /// The scaled Carlson arguments (X, Y, Z) / sin^2 a.
    fn xyz(&self) -> (f64, f64, f64) {
        let r2 = self.rho * self.rho;
        (
            r2 * self.ca * self.ca,
            self.cx * self.cx,
            r2 * self.cx * self.cx,
        )
    }

    /// Normalised length Lambda (dimensionless): arm length times sqrt(P/B).
    /// `+inf` when the tip angle reaches 0 with a bent arm.
    pub fn length(&self) -> f64 {
        let w = self.w();
        if w <= 0.0 {
            return 0.0;
        }
        let (x, y, z) = self.xyz();
        libm::sqrt(w) * rf(x, y, z)
    }

    /// dLambda/dt, the derivative with respect to the tip angle t (rad) at
    /// fixed sleeve angle; negative (a larger tip angle means a shorter
    /// arm), `-inf` at t = s and at a tip angle of 0.
    ///
    /// Differentiating `K(k) - F(m, k)` with `k = cos x`, `k sin m = cos a`,
    /// the `Lambda / k` terms of dK/dk and dF/dk cancel exactly and what is
    /// left is two negative terms with a single R_D:
    /// `dLambda/dt = -(sin x cos x / 6) W^{3/2} R_D(X, Y, Z)
    ///               - sin a cos a / (2 sin x cos x sqrt W)`,
    /// here in the arguments scaled by `sin^2 a`.
    pub fn dlength_dtip(&self) -> f64 {
        let w = self.w();
        if w <= 0.0 || self.rho == 0.0 {
            return f64::NEG_INFINITY;
        }
        let (x, y, z) = self.xyz();
        let sw = libm::sqrt(w);
        let first = self.rho * self.sa * self.cx / 6.0 * (w * sw) * rd(x, y, z);
        let second = self.ca / (2.0 * self.rho * self.cx * self.sa * sw);
        -(first + second)
    }
}
