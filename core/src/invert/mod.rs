//! Every way to read the weight from the sensors (PHYSICS.md, "Ways to read
//! the weight"), each returning an [`Estimate`] with its gradient and
//! condition number, plus the fused least-squares estimate.
//!
//! | mode | readings | needs | function |
//! |---|---|---|---|
//! | 1 angles | psi0, psie | P1 | [`angles`] |
//! | 2 length | a_eq | P1, B, alpha, lbar | [`length`] |
//! | 3 right arm | a_eq, psie | B, alpha, lbar | [`right_arm`] |
//! | 4 stiffness | a_eq, psi0 | P1, alpha | [`stiffness`] (returns B) |
//! | fused | any subset | all | [`fused`] |
//! | fused with friction | psie, a_eq (+ psi0) | all | [`fused_with_friction`]: P2 and the force the sleeve holds |
//!
//! # Condition numbers
//! Each estimate reports the componentwise relative condition number
//! `kappa = sum_i |r_i d(value)/d(r_i)| / |value|` over the readings r_i it
//! uses: a relative error eta in every reading gives at most `kappa eta` in
//! the value. Closed forms:
//! * angles: `kappa = psi0 tan psi0 + psie |tan psie|`, unbounded as
//!   psie -> 90 deg (a horizontal right tip: P2 -> inf);
//! * length: `kappa = a_eq / (P2 S)`, large where the sensitivity S is small
//!   (heavy weights, a_eq -> lbar);
//! * right arm: `kappa = 2 a_eq/(lbar - a_eq) + 2 psie |Lambda_R'/Lambda_R|`;
//! * stiffness: `kappa = 2 + 2 psi0 |Lambda_L'/Lambda_L|`.
//!
//! Round trips (forward model, then inversion) reproduce P2 to about
//! `eps * (kappa + c)` with a small c; the tests assert `1e-12` where
//! kappa is moderate and `64 eps (1 + kappa)` everywhere.

mod angles;
mod balance;
mod friction;
mod friction_tables;
mod fused;
mod length;
mod right_arm;
mod stiffness;
mod table;
pub mod verdict;

pub use angles::angles;
pub use balance::BalanceSearch;
pub use friction::{FrictionFit, Slopes, fused_with_friction};
pub use friction_tables::{Bounded, FrictionInverter, Partial, Start};
pub use fused::{Fused, Observation, Readings, fused};
pub use length::{LengthInverter, length, length_p2};
pub(crate) use length::{solve_left_arm, solve_right_q};
pub use right_arm::right_arm;
pub use stiffness::stiffness;

/// Partial derivatives of an estimate with respect to the three readings;
/// zero for a reading the mode does not use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gradient {
    /// d value / d psi0 (value unit per rad).
    pub psi0: f64,
    /// d value / d psie (value unit per rad).
    pub psie: f64,
    /// d value / d a_eq (value unit per m).
    pub a_eq: f64,
}

/// Standard deviations of the three readings (rad, rad, m); zero for a
/// reading that is exact or unused.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sigmas {
    /// sigma of psi0 (rad).
    pub psi0_rad: f64,
    /// sigma of psie (rad).
    pub psie_rad: f64,
    /// sigma of a_eq (m).
    pub a_eq_m: f64,
}

/// The result of one inversion mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value: P2 in N for modes 1-3, B in N m^2 for mode 4. Finite.
    pub value: f64,
    /// Its partial derivatives with respect to the readings.
    pub gradient: Gradient,
    /// Relative condition number (see the module docs); finite or +inf.
    pub condition: f64,
}

impl Estimate {
    /// Builds an estimate and its condition number from the readings used.
    pub(crate) fn new(value: f64, gradient: Gradient, readings: [f64; 3]) -> Self {
        let g = [gradient.psi0, gradient.psie, gradient.a_eq];
        let mut k = 0.0;
        for (gi, ri) in g.iter().zip(readings.iter()) {
            // A zero reading (or an unused one) contributes no relative
            // perturbation, even where the slope is infinite.
            if *gi != 0.0 && *ri != 0.0 {
                k += (gi * ri).abs();
            }
        }
        let condition = if value != 0.0 {
            k / value.abs()
        } else {
            f64::INFINITY
        };
        Estimate {
            value,
            gradient,
            condition,
        }
    }

    /// Standard deviation of the value propagated linearly from the
    /// readings' standard deviations (same unit as the value); a
    /// non-finite sigma gives +inf.
    pub fn sigma(&self, s: &Sigmas) -> f64 {
        let g = &self.gradient;
        let term = |g: f64, sd: f64| if sd == 0.0 || g == 0.0 { 0.0 } else { g * sd };
        let t = [
            term(g.psi0, s.psi0_rad),
            term(g.psie, s.psie_rad),
            term(g.a_eq, s.a_eq_m),
        ];
        libm::sqrt(
            t.iter()
                .map(|v| if v.is_finite() { v * v } else { f64::INFINITY })
                .sum(),
        )
    }
}
