//! The measurement pipeline, sans-IO: raw sensor values and the time in,
//! a weight with its uncertainty and a status out.
//!
//! Per sample: the sliding length from the count ([`length`]), each tip
//! angle checked and filtered ([`angle`]), the weight from core's
//! friction-aware fit (the sleeve holds the rod off its unstable
//! equilibrium, so the frictionless balance is never used), zero and tare,
//! the range state, and stability over a window in time ([`stability`]).
//!
//! # Rules a user relies on
//! * **Weight**: core's `FrictionInverter` (the exact
//!   `fused_with_friction` from tables) on the right-tip angle and the
//!   sliding length, with the left-tip angle when it works. Without the
//!   right tip or a referenced length there is no weight: every mode that
//!   does without one of them rests on the axial balance, which the
//!   sleeve's friction breaks.
//! * **Sigma**: the fit's Cramer-Rao bound from honest reading sigmas
//!   (noise and quantisation of each encoder, calibrated offsets), the
//!   zero's and tare's own (one fit sigma each), and B's calibration and
//!   untracked drift (`b_rel_sigma * gross`).
//! * **Never NaN**: a weight is `None` when it cannot be given, and the
//!   status says why ([`Status::NO_WEIGHT`] with a reason).
//! * **Stable**: the weight has a value, no flag rules it out (see
//!   `elastica_proto::status`), no tip reading waits to be told a glitch
//!   from a step, every reading it uses has been unchanged on a healthy
//!   sensor for `stable_window_s` (the count still, the angle filters not
//!   restarted), and the filtered weight has stayed within `stable_band_e`
//!   scale intervals for that window. The filters restart at every change,
//!   so the first stable value averages only readings taken after it.
//! * **Zero** (command): only when stable, and only within the
//!   zero-setting range (4 % of Max) of the adjusted zero (the first zero
//!   after the configuration that clears zero was set); the present gross
//!   weight becomes the zero and any tare is cleared. **Initial zero**
//!   (`initial_zero` 1): the first stable reading after a start becomes
//!   the zero if within 20 % of Max of the adjusted zero, stored as a
//!   zero command's. **Tare**: only when stable; the
//!   present net load becomes the tare. Both are kept in the stored record
//!   by the application and come back after a restart; a new
//!   configuration clears them (a zero in newtons means nothing under a
//!   different calibration).
//! * **Zero tracking** (OIML R76 4.5.4): while stable and within
//!   `zero_tracking_band_e` scale intervals of gross zero (the display at
//!   zero, or at the tare's negative net), the zero moves toward the
//!   reading by `zero_tracking_gain` of the difference per sample, at most
//!   0.5 e per second and never beyond the zero-setting range; it is kept
//!   in RAM only (the stored zero changes only by a zero command).
//! * **Range** (exactly one state): over range when the right tip is
//!   beyond pi or the gross weight above `capacity_n + 9 e`; under range
//!   when the right tip is below its balancing range or the rod rests at
//!   the counterweight's end (a >= lbar - `end_margin_m`); else in range.
//! * **End stops**: within `end_margin_m` of either end. At the weight's
//!   end (a = 0) the whole rod is the right arm and the weight is read as
//!   anywhere else; the held force is the stop's, not the sleeve's.
//! * **Reference inputs**: the end-stop switch homes only once it has read
//!   closed for [`HOME_SWITCH_SAMPLES`] in a row with the rod at rest, and,
//!   while the length is referenced, only near the home stop; the index
//!   input counts only with an index configured (`quad_index`), and, while
//!   referenced, a capture more than [`INDEX_WINDOW_COUNTS`] from the
//!   mark's expected place is a noise edge.
//! * **Faults**: [`angle`] and [`length`] say when each encoder is
//!   faulty; counts lost while the rod ran leave the length
//!   unreferenced until the rod rests against the weight's end stop (told
//!   by the left tip reading the sleeve angle and by an axial force there
//!   beyond the sleeve's friction), where the count is referenced again.
//! * **Inconsistent**: chi-square per degree of freedom above `max_chi2`,
//!   a held force beyond `max_friction_n` (by 3 sigma) off the end stops,
//!   or readings the fit cannot match.

pub mod angle;
pub mod config;
pub mod convert;
pub mod hold;
pub mod length;
mod run;
pub mod stability;
pub mod status;
pub mod zero;

pub use config::{Config, ConfigError};
pub use run::{
    AngleSample, CommandError, Guidance, GuidanceSearch, HOME_SWITCH_SAMPLES, INDEX_WINDOW_COUNTS,
    InitialZero, Measurement, NEAR_BREAKAWAY_FRACTION, Pipeline, RawSample, scale_of,
};
pub use status::{Range, Status};
pub use zero::ZeroTare;
