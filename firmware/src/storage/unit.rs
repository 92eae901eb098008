//! The log's 16-byte units. Each ends with the CRC-32 of its first 12
//! bytes, so a unit a power cut left half written reads as bad, never as
//! a value:
//!
//! * sector header: `[magic u32][format u8 = 5][0xFF; 3][seq u32][crc]`;
//! * value: `[0x56 'V'][id u8][0xFF; 2][value f64][crc]`;
//! * commit: `[0x43 'C'][0xFF][count u16][0xFF; 8][crc]`: the `count`
//!   value units just before it form one batch, applied whole or not at
//!   all.

/// Bytes per unit (any flash write size up to 16 divides it).
pub const UNIT: usize = 16;
/// The magic word of a log sector.
pub const MAGIC: u32 = 0xE1A5_106C;
/// The record format the log is (formats 1 to 4 are the two-slot records
/// of `crate::legacy`).
pub const FORMAT: u8 = 5;
const VALUE: u8 = 0x56;
const COMMIT: u8 = 0x43;

/// What a unit holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unit {
    /// Never written.
    Erased,
    /// A sector header of this sequence number.
    Header(u32),
    /// An item's value.
    Value(u8, f64),
    /// The end of a batch of this many values.
    Commit(u16),
    /// Something else: a write cut short, or flash that lost bits.
    Bad,
}

fn seal(mut u: [u8; UNIT]) -> [u8; UNIT] {
    let crc = elastica_proto::crc32(&u[..12]);
    u[12..].copy_from_slice(&crc.to_le_bytes());
    u
}

impl Unit {
    /// The bytes of a header, value or commit (`Erased` and `Bad` are
    /// only read).
    pub fn encode(&self) -> [u8; UNIT] {
        let mut u = [0xFF; UNIT];
        match *self {
            Unit::Header(seq) => {
                u[..4].copy_from_slice(&MAGIC.to_le_bytes());
                u[4] = FORMAT;
                u[8..12].copy_from_slice(&seq.to_le_bytes());
            }
            Unit::Value(id, v) => {
                u[0] = VALUE;
                u[1] = id;
                u[4..12].copy_from_slice(&v.to_le_bytes());
            }
            Unit::Commit(n) => {
                u[0] = COMMIT;
                u[2..4].copy_from_slice(&n.to_le_bytes());
            }
            Unit::Erased | Unit::Bad => return u,
        }
        seal(u)
    }

    /// Reads a unit.
    pub fn decode(u: &[u8; UNIT]) -> Unit {
        if u.iter().all(|&b| b == 0xFF) {
            return Unit::Erased;
        }
        let crc = u32::from_le_bytes([u[12], u[13], u[14], u[15]]);
        if crc != elastica_proto::crc32(&u[..12]) {
            return Unit::Bad;
        }
        let word = |o: usize| u32::from_le_bytes([u[o], u[o + 1], u[o + 2], u[o + 3]]);
        match u[0] {
            VALUE if u[2..4] == [0xFF; 2] => {
                let mut v = [0u8; 8];
                v.copy_from_slice(&u[4..12]);
                Unit::Value(u[1], f64::from_le_bytes(v))
            }
            COMMIT if u[1] == 0xFF && u[4..12] == [0xFF; 8] => {
                Unit::Commit(u16::from_le_bytes([u[2], u[3]]))
            }
            _ if word(0) == MAGIC && u[4] == FORMAT && u[5..8] == [0xFF; 3] => {
                Unit::Header(word(8))
            }
            _ => Unit::Bad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_a_torn_unit_is_bad() {
        for u in [
            Unit::Header(7),
            Unit::Value(3, 0.0987),
            Unit::Value(250, -0.0),
            Unit::Commit(41),
        ] {
            let b = u.encode();
            assert_eq!(Unit::decode(&b), u);
            for cut in 1..UNIT {
                let mut torn = [0xFF; UNIT];
                torn[..cut].copy_from_slice(&b[..cut]);
                assert_eq!(Unit::decode(&torn), Unit::Bad, "{u:?} cut at {cut}");
            }
        }
        assert_eq!(Unit::decode(&[0xFF; UNIT]), Unit::Erased);
        // Golden bytes of the layout.
        assert_eq!(
            Unit::Value(3, 1.0).encode()[..12],
            [0x56, 3, 0xFF, 0xFF, 0, 0, 0, 0, 0, 0, 0xF0, 0x3F]
        );
        assert_eq!(
            Unit::Header(1).encode()[..12],
            [0x6C, 0x10, 0xA5, 0xE1, 5, 0xFF, 0xFF, 0xFF, 1, 0, 0, 0]
        );
    }
}
