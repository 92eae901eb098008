//! Desktop tests of the elastica arm scale that cross crates.
//!
//! The library is the **conformance suite**: every named scenario of the
//! simulator, on several rods and sensor sets ([`rods`]), through the
//! firmware pipeline as a board runs it ([`rig`]), every reading scored
//! against the simulator's truth ([`score`]) and tabulated ([`board`]).
//! `tests/conformance.rs` asserts the criteria on a few seeds (CI); the
//! `scoreboard` binary runs many and writes METROLOGY.md:
//!
//! ```text
//! cargo run --release -p elastica-tests --bin scoreboard -- --seeds 20 --out METROLOGY.md
//! ```
//!
//! The other suites (`tests/`): the pipeline on the simulator through the
//! real drivers, a protocol session with reboots, and the store on a flash
//! that loses power at every step.

pub mod board;
pub mod calibrated;
pub mod float_digest;
pub mod rig;
pub mod rods;
pub mod score;
