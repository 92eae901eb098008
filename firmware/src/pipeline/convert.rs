//! From codes and counts to angles (rad) and lengths (m).

use super::config::{AngleCal, LengthCal};
use core::f64::consts::{FRAC_PI_2, TAU};

/// The calibrated angle of a code, wrapped into `[-pi/2, 3 pi/2)` (the tip
/// angles live in `[0, pi]`).
pub fn angle(code: u16, c: &AngleCal) -> f64 {
    let raw = code as f64 * TAU / (1u32 << c.bits.min(16)) as f64;
    let x = c.direction as f64 * raw - c.offset_rad;
    x - TAU * libm::floor((x + FRAC_PI_2) / TAU)
}

/// The calibrated sliding length of a count.
pub fn length(count: i32, c: &LengthCal) -> f64 {
    c.a_at_zero_m + c.direction as f64 * (count as f64 - c.zero_count as f64) / c.counts_per_m
}
