//! The configuration layouts of formats 1 to 4, as firmware 0.1 to 0.3
//! wrote them (little-endian). Frozen: read, never written.
//!
//! * 4: 29 f64 in their stored order, six bytes (psi0 bits, psie bits, the
//!   three directions, the display unit), the zero count (i32), the baud
//!   rate (u32) and the homing (u8): [`V4_BYTES`].
//! * 3: firmware 0.3 wrote 26 floats, the six bytes, the zero count and
//!   the baud rate ([`V3_BYTES`]); main then wrote two more layouts under
//!   the same number (26 floats and the homing, then 28 floats with the
//!   spring: [`V3_LATE_BYTES`]).
//! * 2 (firmware 0.2): 25 floats, the six bytes (no unit), the zero count.
//! * 1 (firmware 0.1): see [`decode_v1`].
//!
//! Fields a layout lacks take their defaults.

use crate::pipeline::config::code_rad;
use crate::pipeline::{Config, config::LengthCal};
use elastica_proto::config_key::KEYS;
use elastica_proto::unit::Unit;

/// The f64 fields of formats 2 to 4, in their stored order (a format
/// with fewer floats holds the first ones).
const FLOATS: usize = 29;

/// Encoded size of a format-4 configuration (bytes).
pub const V4_BYTES: usize = 8 * FLOATS + 6 + 4 + 4 + 1;
/// Encoded size of a format-3 configuration as main last wrote it: 28
/// floats (the spring, no index mark), the rest as format 4.
pub const V3_LATE_BYTES: usize = 8 * 28 + 6 + 4 + 4 + 1;
/// Encoded size of a format-3 configuration as firmware 0.3 wrote it.
pub const V3_BYTES: usize = 8 * 26 + 6 + 4 + 4;
/// Encoded size of a format-2 configuration (firmware 0.2).
pub const V2_BYTES: usize = 8 * 25 + 6 + 4;
/// Encoded size of a format-1 configuration (firmware 0.1).
pub const V1_BYTES: usize = 8 * 20 + 6 * 2 + 4;

/// The float fields in their stored order.
fn floats(c: &mut Config) -> [&mut f64; FLOATS] {
    [
        &mut c.alpha_rad,
        &mut c.p1_n,
        &mut c.b_nm2,
        &mut c.lbar_m,
        &mut c.l_star_m,
        &mut c.b_rel_sigma,
        &mut c.psi0.offset_rad,
        &mut c.psi0.noise_rad,
        &mut c.psi0.offset_sigma_rad,
        &mut c.psie.offset_rad,
        &mut c.psie.noise_rad,
        &mut c.psie.offset_sigma_rad,
        &mut c.quad.counts_per_m,
        &mut c.quad.a_at_zero_m,
        &mut c.quad.noise_m,
        &mut c.scale_interval_n,
        &mut c.capacity_n,
        &mut c.stable_band_e,
        &mut c.stable_window_s,
        &mut c.filter_s,
        &mut c.max_chi2,
        &mut c.max_friction_n,
        &mut c.end_margin_m,
        &mut c.zero_tracking_band_e,
        &mut c.zero_tracking_gain,
        &mut c.gravity_mps2,
        &mut c.spring_n_per_m,
        &mut c.spring_rest_m,
        &mut c.index_a_m,
    ]
}

/// Reads a format-4 configuration; `None` for a wrong length or a value
/// `Config::validate` refuses.
pub fn decode_v4(b: &[u8]) -> Option<Config> {
    (b.len() == V4_BYTES).then(|| decode_floats(b, FLOATS))?
}

/// Reads a format-3 configuration in any of its layouts, told apart by
/// length.
pub fn decode_v3(b: &[u8]) -> Option<Config> {
    match b.len() {
        n if n == V3_BYTES || n == V3_BYTES + 1 => decode_floats(b, 26),
        V3_LATE_BYTES => decode_floats(b, 28),
        _ => None,
    }
}

/// Reads a format-2 configuration (firmware 0.2).
pub fn decode_v2(b: &[u8]) -> Option<Config> {
    (b.len() == V2_BYTES).then(|| decode_floats(b, 25))?
}

/// The layout of formats 2 to 4: `n` floats, the six bytes, the zero
/// count, then (from 26 floats on) the baud rate and (where `b` holds it)
/// the homing.
fn decode_floats(b: &[u8], n: usize) -> Option<Config> {
    let mut c = Config::default();
    for (chunk, v) in b.chunks_exact(8).take(n).zip(floats(&mut c)) {
        *v = f64::from_le_bytes(chunk.try_into().ok()?);
    }
    let o = 8 * n;
    let bytes = b.get(o..o + 10)?;
    c.psi0.bits = bytes[0];
    c.psie.bits = bytes[1];
    c.psi0.direction = bytes[2] as i8;
    c.psie.direction = bytes[3] as i8;
    c.quad.direction = bytes[4] as i8;
    c.quad.zero_count = i32::from_le_bytes(bytes[6..10].try_into().ok()?);
    if n >= 26 {
        c.display_unit = Unit::from_code(bytes[5])?;
        c.baud = u32::from_le_bytes(b.get(o + 10..o + 14)?.try_into().ok()?);
        if let Some(h) = b.get(o + 14) {
            c.homing = *h;
        }
    }
    checked(c)
}

/// Reads a format-1 configuration (firmware 0.1): its calibration is
/// kept (the standard deviations, which included the quantisation then,
/// become the noise beside it); the timing of the filters and the
/// stability window, counted in samples then, take today's defaults.
pub fn decode_v1(b: &[u8]) -> Option<Config> {
    if b.len() != V1_BYTES {
        return None;
    }
    let f = |i: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&b[8 * i..8 * i + 8]);
        f64::from_le_bytes(w)
    };
    let o = 160;
    let mut c = Config {
        alpha_rad: f(0),
        p1_n: f(1),
        b_nm2: f(2),
        lbar_m: f(3),
        l_star_m: f(4),
        scale_interval_n: f(12),
        max_chi2: f(14),
        max_friction_n: f(15),
        end_margin_m: f(16),
        zero_tracking_band_e: f(18),
        zero_tracking_gain: f(19),
        ..Config::default()
    };
    let noise =
        |sigma: f64, quantum: f64| libm::sqrt((sigma * sigma - quantum * quantum / 12.0).max(0.0));
    for (cal, off, sd, bits, dir) in [
        (&mut c.psi0, f(5), f(6), b[o + 6], b[o + 8]),
        (&mut c.psie, f(7), f(8), b[o + 7], b[o + 9]),
    ] {
        cal.bits = bits;
        cal.offset_rad = off;
        cal.direction = dir as i8;
        cal.noise_rad = noise(sd, code_rad(bits));
    }
    c.quad = LengthCal {
        counts_per_m: f(9),
        zero_count: i32::from_le_bytes([b[o + 12], b[o + 13], b[o + 14], b[o + 15]]),
        a_at_zero_m: f(10),
        direction: i16::from_le_bytes([b[o + 10], b[o + 11]]) as i8,
        noise_m: noise(f(11), 1.0 / f(9)),
    };
    checked(c)
}

/// A decoded configuration as this firmware takes it: a setting out of
/// its domain (a value this firmware no longer offers, as 1200 baud) at
/// its default, the calibration as it was; `None` when it does not
/// validate then (a calibration value out of its domain, a NaN B).
fn checked(mut c: Config) -> Option<Config> {
    for k in KEYS.iter().filter(|k| !k.calibration) {
        if !c.get_key(k.id).is_some_and(|v| k.accepts(v)) {
            let _ = c.set_key(k.id, k.default);
        }
    }
    c.validate().ok().map(|_| c)
}
