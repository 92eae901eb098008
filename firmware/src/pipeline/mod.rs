//! The measurement pipeline, sans-IO: raw sensor values and the time in,
//! a weight with its uncertainty and a status out.
//!
//! Per sample: calibrated conversion of the codes and counts
//! ([`convert`]), fault checks, exponential filtering, the weight from
//! core's friction-aware fit (the sleeve holds the rod off its unstable
//! equilibrium, so the frictionless balance is not used while the three
//! sensors work), zero and tare, motion detection over a window in scale
//! intervals ([`stability`]).
//!
//! # Rules a user relies on
//! * **Weight**: with psie and a_eq working, core's
//!   `invert::fused_with_friction` (P2 and the force the sleeve holds, psi0
//!   adding one degree of freedom). With a_eq faulty, the angles mode; with
//!   psie faulty, the length mode: both assume no friction, so the fault
//!   bit stays set while they are used.
//! * **Never NaN**: a weight is `None` when it cannot be computed, below or
//!   above the range, or with too few sensors; the status says why.
//! * **Stable**: the last `stable_window` net readings lie within
//!   `stable_band_e` scale intervals of each other.
//! * **Zero** (command): only when stable; the present gross weight becomes
//!   the zero and any tare is cleared. **Tare**: only when stable; the
//!   present net load becomes the tare. Both are kept in the stored record
//!   by the application and come back after a restart; a new
//!   configuration clears them (a zero in newtons means nothing under a
//!   different calibration).
//! * **Zero tracking**: while stable, untared, and within
//!   `zero_tracking_band_e` scale intervals of zero, the zero moves toward
//!   the reading by `zero_tracking_gain` of the difference per sample (slow
//!   drift of an empty scale is followed; a placed weight, being outside the
//!   band, is not).
//! * **Range**: the rod at an end stop (a within `end_margin_m` of 0 or
//!   lbar), or a right-tip angle outside its balancing range, gives
//!   over/under range; so does core reporting no equilibrium.
//! * **Faults**: an encoder that reports invalid, repeats one code for
//!   `stuck_samples` samples, or gives more than five wild codes in a row
//!   (a single wild code is skipped as a glitch); a quadrature encoder
//!   with more than `max_invalid_per_s` invalid transitions per second.
//! * **Inconsistent**: chi-square per degree of freedom above `max_chi2`,
//!   or a held force above `max_friction_n`.

pub mod config;
pub mod convert;
mod run;
pub mod stability;
pub mod status;
pub mod zero;

pub use config::Config;
pub use run::{AngleSample, CommandError, Measurement, Pipeline, RawSample, scale_of};
pub use status::Status;
pub use zero::ZeroTare;
