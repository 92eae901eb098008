//! The stored record: the configuration followed by the zero and tare,
//! in each format the firmware has written (older ones are read to
//! migrate them; a record of the configuration alone still loads).

use crate::pipeline::config::{
    CONFIG_BYTES, CONFIG_FORMAT, CONFIG_V1_BYTES, CONFIG_V2_BYTES, CONFIG_V3_BYTES,
    CONFIG_V3_LATE_BYTES,
};
use crate::pipeline::zero::ZERO_TARE_BYTES;
use crate::pipeline::{Config, ZeroTare};

/// Largest record (bytes).
pub const RECORD_BYTES: usize = CONFIG_BYTES + ZERO_TARE_BYTES;

// The store must hold the largest record.
const _: () = assert!(RECORD_BYTES <= crate::storage::MAX_PAYLOAD);

/// Writes the record in the current format ([`CONFIG_FORMAT`]) into
/// `out`; its length, or `None` if `out` is too short.
pub fn encode(c: &Config, z: &ZeroTare, out: &mut [u8]) -> Option<usize> {
    let (head, tail) = out.get_mut(..RECORD_BYTES)?.split_at_mut(CONFIG_BYTES);
    c.encode(head)?;
    z.encode(tail)?;
    Some(RECORD_BYTES)
}

/// Reads a record of `format`: the configuration (validated) and, if the
/// record holds a valid one, the zero and tare. `None` for an unknown
/// format, a wrong length or a configuration out of its domain.
pub fn decode(format: u16, b: &[u8]) -> Option<(Config, Option<ZeroTare>)> {
    let (n, config) = match format {
        1 => (
            CONFIG_V1_BYTES,
            Config::decode_v1 as fn(&[u8]) -> Option<Config>,
        ),
        2 => (
            CONFIG_V2_BYTES,
            Config::decode_v2 as fn(&[u8]) -> Option<Config>,
        ),
        3 => (
            v3_config_bytes(b.len())?,
            Config::decode_v3 as fn(&[u8]) -> Option<Config>,
        ),
        CONFIG_FORMAT => (CONFIG_BYTES, Config::decode as fn(&[u8]) -> Option<Config>),
        _ => return None,
    };
    let c = config(b.get(..n)?)?;
    let rest = &b[n..];
    let z = if rest.is_empty() {
        None
    } else {
        Some(ZeroTare::decode(rest)?)
    };
    Some((c, z))
}

/// The configuration's share of a format-3 record of `len` bytes. Every
/// firmware that wrote format 3 wrote the zero and tare after it, so a
/// length that fits a layout with them is read so (firmware 0.3's 239
/// bytes are its configuration and the zero and tare, not today's
/// configuration alone).
fn v3_config_bytes(len: usize) -> Option<usize> {
    let layouts = [CONFIG_V3_BYTES, CONFIG_V3_BYTES + 1, CONFIG_V3_LATE_BYTES];
    layouts
        .iter()
        .find(|&&n| n + ZERO_TARE_BYTES == len)
        .or_else(|| layouts.iter().find(|&&n| n == len))
        .copied()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn zeroed_and_tared() -> ZeroTare {
        ZeroTare {
            zero_n: 6.01,
            tare_n: 0.5,
            zeroed: true,
            tared: true,
        }
    }

    #[test]
    fn round_trips_and_refuses_what_it_cannot_read() {
        let c = Config {
            b_nm2: 0.0987,
            ..Config::default()
        };
        let z = zeroed_and_tared();
        let mut b = [0u8; RECORD_BYTES];
        assert_eq!(encode(&c, &z, &mut b), Some(RECORD_BYTES));
        assert_eq!(decode(CONFIG_FORMAT, &b), Some((c, Some(z))));
        assert_eq!(decode(CONFIG_FORMAT, &b[..CONFIG_BYTES]), Some((c, None)));
        assert_eq!(
            decode(CONFIG_FORMAT, &b[..CONFIG_BYTES + 3]),
            None,
            "a torn zero"
        );
        assert_eq!(decode(9, &b), None);
        assert_eq!(decode(1, &b), None, "not a format-1 layout");
        assert_eq!(encode(&c, &z, &mut b[..10]), None);
    }

    /// Format 3's later layouts: with the spring (written as format 3
    /// before the number was bumped) and with the homing but no spring; a
    /// length of none of them is refused.
    #[test]
    fn format_3_in_every_layout_main_wrote() {
        let c = Config {
            b_nm2: 0.0987,
            homing: 1,
            spring_n_per_m: 150.0,
            ..Config::default()
        };
        let z = zeroed_and_tared();
        let mut b = [0u8; RECORD_BYTES];
        encode(&c, &z, &mut b).unwrap();
        // Today's record with only its first `floats` floats (26 or 28).
        let layout = |floats: usize| {
            let mut v = std::vec::Vec::new();
            v.extend_from_slice(&b[..8 * floats]);
            v.extend_from_slice(&b[8 * 29..CONFIG_BYTES]);
            v.extend_from_slice(&b[CONFIG_BYTES..]);
            v
        };
        let late = layout(28);
        assert_eq!(late.len(), CONFIG_V3_LATE_BYTES + ZERO_TARE_BYTES);
        assert_eq!(decode(3, &late), Some((c, Some(z))), "with the spring");
        let homing = layout(26);
        assert_eq!(homing.len(), CONFIG_V3_BYTES + 1 + ZERO_TARE_BYTES);
        let want = Config {
            spring_n_per_m: 0.0,
            ..c
        };
        assert_eq!(decode(3, &homing), Some((want, Some(z))));
        assert_eq!(decode(3, &b), None, "today's layout is format 4");
        assert_eq!(decode(3, &b[..CONFIG_BYTES + 3]), None, "a torn zero");
        assert_eq!(decode(3, &b[..100]), None);
    }
}
