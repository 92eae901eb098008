//! The lockstep feed: recorded sensor samples and host bytes, one record
//! per 1 kHz tick, that a host hands an emulated board one at a time (the
//! board asks for each, over semihosting), so that the simulator runs on
//! the host and the emulated CPU runs only the firmware, as on a
//! hardware-in-the-loop rig. `elastica-tests`' `feed` binary writes it;
//! `boards/qemu-an386` reads it (its `ticks` counter and its 1 kHz image).
//!
//! Layout, little-endian throughout:
//!
//! * the header: [`MAGIC`] (8 bytes), then a `u16` count of configuration
//!   items and that many items of [`ITEM_LEN`] bytes (`u8` key id of
//!   `elastica_proto::config_key`, `f64` value): the instrument's factory
//!   configuration, over the defaults;
//! * then records of [`RECORD_LEN`] bytes ([`Tick`]), each followed by its
//!   `n_bytes` (at most [`MAX_BYTES`]) bytes from the host, delivered
//!   before that tick's sample.

use crate::pipeline::{AngleSample, Config, RawSample};

/// The feed's first bytes (version 1).
pub const MAGIC: [u8; 8] = *b"ELFEED\x01\n";
/// Bytes of the header before its items.
pub const HEADER_LEN: usize = 10;
/// Bytes of one configuration item.
pub const ITEM_LEN: usize = 9;
/// Bytes of one tick's record, before its host bytes.
pub const RECORD_LEN: usize = 24;
/// Most host bytes with one tick.
pub const MAX_BYTES: usize = 256;

/// Flag bits of a record.
const PSI0: u8 = 1 << 0;
const PSI0_VALID: u8 = 1 << 1;
const PSIE: u8 = 1 << 2;
const PSIE_VALID: u8 = 1 << 3;
const HOME: u8 = 1 << 4;
const INDEX: u8 = 1 << 5;
const KNOWN: u8 = (1 << 6) - 1;

/// Why a feed does not read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedError {
    /// Not a feed of this version.
    Magic,
    /// A record with flag bits this version does not know.
    Flags(u8),
    /// More host bytes than [`MAX_BYTES`].
    TooManyBytes(u16),
    /// A configuration item of an unknown key, or a value it refuses.
    Item(u8),
    /// A field the flags say is absent, or the record's padding byte,
    /// holds something other than zeros (each tick has one encoding).
    Unused,
}

/// One tick: when, what the sensors gave, and how many host bytes follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tick {
    /// The tick's time (ms).
    pub t_ms: u32,
    /// The sensors' sample, as a board's drivers give it.
    pub raw: RawSample,
    /// Host bytes following the record (delivered before the sample).
    pub n_bytes: u16,
}

/// The header: the magic and the item count.
pub fn encode_header(n_items: u16) -> [u8; HEADER_LEN] {
    let mut h = [0u8; HEADER_LEN];
    h[..8].copy_from_slice(&MAGIC);
    h[8..].copy_from_slice(&n_items.to_le_bytes());
    h
}

/// The item count of a header.
pub fn decode_header(h: &[u8; HEADER_LEN]) -> Result<u16, FeedError> {
    if h[..8] != MAGIC {
        return Err(FeedError::Magic);
    }
    Ok(u16::from_le_bytes([h[8], h[9]]))
}

/// One configuration item.
pub fn encode_item(key: u8, value: f64) -> [u8; ITEM_LEN] {
    let mut b = [0u8; ITEM_LEN];
    b[0] = key;
    b[1..].copy_from_slice(&value.to_le_bytes());
    b
}

/// Sets one item on `cfg` (the key's own check of its value).
pub fn apply_item(cfg: &mut Config, b: &[u8; ITEM_LEN]) -> Result<(), FeedError> {
    let mut v = [0u8; 8];
    v.copy_from_slice(&b[1..]);
    cfg.set_key(b[0], f64::from_le_bytes(v))
        .ok_or(FeedError::Item(b[0]))
}

/// The items of `cfg` a feed carries: every key of the schema
/// (`elastica_proto::config_key::KEYS`).
pub fn items(cfg: &Config) -> impl Iterator<Item = [u8; ITEM_LEN]> + '_ {
    elastica_proto::config_key::KEYS
        .iter()
        .filter_map(|k| cfg.get_key(k.id).map(|v| encode_item(k.id, v)))
}

/// A tick's record.
pub fn encode_tick(t: &Tick) -> [u8; RECORD_LEN] {
    let r = &t.raw;
    let mut flags = 0;
    let (mut c0, mut ce) = (0u16, 0u16);
    if let Some(s) = r.psi0 {
        flags |= PSI0 | if s.valid { PSI0_VALID } else { 0 };
        c0 = s.code;
    }
    if let Some(s) = r.psie {
        flags |= PSIE | if s.valid { PSIE_VALID } else { 0 };
        ce = s.code;
    }
    flags |= if r.home_switch { HOME } else { 0 };
    flags |= if r.quad_index.is_some() { INDEX } else { 0 };
    let mut b = [0u8; RECORD_LEN];
    b[0..4].copy_from_slice(&t.t_ms.to_le_bytes());
    b[4] = flags;
    b[5..7].copy_from_slice(&c0.to_le_bytes());
    b[7..9].copy_from_slice(&ce.to_le_bytes());
    b[9..13].copy_from_slice(&r.quad_count.to_le_bytes());
    b[13..17].copy_from_slice(&r.quad_invalid.to_le_bytes());
    b[17..21].copy_from_slice(&r.quad_index.unwrap_or(0).to_le_bytes());
    b[21..23].copy_from_slice(&t.n_bytes.to_le_bytes());
    b
}

/// Reads a tick's record.
pub fn decode_tick(b: &[u8; RECORD_LEN]) -> Result<Tick, FeedError> {
    let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    let flags = b[4];
    if flags & !KNOWN != 0 {
        return Err(FeedError::Flags(flags));
    }
    let n_bytes = u16_at(21);
    if n_bytes as usize > MAX_BYTES {
        return Err(FeedError::TooManyBytes(n_bytes));
    }
    // Absent fields are zeros: one encoding per tick.
    let unused = |present: u8, valid: u8, at: usize| {
        flags & present == 0 && (flags & valid != 0 || u16_at(at) != 0)
    };
    if unused(PSI0, PSI0_VALID, 5)
        || unused(PSIE, PSIE_VALID, 7)
        || (flags & INDEX == 0 && u32_at(17) != 0)
        || b[23] != 0
    {
        return Err(FeedError::Unused);
    }
    let angle = |present: u8, valid: u8, code: u16| {
        (flags & present != 0).then_some(AngleSample {
            code,
            valid: flags & valid != 0,
        })
    };
    Ok(Tick {
        t_ms: u32_at(0),
        raw: RawSample {
            psi0: angle(PSI0, PSI0_VALID, u16_at(5)),
            psie: angle(PSIE, PSIE_VALID, u16_at(7)),
            quad_count: u32_at(9) as i32,
            quad_invalid: u32_at(13),
            home_switch: flags & HOME != 0,
            quad_index: (flags & INDEX != 0).then_some(u32_at(17) as i32),
        },
        n_bytes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn angle() -> impl Strategy<Value = Option<AngleSample>> {
        proptest::option::of(
            (any::<u16>(), any::<bool>()).prop_map(|(code, valid)| AngleSample { code, valid }),
        )
    }

    proptest! {
        #[test]
        fn a_tick_reads_back_as_written(
            t_ms in any::<u32>(), psi0 in angle(), psie in angle(),
            quad_count in any::<i32>(), quad_invalid in any::<u32>(), home_switch in any::<bool>(),
            quad_index in proptest::option::of(any::<i32>()), n_bytes in 0u16..=MAX_BYTES as u16,
        ) {
            let t = Tick { t_ms, raw: RawSample { psi0, psie, quad_count, quad_invalid, home_switch, quad_index }, n_bytes };
            prop_assert_eq!(decode_tick(&encode_tick(&t)), Ok(t));
        }

        #[test]
        fn no_record_panics(mut b in proptest::array::uniform24(any::<u8>()), canonical in any::<bool>()) {
            // Half the records with known flags and the last byte zero,
            // so that most of them reach the decoding itself.
            if canonical {
                b[4] &= KNOWN;
                b[23] = 0;
            }
            if let Ok(t) = decode_tick(&b) {
                prop_assert!(t.n_bytes as usize <= MAX_BYTES);
                prop_assert_eq!(encode_tick(&t), b);
            }
        }
    }

    #[test]
    fn the_configuration_travels_whole() {
        let mut c = Config::default();
        c.b_nm2 *= 1.01;
        let mut back = Config::default();
        let mut n = 0;
        for item in items(&c) {
            apply_item(&mut back, &item).unwrap();
            n += 1;
        }
        assert_eq!(back, c);
        assert!(n >= 44, "{n} items");
        assert_eq!(decode_header(&encode_header(n)), Ok(n));
        let mut bad = encode_header(1);
        bad[6] = b'X';
        assert_eq!(decode_header(&bad), Err(FeedError::Magic));
        assert_eq!(
            apply_item(&mut back, &encode_item(250, 1.0)),
            Err(FeedError::Item(250))
        );
    }

    #[test]
    fn unknown_flags_and_long_payloads_are_refused() {
        let t = Tick {
            t_ms: 5,
            raw: RawSample {
                psi0: None,
                psie: None,
                quad_count: 0,
                quad_invalid: 0,
                home_switch: false,
                quad_index: None,
            },
            n_bytes: 3,
        };
        let mut b = encode_tick(&t);
        b[4] |= 0x80;
        assert!(matches!(decode_tick(&b), Err(FeedError::Flags(_))));
        let mut b = encode_tick(&t);
        b[22] = 1;
        assert_eq!(decode_tick(&b), Err(FeedError::TooManyBytes(259)));
        // An absent angle's code, validity or index count, or the last
        // (padding) byte, that is not zero.
        for (at, v) in [
            (5, 1),
            (4, PSI0_VALID),
            (8, 1),
            (4, PSIE_VALID),
            (18, 1),
            (23, 1),
        ] {
            let mut b = encode_tick(&t);
            b[at] |= v;
            assert_eq!(decode_tick(&b), Err(FeedError::Unused), "byte {at}");
        }
    }
}
