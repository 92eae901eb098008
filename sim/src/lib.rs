//! A deterministic simulator of the elastica arm scale, `no_std` and
//! without allocation, so that it runs on the host, in tests and inside the
//! firmware on an emulated Cortex-M4F.
//!
//! * [`mechanics`]: the sliding rod, `m a'' = F(a) - c a' - friction`, with
//!   the axial force F of core's quasi-static arms, stick-slip Coulomb
//!   friction and end stops.
//! * [`sensors`]: N-bit absolute angle encoders at the tips and the
//!   quadrature encoder on a, with noise, offset, rate and faults.
//! * [`events`], [`mod@scenario`]: timelines and the named scenarios.
//! * [`simulator`]: everything advanced together, one trace row at a time.
//! * [`trace`]: the CSV trace format (comment block, header, rows).
//! * [`rng`]: the seeded PRNG (xoshiro256**).
//!
//! Physics that shapes every scenario: the frictionless equilibrium of the
//! scale is a maximum of the potential energy (unstable in sliding); see
//! `elastica_core::axial_state`. The rod rests only where static friction
//! holds the axial force.
#![no_std]
// Lints: the workspace's [lints] table (Cargo.toml).

pub mod events;
pub mod mechanics;
pub mod params;
pub mod rng;
pub mod scenario;
pub mod sensors;
pub mod simulator;
pub mod trace;

pub use events::{Event, EventKind, Fault, SensorId, Timeline};
pub use params::{AngleParams, Domain, ParamError, QuadParams, RodParams, SimParams, domain};
pub use scenario::{NAMES, Scenario, scenario};
pub use simulator::{Sample, Simulator, Truth};
