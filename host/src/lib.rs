//! The host side of the elastica arm scale as a library: the `elastica`
//! command line's commands, the link to an instrument (serial port or
//! gateway), the virtual device, the gateway and the plots.
//!
//! The `elastica` binary (`main.rs`) is a thin shell over it, and so is
//! the Python package (`python/`), which calls the same commands with the
//! same validation, so that its errors are the command line's.

// Every public item documented, as in the no_std crates.
#![warn(missing_docs)]

pub mod cli;
pub mod commands;
pub mod device;
pub mod display;
pub mod error;
pub mod gateway;
pub mod link;
pub mod output;
pub mod plot;
pub mod reading;
pub mod status_words;
pub mod units;
