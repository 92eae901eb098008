//! The status of a measurement: the wire's status word (its bits, their
//! meaning and the rules between them are `elastica_proto::status`'s).

use elastica_proto::status as bits;

/// A status word.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Status(pub u16);

impl Status {
    /// [`bits::STABLE`].
    pub const STABLE: u16 = bits::STABLE;
    /// [`bits::UNDER_RANGE`].
    pub const UNDER_RANGE: u16 = bits::UNDER_RANGE;
    /// [`bits::OVER_RANGE`].
    pub const OVER_RANGE: u16 = bits::OVER_RANGE;
    /// [`bits::FAULT_PSI0`].
    pub const FAULT_PSI0: u16 = bits::FAULT_PSI0;
    /// [`bits::FAULT_PSIE`].
    pub const FAULT_PSIE: u16 = bits::FAULT_PSIE;
    /// [`bits::FAULT_A_EQ`].
    pub const FAULT_A_EQ: u16 = bits::FAULT_A_EQ;
    /// [`bits::INCONSISTENT`].
    pub const INCONSISTENT: u16 = bits::INCONSISTENT;
    /// [`bits::ZEROED`].
    pub const ZEROED: u16 = bits::ZEROED;
    /// [`bits::TARED`].
    pub const TARED: u16 = bits::TARED;
    /// [`bits::END_STOP`].
    pub const END_STOP: u16 = bits::END_STOP;
    /// [`bits::SLIDING`].
    pub const SLIDING: u16 = bits::SLIDING;
    /// [`bits::UNREFERENCED`].
    pub const UNREFERENCED: u16 = bits::UNREFERENCED;
    /// [`bits::NO_WEIGHT`].
    pub const NO_WEIGHT: u16 = bits::NO_WEIGHT;
    /// [`bits::STORE_DAMAGED`].
    pub const STORE_DAMAGED: u16 = bits::STORE_DAMAGED;
    /// [`bits::NEAR_BREAKAWAY`].
    pub const NEAR_BREAKAWAY: u16 = bits::NEAR_BREAKAWAY;
    /// [`bits::UNCALIBRATED`].
    pub const UNCALIBRATED: u16 = bits::UNCALIBRATED;

    /// Whether `bit` is set.
    pub fn has(self, bit: u16) -> bool {
        self.0 & bit != 0
    }

    /// Sets `bit`.
    pub fn set(&mut self, bit: u16) {
        self.0 |= bit;
    }

    /// Sets `bit` when `on`.
    pub fn set_if(&mut self, bit: u16, on: bool) {
        if on {
            self.0 |= bit;
        }
    }

    /// The range state.
    pub fn range(self) -> Range {
        if self.has(Self::OVER_RANGE) {
            Range::Over
        } else if self.has(Self::UNDER_RANGE) {
            Range::Under
        } else {
            Range::In
        }
    }

    /// Whether the word keeps the rules of `elastica_proto::status`.
    pub fn is_consistent(self) -> bool {
        bits::is_consistent(self.0)
    }
}

/// The range state of a reading: exactly one holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Inside the measuring range (or not known to be outside it).
    In,
    /// Below it.
    Under,
    /// Above it.
    Over,
}

impl Range {
    /// Its bits in the status word.
    pub fn bits(self) -> u16 {
        match self {
            Range::In => 0,
            Range::Under => Status::UNDER_RANGE,
            Range::Over => Status::OVER_RANGE,
        }
    }
}
