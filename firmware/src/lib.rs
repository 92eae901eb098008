//! The firmware of the elastica arm scale, `no_std` and without allocation,
//! host-testable: drivers on embedded-hal 1.0 traits and (next) the sans-IO
//! measurement application.
#![no_std]
// Lints: the workspace's [lints] table (Cargo.toml).

/// Logs through defmt with the `defmt` feature, and compiles to nothing
/// without it.
macro_rules! log {
    ($($t:tt)*) => {
        #[cfg(feature = "defmt")]
        defmt::info!($($t)*);
    };
}
pub(crate) use log;

pub mod app;
pub mod board;
pub mod drivers;
pub mod feed;
pub mod legacy;
pub mod pipeline;
pub mod ram_flash;
pub mod record;
#[cfg(feature = "sim")]
pub mod sim_source;
pub mod storage;
pub mod tx_queue;
