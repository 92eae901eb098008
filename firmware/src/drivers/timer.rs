//! A board's hardware encoder timer (embedded-hal 1.0 has no QEI trait),
//! and the extension of its 16-bit counter to 32 bits.

/// A timer counting quadrature edges in hardware.
pub trait EncoderTimer {
    /// Error of reading the counter.
    type Error;
    /// The raw counter, wrapping at 16 bits.
    fn count(&mut self) -> Result<u16, Self::Error>;
}

/// Extends a wrapping 16-bit counter to 32 bits; read it at least once per
/// 32,768 counts of travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Extend16 {
    last: u16,
    value: i32,
}

impl Extend16 {
    /// Starts at the counter's present raw value, reading 0.
    pub fn new(raw: u16) -> Self {
        Extend16 {
            last: raw,
            value: 0,
        }
    }

    /// Takes a new raw reading and returns the 32-bit position.
    pub fn update(&mut self, raw: u16) -> i32 {
        let delta = raw.wrapping_sub(self.last) as i16;
        self.last = raw;
        self.value = self.value.wrapping_add(delta as i32);
        self.value
    }

    /// The present 32-bit position.
    pub fn value(&self) -> i32 {
        self.value
    }
}
