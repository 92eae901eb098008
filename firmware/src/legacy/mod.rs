//! The stored formats of earlier firmware, frozen: read forever, never
//! written. Firmware 0.1 to 0.3 kept one record (the configuration in a
//! fixed layout, then the zero and tare) in two slots ([`slots`]); the
//! layouts of formats 1 to 4 are in [`config`]. A start that finds no log
//! (`crate::storage`) reads them, and the first save writes the log into
//! the slot that does not hold the record read, so a cut at any point
//! leaves one of them whole.
//!
//! The golden images of every format are in `firmware/tests/golden/`.

pub mod config;
pub mod slots;

use crate::pipeline::{Config, ZeroTare};

/// Encoded size of a [`ZeroTare`] in these records (bytes): the zero and
/// the tare (f64, N), then a flag byte (bit 0 zeroed, bit 1 tared).
pub const ZERO_TARE_BYTES: usize = 8 + 8 + 1;

/// Reads the zero and tare of a record; `None` for a wrong length, a
/// non-finite value or an unknown flag bit.
pub fn zero_tare(b: &[u8]) -> Option<ZeroTare> {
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
        // Before the adjusted zero was stored: the stored zero is its best
        // value.
        adjusted_n: (b[16] & 1 != 0).then_some(f(0)),
        tracking_n: 0.0,
    };
    (z.zero_n.is_finite() && z.tare_n.is_finite()).then_some(z)
}

/// Reads a record of `format` (1 to 4): the configuration (validated)
/// and, if the record holds a valid one, the zero and tare. `None` for an
/// unknown format, a wrong length or a configuration out of its domain.
pub fn decode(format: u16, b: &[u8]) -> Option<(Config, Option<ZeroTare>)> {
    use config::*;
    type Reader = fn(&[u8]) -> Option<Config>;
    let (n, read): (usize, Reader) = match format {
        1 => (V1_BYTES, decode_v1),
        2 => (V2_BYTES, decode_v2),
        3 => (v3_config_bytes(b.len())?, decode_v3),
        4 => (V4_BYTES, decode_v4),
        _ => return None,
    };
    let c = read(b.get(..n)?)?;
    let rest = &b[n..];
    let z = if rest.is_empty() {
        None
    } else {
        Some(zero_tare(rest)?)
    };
    Some((c, z))
}

/// The configuration's share of a format-3 record of `len` bytes. Every
/// firmware that wrote format 3 wrote the zero and tare after it, so a
/// length that fits a layout with them is read so (firmware 0.3's 239
/// bytes are its configuration and the zero and tare, not the late
/// layout's configuration alone).
fn v3_config_bytes(len: usize) -> Option<usize> {
    use config::{V3_BYTES, V3_LATE_BYTES};
    let layouts = [V3_BYTES, V3_BYTES + 1, V3_LATE_BYTES];
    layouts
        .iter()
        .find(|&&n| n + ZERO_TARE_BYTES == len)
        .or_else(|| layouts.iter().find(|&&n| n == len))
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_and_tare_refuse_bad_records() {
        let mut b = [0u8; ZERO_TARE_BYTES];
        b[..8].copy_from_slice(&(-0.0125f64).to_le_bytes());
        b[8..16].copy_from_slice(&1.75f64.to_le_bytes());
        b[16] = 3;
        let z = zero_tare(&b).unwrap();
        assert_eq!(
            (z.zero_n, z.tare_n, z.zeroed, z.tared),
            (-0.0125, 1.75, true, true)
        );
        assert_eq!(zero_tare(&b[..16]), None);
        let mut bad = b;
        bad[16] = 4;
        assert_eq!(zero_tare(&bad), None);
        let mut nan = b;
        nan[..8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(zero_tare(&nan), None);
        assert_eq!(decode(9, &[0; 300]), None);
        assert_eq!(decode(3, &[0; 100]), None);
    }
}
