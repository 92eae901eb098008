//! From codes and counts to angles (rad) and lengths (m).

use super::config::{AngleCal, LengthCal};
use core::f64::consts::{FRAC_PI_2, TAU};

/// The calibrated angle of a code, wrapped into `[-pi/2, 3 pi/2)` (the tip
/// angles live in `[0, pi]`).
pub fn angle(code: u16, c: &AngleCal) -> f64 {
    // 2 pi / 2^bits by the exponent: no division on the per-sample path.
    let per_code = TAU * f64::from_bits((1023 - c.bits.min(16) as u64) << 52);
    let x = c.direction as f64 * (code as f64 * per_code) - c.offset_rad;
    let turns = (x + FRAC_PI_2) * (1.0 / TAU);
    if (0.0..1.0).contains(&turns) {
        x
    } else {
        x - TAU * libm::floor(turns)
    }
}

/// The calibrated sliding length of a count.
pub fn length(count: i32, c: &LengthCal) -> f64 {
    c.a_at_zero_m + c.direction as f64 * (count as f64 - c.zero_count as f64) / c.counts_per_m
}
