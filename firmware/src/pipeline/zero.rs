//! Zero and tare: the part of the pipeline's state that a user sets with a
//! command and expects to find again after a restart.

/// Zero and tare of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZeroTare {
    /// The gross weight that reads as zero (N).
    pub zero_n: f64,
    /// The tare, on top of the zero (N); 0 when untared.
    pub tare_n: f64,
    /// Whether a Zero command has set `zero_n`.
    pub zeroed: bool,
    /// Whether a Tare command is in force (`tare_n` may then be 0).
    pub tared: bool,
}

/// Encoded size of a [`ZeroTare`] (bytes).
pub const ZERO_TARE_BYTES: usize = 8 + 8 + 1;

impl ZeroTare {
    /// Writes the record (little-endian) into `out`; returns the length, or
    /// `None` if `out` is shorter than [`ZERO_TARE_BYTES`].
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let out = out.get_mut(..ZERO_TARE_BYTES)?;
        out[..8].copy_from_slice(&self.zero_n.to_le_bytes());
        out[8..16].copy_from_slice(&self.tare_n.to_le_bytes());
        // Flags: bit 0 zeroed, bit 1 tared.
        out[16] = u8::from(self.zeroed) | u8::from(self.tared) << 1;
        Some(ZERO_TARE_BYTES)
    }

    /// Reads a record written by [`ZeroTare::encode`]; `None` for a wrong
    /// length, a non-finite value or an unknown flag bit.
    pub fn decode(b: &[u8]) -> Option<ZeroTare> {
        if b.len() != ZERO_TARE_BYTES {
            return None;
        }
        let f = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[i..i + 8]);
            f64::from_le_bytes(w)
        };
        if b[16] > 3 {
            return None;
        }
        let z = ZeroTare {
            zero_n: f(0),
            tare_n: f(8),
            zeroed: b[16] & 1 != 0,
            tared: b[16] & 2 != 0,
        };
        (z.zero_n.is_finite() && z.tare_n.is_finite()).then_some(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_rejects_bad_records() {
        let z = ZeroTare {
            zero_n: -0.012_5,
            tare_n: 1.75,
            zeroed: true,
            tared: true,
        };
        let mut b = [0u8; 32];
        assert_eq!(z.encode(&mut b), Some(ZERO_TARE_BYTES));
        assert_eq!(ZeroTare::decode(&b[..ZERO_TARE_BYTES]), Some(z));
        assert_eq!(z.encode(&mut b[..16]), None);
        assert_eq!(ZeroTare::decode(&b[..16]), None);
        let mut bad = b;
        bad[16] = 4;
        assert_eq!(ZeroTare::decode(&bad[..ZERO_TARE_BYTES]), None);
        let mut nan = b;
        nan[..8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(ZeroTare::decode(&nan[..ZERO_TARE_BYTES]), None);
    }
}
