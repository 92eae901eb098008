//! The status word of a measurement (`Measurement.status`,
//! `StatusReply.flags`): a range state in bits 1-2 and independent flags,
//! each with what a user should do about it. The firmware sets these bits
//! and the host names them from this one table.
//!
//! # The rules the instrument keeps
//! [`is_consistent`] checks them; the conformance suite and the
//! firmware's property tests hold every emitted word to them:
//! * the range state is one of in range, under range, over range (bits 1
//!   and 2 are never set together);
//! * out of range, and uncalibrated, there is no weight ([`NO_WEIGHT`]);
//! * [`STABLE`] only in range, with a weight, and with none of
//!   [`FAULT_PSIE`], [`FAULT_A_EQ`], [`UNREFERENCED`], [`INCONSISTENT`],
//!   [`SLIDING`];
//! * in range, [`NO_WEIGHT`] comes with one of [`FAULT_PSIE`],
//!   [`FAULT_A_EQ`], [`UNREFERENCED`], [`INCONSISTENT`], [`UNCALIBRATED`]
//!   saying why, or
//!   alone while the instrument starts (no right-tip reading yet, or its
//!   weighing tables being built after start or a configuration change).
//!
//! Every other combination of flags can occur; what to do about one is
//! what its flags say, in the order of [`FLAGS`].

/// The reading is stable: settled within the stability band for the
/// stability window, no sensor it needs faulty, the rod at rest.
pub const STABLE: u16 = 1 << 0;
/// Under range: the weight is below what the scale can read (the
/// counterweight has pulled the rod out, or the right tip is below its
/// balancing range).
pub const UNDER_RANGE: u16 = 1 << 1;
/// Over range: the weight is above the capacity (or the right tip beyond
/// its range).
pub const OVER_RANGE: u16 = 1 << 2;
/// The left-tip encoder is faulty (invalid, frozen or glitching): the
/// weight comes from the right tip and the sliding length alone.
pub const FAULT_PSI0: u16 = 1 << 3;
/// The right-tip encoder is faulty: no weight.
pub const FAULT_PSIE: u16 = 1 << 4;
/// The sliding-length encoder is glitching (invalid transitions): no
/// weight until it has been quiet for half a second.
pub const FAULT_A_EQ: u16 = 1 << 5;
/// The readings disagree beyond their uncertainty (chi-square above its
/// limit, or the sleeve would hold more than its friction can): the weight
/// is shown but not trusted.
pub const INCONSISTENT: u16 = 1 << 6;
/// A zero has been set.
pub const ZEROED: u16 = 1 << 7;
/// A tare is in force.
pub const TARED: u16 = 1 << 8;
/// The rod rests at (or within the end margin of) an end stop.
pub const END_STOP: u16 = 1 << 9;
/// The rod is sliding in the sleeve (the length count changed within the
/// last 50 ms).
pub const SLIDING: u16 = 1 << 10;
/// The sliding length is not referenced: not homed since the instrument
/// started (when its configuration asks for homing), or counts were lost
/// while the rod ran (or the count left the travel). No weight until it is
/// homed (`Home` with the rod against the home stop, or the end-stop
/// switch) or the rod has rested against the weight's end stop, where the
/// count is referenced again.
pub const UNREFERENCED: u16 = 1 << 11;
/// No weight is given: the measurement's weight and sigma are 0 and mean
/// nothing.
pub const NO_WEIGHT: u16 = 1 << 12;
/// A stored record is damaged: the last good configuration (or the
/// defaults, if there was none) is in force.
pub const STORE_DAMAGED: u16 = 1 << 13;
/// The sleeve holds the rod with more than 80 % of its breakaway friction
/// (`max_friction_n`): a knock or a little more weight sets it running to
/// an end stop. The weight is still good.
pub const NEAR_BREAKAWAY: u16 = 1 << 14;
/// The instrument is not calibrated: the stored record lacks a
/// calibration key (a record of a firmware that did not know it, or one
/// written in part), so no weight is given rather than one from a default
/// B, offset or geometry. Setting the missing keys (`elastica calibrate`,
/// `elastica config push`) ends it.
pub const UNCALIBRATED: u16 = 1 << 15;

/// One bit of the status word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flag {
    /// The bit.
    pub bit: u16,
    /// Its name (as the host prints it and logs it).
    pub name: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// What the user should do.
    pub action: &'static str,
}

/// Every bit, most urgent first (the order in which their actions apply).
pub const FLAGS: [Flag; 16] = [
    Flag {
        bit: UNCALIBRATED,
        name: "uncalibrated",
        meaning: "the stored record lacks a calibration key: no weight",
        action: "calibrate (elastica calibrate) or push a whole configuration (elastica config push)",
    },
    Flag {
        bit: OVER_RANGE,
        name: "over_range",
        meaning: "above the capacity: no weight",
        action: "remove weight",
    },
    Flag {
        bit: UNDER_RANGE,
        name: "under_range",
        meaning: "below the measuring range (the counterweight wins): no weight",
        action: "add weight or lighten the counterweight, then re-centre the rod",
    },
    Flag {
        bit: FAULT_PSIE,
        name: "fault_psie",
        meaning: "right-tip encoder invalid, frozen or glitching: no weight",
        action: "check the right-tip encoder and its cable",
    },
    Flag {
        bit: FAULT_A_EQ,
        name: "fault_a_eq",
        meaning: "sliding-length encoder glitching: no weight",
        action: "check the length encoder and its cable; the weight returns when it is quiet",
    },
    Flag {
        bit: UNREFERENCED,
        name: "unreferenced",
        meaning: "sliding length not referenced (not homed since start, or counts missed while the rod ran): no weight",
        action: "home it: push the rod against its home stop and run elastica home (or let it rest against the weight's end stop; with an index mark stored, slide the rod over the mark)",
    },
    Flag {
        bit: SLIDING,
        name: "sliding",
        meaning: "the rod is sliding in the sleeve",
        action: "wait for it to stop",
    },
    Flag {
        bit: INCONSISTENT,
        name: "inconsistent",
        meaning: "the readings disagree beyond their uncertainty: weight not trusted",
        action: "check the encoders and the calibration",
    },
    Flag {
        bit: FAULT_PSI0,
        name: "fault_psi0",
        meaning: "left-tip encoder invalid, frozen or glitching: weight from the right tip and the length alone",
        action: "check the left-tip encoder and its cable",
    },
    Flag {
        bit: STORE_DAMAGED,
        name: "store_damaged",
        meaning: "a stored record is damaged: the last good configuration (or the defaults) is in force",
        action: "check the configuration (elastica config pull) and store it again",
    },
    Flag {
        bit: NEAR_BREAKAWAY,
        name: "near_breakaway",
        meaning: "the sleeve holds the rod with over 80 % of its breakaway friction: it may run to an end stop",
        action: "slide the rod toward its balance (elastica monitor shows where) before it runs",
    },
    Flag {
        bit: END_STOP,
        name: "end_stop",
        meaning: "the rod rests at an end stop",
        action: "re-centre the rod by hand for the best reading",
    },
    Flag {
        bit: NO_WEIGHT,
        name: "no_weight",
        meaning: "no weight is given (its value and sigma are 0)",
        action: "see the other flags",
    },
    Flag {
        bit: STABLE,
        name: "stable",
        meaning: "the weight has settled and may be recorded, zeroed or tared",
        action: "read it",
    },
    Flag {
        bit: ZEROED,
        name: "zeroed",
        meaning: "a zero is set",
        action: "none",
    },
    Flag {
        bit: TARED,
        name: "tared",
        meaning: "a tare is in force: the weight is net of it",
        action: "none",
    },
];

/// Bits that rule out [`STABLE`].
pub const NOT_STABLE: u16 = UNDER_RANGE
    | OVER_RANGE
    | FAULT_PSIE
    | FAULT_A_EQ
    | UNREFERENCED
    | INCONSISTENT
    | SLIDING
    | NO_WEIGHT
    | UNCALIBRATED;

/// Every bit the instrument defines.
pub const ALL: u16 = u16::MAX;

/// Whether a status word keeps the rules of the module docs.
pub fn is_consistent(s: u16) -> bool {
    let out_of_range = s & (UNDER_RANGE | OVER_RANGE) != 0;
    // Every bit of the word is defined (ALL is all sixteen).
    s & (UNDER_RANGE | OVER_RANGE) != UNDER_RANGE | OVER_RANGE
        && (!out_of_range || s & NO_WEIGHT != 0)
        && (s & STABLE == 0 || s & NOT_STABLE == 0)
        && (s & UNCALIBRATED == 0 || s & NO_WEIGHT != 0)
}

/// The names of the set bits, in the order of [`FLAGS`].
pub fn names(s: u16) -> impl Iterator<Item = &'static str> {
    FLAGS.iter().filter(move |f| s & f.bit != 0).map(|f| f.name)
}

/// The most urgent action for a status word: that of its first flag in
/// [`FLAGS`] order that asks for one; for a word with no flag, a reading
/// that is still settling.
pub fn action(s: u16) -> &'static str {
    FLAGS
        .iter()
        .find(|f| s & f.bit != 0 && f.bit & (NO_WEIGHT | ZEROED | TARED) == 0)
        .map_or("wait: the reading is settling", |f| f.action)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bit_is_named_once() {
        let mut seen = 0u16;
        for f in FLAGS {
            assert_eq!(f.bit.count_ones(), 1, "{}", f.name);
            assert_eq!(seen & f.bit, 0, "{} twice", f.name);
            seen |= f.bit;
        }
        assert_eq!(seen, ALL);
    }

    #[test]
    fn the_rules() {
        assert!(is_consistent(STABLE | ZEROED | END_STOP | FAULT_PSI0));
        assert!(is_consistent(0));
        assert!(is_consistent(OVER_RANGE | NO_WEIGHT | SLIDING));
        assert!(!is_consistent(OVER_RANGE), "out of range without NO_WEIGHT");
        assert!(!is_consistent(UNDER_RANGE | OVER_RANGE | NO_WEIGHT));
        assert!(!is_consistent(STABLE | INCONSISTENT));
        assert!(!is_consistent(STABLE | FAULT_PSIE | NO_WEIGHT));
        assert!(is_consistent(NO_WEIGHT | UNREFERENCED | SLIDING));
        assert!(
            !is_consistent(UNCALIBRATED),
            "uncalibrated without NO_WEIGHT"
        );
        assert!(is_consistent(UNCALIBRATED | NO_WEIGHT));
        assert!(is_consistent(STABLE | NEAR_BREAKAWAY));
        assert_eq!(action(STABLE | OVER_RANGE | NO_WEIGHT), "remove weight");
        assert_eq!(action(0), "wait: the reading is settling");
        assert_eq!(
            action(INCONSISTENT | SLIDING),
            "wait for it to stop",
            "a running rod is off the static model; the encoders are not to blame"
        );
        assert_eq!(action(STABLE | ZEROED), "read it");
        assert_eq!(
            names(STABLE | TARED | SLIDING)
                .collect::<heapless_free::Names>()
                .0,
            ["sliding", "stable", "tared"]
        );
    }

    /// A tiny collector without allocation (the crate is no_std).
    mod heapless_free {
        pub struct Names(pub [&'static str; 3]);
        impl FromIterator<&'static str> for Names {
            fn from_iter<I: IntoIterator<Item = &'static str>>(it: I) -> Self {
                let mut n = [""; 3];
                for (slot, s) in n.iter_mut().zip(it) {
                    *slot = s;
                }
                Names(n)
            }
        }
    }
}
