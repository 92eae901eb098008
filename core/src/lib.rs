//! Physics of the elastica arm scale, `no_std`, without allocation.
//!
//! An elastic lamina (bending stiffness B, N m^2) slides in a sleeve
//! inclined at alpha from the vertical; the counterweight P1 (N) hangs from
//! the left tip, the weight P2 (N) from the right tip. Configurational
//! (Eshelby-like) forces at the sleeve ends balance the rod axially.
//!
//! # Conventions (one per quantity, everywhere)
//! * SI units: N, m, N m^2, N m, rad; function and field names carry them.
//! * psi = alpha + theta: tangent angle from the upward vertical, clockwise;
//!   psi0 in [0, alpha] at the left tip, psie in [pi/2, pi] at the right tip.
//! * Elliptic integrals take the modulus k (see [`elliptic`]).
//!
//! # Layout
//! * [`elliptic`]: K, E, F, E(phi), K - F, Jacobi am/sn/cn/dn.
//! * [`Scale`]: validated parameters.
//! * [`equilibrium`], [`derivatives`], [`sensitivity`]: the forward model.
//! * [`invert`]: every way to read P2 (and B) from the sensors.
//! * [`range`]: minimum measurable weight and the sensitivity limit.
//! * [`shape`]: the deformed rod as points, into a caller's buffer.
//! * [`axial_state`]: the sliding force away from equilibrium and its slope
//!   (the frictionless equilibrium is unstable in sliding; see there).
//! * [`spring`]: the axial balance with a centring spring (modes 1, 2 and
//!   the fused fit on a spring-stabilised build).
//! * [`design`]: what a builder needs: the sliding stiffness, the resting
//!   band a sleeve's friction gives, the centring spring that would make
//!   the balance stable and the sensitivity it leaves.
//!
//! Nothing here panics on any input: failures are typed [`Error`]s, and no
//! weight is ever NaN or infinite.
#![no_std]
// Lints: the workspace's [lints] table (Cargo.toml).

mod arm;
mod arms;
mod axial;
pub mod calibrate;
pub mod design;
pub mod elliptic;
mod error;
mod forward;
pub mod invert;
mod params;
mod poly;
pub mod range;
mod roots;
pub mod shape;
pub mod spring;

pub use axial::{AxialState, axial_state, sliding_stiffness};
pub use error::{Error, Problem, Quantity, Result};
pub use forward::{
    Derivatives, Equilibrium, derivatives, equilibrium, sensitivity, steelyard_a_eq,
    steelyard_sensitivity,
};
pub use params::{MAX_FLEXIBILITY, MIN_FLEXIBILITY, Scale};

/// `x` limited to `[lo, hi]` as `f64::clamp` does (a NaN `x` stays NaN),
/// without its panic on unordered bounds: that panic's message formats
/// floats, which links 16 KB of float formatting into a firmware image.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() { x } else { x.max(lo).min(hi) }
}
