//! The measurement pipeline, sans-IO: raw sensor values and the time in,
//! a weight with its uncertainty and a status out.
//!
//! Per sample: calibrated conversion of the codes and counts
//! ([`convert`]), fault checks, exponential filtering, the weight from
//! core's friction-aware fit (the sleeve holds the rod off its unstable
//! equilibrium, so the frictionless balance is not used while the three
//! sensors work), zero and tare, motion detection over a window in scale
//! intervals ([`stability`]).

pub mod config;
pub mod convert;
mod run;
pub mod stability;
pub mod status;

pub use config::Config;
pub use run::{AngleSample, CommandError, Measurement, Pipeline, RawSample};
pub use status::Status;
