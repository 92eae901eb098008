//! The sliding length from the quadrature count: motion, glitches, lost
//! counts, and the reference that maps a count to a length.
//!
//! * **Motion**: the rod slides while its count moves two counts or more
//!   from where it rested (and for [`MOTION_MS`] after that). A count
//!   that dithers between two neighbours (a bench's vibration, a rod
//!   resting on a cell's edge) is no motion: the length is then the mean
//!   of the counts over [`DITHER_FILTER_MS`], which lies between them where
//!   the rod does.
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

/// The rod counts as sliding this long after its count last moved (ms).
pub const MOTION_MS: u32 = 50;

/// Counts from the rest that are motion: one count either way is a dither.
pub const MOTION_COUNTS: i32 = 2;

/// Time constant of the mean count at rest (ms).
pub const DITHER_FILTER_MS: f64 = 100.0;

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
    /// The count the rod rests at (motion moves it), and the mean of the
    /// counts since (counts).
    rest: Option<i32>,
    mean: f64,
    last_ms: u32,
    changed_ms: u32,
    /// When the count last changed at all (a dither too).
    stepped_ms: u32,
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
            rest: None,
            mean: 0.0,
            last_ms: 0,
            changed_ms: 0,
            stepped_ms: 0,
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
        match self.rest {
            Some(r) if (i64::from(count) - i64::from(r)).abs() >= i64::from(MOTION_COUNTS) => {
                self.changed_ms = t_ms;
                self.rest = Some(count);
                self.mean = f64::from(count);
            }
            Some(r) => {
                // The mean of the counts in time: the one before held since
                // the last update, the new one from now on.
                let dt = f64::from(t_ms.wrapping_sub(self.last_ms).min(1000));
                let k = (dt / DITHER_FILTER_MS).min(1.0);
                let held = f64::from(self.last_count.unwrap_or(count));
                if held != self.mean {
                    self.mean += k * (held - self.mean);
                    // Within a thousandth of a count: there.
                    if (held - self.mean).abs() < 1e-3 {
                        self.mean = held;
                    }
                }
                // Settled most of a count away (a rod that crept one count
                // and stays): it rests there now.
                if (self.mean - f64::from(r)).abs() > 0.75 {
                    self.rest = Some(libm::round(self.mean) as i32);
                }
            }
            // The first count is no motion.
            None => {
                self.changed_ms = t_ms.wrapping_sub(MOTION_MS);
                self.rest = Some(count);
                self.mean = f64::from(count);
            }
        }
        if self.last_count != Some(count) {
            self.stepped_ms = t_ms;
        }
        self.last_ms = t_ms;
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

    /// How long (ms) the count has not changed at all, not even by the one
    /// count of a dither: what referencing it at a stop needs.
    pub fn still_ms(&self, t_ms: u32) -> u32 {
        t_ms.wrapping_sub(self.stepped_ms)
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

    /// The length at rest (m): the centre of the cell of the mean count
    /// since the rod came to rest (the latest count's, unless it dithers),
    /// or `None` while unreferenced.
    pub fn length(&self) -> Option<f64> {
        self.last_count?;
        let r = self.reference.as_ref()?;
        Some(convert::length_of_mean(self.mean, r))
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
    fn a_one_count_dither_is_no_motion_and_two_counts_are() {
        let c = LengthCal {
            direction: 1,
            ..cal()
        };
        let mut t = LengthTrack::new(c);
        let travel = (0.5, 1e-3);
        // The count dithers between 1500 and 1501 (a vibrating bench).
        for ms in 0..2000u32 {
            t.update(1500 + ((ms / 7) % 2) as i32, 0, ms, travel);
            assert!(ms < MOTION_MS || !t.moving(ms), "dither at {ms} ms");
        }
        // Its length lies between the two cells' centres, about where the
        // rod is: the edge between them.
        let edge = convert::length(1500, &c) + 0.5e-4;
        assert!(
            (t.length().unwrap() - edge).abs() < 0.2e-4,
            "{:?}",
            t.length()
        );
        assert!(t.since_ms() < MOTION_MS);
        // Two counts from the rest: motion.
        t.update(1502, 0, 2000, travel);
        assert!(t.moving(2000) && t.since_ms() == 2000);
        // A creep of one count that stays: no motion, and the length
        // follows it within a few time constants.
        for ms in 2001..3000u32 {
            t.update(1503, 0, ms, travel);
            assert!(!t.moving(ms + MOTION_MS));
        }
        assert!((t.length().unwrap() - convert::length(1503, &c)).abs() < 1e-8);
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
        // Running: counts change (motion from the second count on), and an
        // invalid transition loses the count.
        for i in 1..10 {
            t.update(-i, 2, 700 + i as u32, travel);
            assert_eq!(t.moving(700 + i as u32), i >= 2, "count {i}");
        }
        t.update(-12, 3, 711, travel);
        assert!(!t.referenced() && t.length().is_none() && !t.fault());
        // Referenced again at the weight's end stop: its first cell.
        t.reference_at(Stop::Weight, 0.5, &cal());
        assert!((t.length().unwrap() - 0.5e-4).abs() < 1e-15);
        // One count further in, held: the length follows it (a single
        // count enters the mean in time, as a dither does).
        t.update(-13, 3, 800, travel);
        t.update(-13, 3, 900, travel);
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
