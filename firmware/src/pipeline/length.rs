//! The sliding length from the quadrature count: motion, glitches, lost
//! counts, and the reference that maps a count to a length.
//!
//! * **Motion**: the rod slides while its count changes (and for
//!   [`MOTION_MS`] after the last change).
//! * **Glitches**: invalid transitions (both lines changed between two
//!   polls) with the rod at rest are line noise: the decoder keeps the
//!   count, and the encoder is faulty for a [`GlitchHold`].
//! * **Lost counts**: invalid transitions while the rod moves are steps the
//!   decoder missed, and a count beyond the travel is wrong: the length is
//!   then unreferenced until [`LengthTrack::reference_at`] ties the count
//!   to an end stop again, or [`LengthTrack::reference_count`] to the
//!   index mark.

use super::config::LengthCal;
use super::convert;
use super::hold::GlitchHold;

/// The rod counts as sliding this long after its count last changed (ms).
pub const MOTION_MS: u32 = 50;

/// An end of the travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// a = 0: the weight has pulled the rod out (the left arm gone).
    Weight,
    /// a = lbar: the counterweight has (the right arm gone).
    Counterweight,
}

/// The state of the sliding-length encoder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthTrack {
    /// The count-to-length map in force (the configuration's, or the one
    /// an end stop gave); `None` while the length is unreferenced.
    reference: Option<LengthCal>,
    last_count: Option<i32>,
    changed_ms: u32,
    last_invalid: Option<u32>,
    hold: GlitchHold,
    /// When the encoder last became quiet after glitches.
    quiet_ms: u32,
}

impl LengthTrack {
    /// Referenced as configured.
    pub const fn new(cal: LengthCal) -> Self {
        LengthTrack {
            reference: Some(cal),
            last_count: None,
            changed_ms: 0,
            last_invalid: None,
            hold: GlitchHold::new(),
            quiet_ms: 0,
        }
    }

    /// Not referenced until [`LengthTrack::reference_at`] (an instrument
    /// that homes after each start).
    pub const fn unreferenced() -> Self {
        let mut t = LengthTrack::new(LengthCal {
            counts_per_m: 1.0,
            zero_count: 0,
            a_at_zero_m: 0.0,
            direction: 1,
            noise_m: 0.0,
        });
        t.reference = None;
        t
    }

    /// The same track with the count-to-length map of `other` (a new
    /// configuration keeps a homing done under the old one).
    pub fn with_reference_of(mut self, other: &LengthTrack) -> Self {
        self.reference = other.reference;
        self
    }

    /// Takes the decoder's count and its invalid transitions so far at
    /// `t_ms`; `travel` is the rod's length and the margin beyond which a
    /// count is wrong (m).
    pub fn update(&mut self, count: i32, invalid: u32, t_ms: u32, travel: (f64, f64)) {
        match self.last_count {
            Some(c) if c != count => self.changed_ms = t_ms,
            // The first count is no motion.
            None => self.changed_ms = t_ms.wrapping_sub(MOTION_MS),
            _ => {}
        }
        let moving = self.last_count.is_some() && self.moving(t_ms);
        self.last_count = Some(count);
        let new_invalid = self.last_invalid.map_or(0, |v| invalid.wrapping_sub(v));
        self.last_invalid = Some(invalid);
        if new_invalid > 0 {
            // Missed steps of a running rod lose the count; at rest they
            // are line noise.
            if moving {
                self.reference = None;
            } else {
                self.hold.glitch(t_ms);
            }
        } else if self.hold.ends(t_ms) {
            self.quiet_ms = t_ms;
        }
        let (lbar, margin) = travel;
        if let Some(a) = self.length() {
            if !(-margin..=lbar + margin).contains(&a) {
                self.reference = None;
            }
        }
    }

    /// Whether the rod slides at `t_ms`.
    pub fn moving(&self, t_ms: u32) -> bool {
        t_ms.wrapping_sub(self.changed_ms) < MOTION_MS
    }

    /// Since when (ms) the count has stood still on a quiet encoder.
    pub fn since_ms(&self) -> u32 {
        later(self.changed_ms, self.quiet_ms)
    }

    /// Whether the encoder is glitching now.
    pub fn fault(&self) -> bool {
        self.hold.active()
    }

    /// Whether a count has been seen.
    pub fn has_count(&self) -> bool {
        self.last_count.is_some()
    }

    /// Whether the length is referenced.
    pub fn referenced(&self) -> bool {
        self.reference.is_some()
    }

    /// The length of the latest count (m): the centre of its cell, or
    /// `None` while unreferenced.
    pub fn length(&self) -> Option<f64> {
        let (c, r) = (self.last_count?, self.reference.as_ref()?);
        Some(convert::length(c, r))
    }

    /// The length of `count` under the reference in force (m), or `None`
    /// while unreferenced.
    pub fn length_of(&self, count: i32) -> Option<f64> {
        Some(convert::length(count, self.reference.as_ref()?))
    }

    /// Ties the present count to an end stop of a rod of length `lbar_m`:
    /// its cell is the one that ends at the stop.
    pub fn reference_at(&mut self, stop: Stop, lbar_m: f64, cal: &LengthCal) {
        let Some(count) = self.last_count else {
            return;
        };
        let half = 0.5 / cal.counts_per_m;
        let at = match stop {
            Stop::Weight => half,
            Stop::Counterweight => lbar_m - half,
        };
        self.reference_count(count, at, cal);
    }

    /// Ties `count` to the length `at_m` (m), the centre of its cell (an
    /// index mark's latched count and the mark's length).
    pub fn reference_count(&mut self, count: i32, at_m: f64, cal: &LengthCal) {
        let mut r = *cal;
        r.a_at_zero_m = 0.0;
        r.a_at_zero_m = at_m - convert::length(count, &r);
        self.reference = Some(r);
    }
}

/// The later of two times on a wrapping millisecond clock.
pub fn later(a: u32, b: u32) -> u32 {
    if b.wrapping_sub(a) as i32 > 0 { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::super::hold::GLITCH_HOLD_MS;
    use super::*;

    fn cal() -> LengthCal {
        LengthCal {
            counts_per_m: 1e4,
            zero_count: 1000,
            a_at_zero_m: 0.0,
            direction: -1,
            noise_m: 0.0,
        }
    }

    #[test]
    fn glitches_at_rest_keep_the_count_misses_in_motion_lose_it() {
        let mut t = LengthTrack::new(cal());
        let travel = (0.5, 1e-3);
        t.update(0, 0, 0, travel);
        t.update(0, 0, 100, travel);
        assert!((t.length().unwrap() - (0.1 - 0.5e-4)).abs() < 1e-15);
        t.update(0, 2, 101, travel);
        assert!(t.fault() && t.referenced(), "a glitch at rest");
        t.update(0, 2, 101 + GLITCH_HOLD_MS, travel);
        assert!(!t.fault() && t.since_ms() == 101 + GLITCH_HOLD_MS);
        // Running: counts change, and an invalid transition loses the count.
        for i in 1..10 {
            t.update(-i, 2, 700 + i as u32, travel);
            assert!(t.moving(700 + i as u32));
        }
        t.update(-12, 3, 711, travel);
        assert!(!t.referenced() && t.length().is_none() && !t.fault());
        // Referenced again at the weight's end stop: its first cell.
        t.reference_at(Stop::Weight, 0.5, &cal());
        assert!((t.length().unwrap() - 0.5e-4).abs() < 1e-15);
        t.update(-13, 3, 800, travel);
        assert!(
            (t.length().unwrap() - 1.5e-4).abs() < 1e-15,
            "one count further in"
        );
    }

    #[test]
    fn a_count_off_the_travel_is_wrong() {
        let mut t = LengthTrack::new(cal());
        t.update(1000 + 10, 0, 0, (0.5, 1e-3));
        assert!(!t.referenced(), "a = -1 mm is beyond the margin");
        t.reference_at(Stop::Counterweight, 0.5, &cal());
        assert!((t.length().unwrap() - (0.5 - 0.5e-4)).abs() < 1e-15);
    }
}
