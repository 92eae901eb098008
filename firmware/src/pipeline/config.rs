//! Configuration and calibration of the instrument (all units in names),
//! its one validation ([`Config::validate`]) and its stored encoding.

use elastica_core::Scale;
use elastica_proto::config_key::BAUD_RATES;
use elastica_proto::unit::{STANDARD_GRAVITY_MPS2, Unit};

/// Calibration of one absolute angle encoder: `psi = dir * code * 2 pi / 2^bits - offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleCal {
    /// Resolution (bits), 8 to 16.
    pub bits: u8,
    /// Zero offset (rad).
    pub offset_rad: f64,
    /// +1 or -1: the sense of rotation.
    pub direction: i8,
    /// Standard deviation of one reading's noise before quantisation
    /// (rad); the pipeline adds the quantisation of `bits` itself.
    pub noise_rad: f64,
    /// Standard uncertainty of `offset_rad` from its calibration (rad): a
    /// systematic error no averaging removes.
    pub offset_sigma_rad: f64,
}

/// Calibration of the sliding-length encoder: `a = a_at_zero + dir (count + 1/2 - zero_count) / counts_per_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthCal {
    /// Counts per metre.
    pub counts_per_m: f64,
    /// The count at the reference position (whose cell centre, half a
    /// count above its edge, is `a_at_zero_m`; see `convert::length`).
    pub zero_count: i32,
    /// a at the reference position (m).
    pub a_at_zero_m: f64,
    /// +1 or -1.
    pub direction: i8,
    /// Standard deviation of a beyond the count's quantisation (play,
    /// the reference's own uncertainty) (m); the pipeline adds the
    /// quantisation of `counts_per_m` itself.
    pub noise_m: f64,
}

/// Everything the pipeline needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Sleeve inclination (rad).
    pub alpha_rad: f64,
    /// Counterweight (N).
    pub p1_n: f64,
    /// Bending stiffness (N m^2).
    pub b_nm2: f64,
    /// Relative standard uncertainty of B: its calibration and the drift
    /// (temperature) the instrument does not track. It enters every
    /// weight's sigma as `b_rel_sigma * |gross|`.
    pub b_rel_sigma: f64,
    /// Free length (m).
    pub lbar_m: f64,
    /// Sleeve length (m).
    pub l_star_m: f64,
    /// Left-tip encoder.
    pub psi0: AngleCal,
    /// Right-tip encoder.
    pub psie: AngleCal,
    /// Sliding-length encoder.
    pub quad: LengthCal,
    /// Scale interval e (N): the resolution a weight is shown in.
    pub scale_interval_n: f64,
    /// Capacity Max (N): a gross weight above Max + 9 e is over range.
    pub capacity_n: f64,
    /// A reading is stable when the filtered weights of the last
    /// `stable_window_s` spread over at most this many e.
    pub stable_band_e: f64,
    /// Stability window (s).
    pub stable_window_s: f64,
    /// Time constant of the angle filters once settled (s); after a
    /// restart they average every sample since it.
    pub filter_s: f64,
    /// Chi-square per degree of freedom above which readings are inconsistent.
    pub max_chi2: f64,
    /// Held axial force above which the sleeve cannot be trusted (N).
    pub max_friction_n: f64,
    /// Distance from either end of the rod reported as an end stop (m).
    pub end_margin_m: f64,
    /// Zero tracking: while stable and within this many e of zero, the zero
    /// follows the reading at `zero_tracking_gain` per sample.
    pub zero_tracking_band_e: f64,
    /// Fraction of the remaining zero error corrected per sample, 0 to 1.
    pub zero_tracking_gain: f64,
    /// Local gravity (m/s^2): a weight shown as a mass is the weight
    /// divided by it.
    pub gravity_mps2: f64,
    /// The unit MT-SICS shows weights in.
    pub display_unit: Unit,
    /// Baud rate of the board's serial line (8N1), taken at start.
    pub baud: u32,
    /// Homing of the sliding length (`elastica_proto::config_key::HOMING`):
    /// 0 none (the count is right from start), 1 at the weight's end stop
    /// (a = 0), 2 at the counterweight's (a = lbar).
    pub homing: u8,
    /// A centring spring's stiffness (N/m), 0 when there is none: its
    /// force `-k (a - a_rest)` is taken off the axial force the sleeve is
    /// said to hold, and it moves the balance.
    pub spring_n_per_m: f64,
    /// The spring's rest length (m).
    pub spring_rest_m: f64,
    /// The sliding length at the length encoder's index mark (m), learned
    /// after homing and stored; negative when none is known
    /// (`elastica_proto::config_key::INDEX_A_M`).
    pub index_a_m: f64,
}

/// A configuration value out of its domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConfigError {
    /// The scale itself (alpha, P1, B, lbar, l*), as core's `Scale` says.
    Scale(elastica_core::Error),
    /// This field is out of its domain.
    Field(&'static str),
}

impl From<elastica_core::Error> for ConfigError {
    fn from(e: elastica_core::Error) -> Self {
        ConfigError::Scale(e)
    }
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::Scale(e) => write!(f, "{e}"),
            ConfigError::Field(n) => write!(f, "{n} is out of its domain"),
        }
    }
}

impl Default for Config {
    /// The reference instrument of the simulator (alpha 30 deg, P1 5 N,
    /// B 0.1 N m^2 known to 0.05 %, lbar 0.5 m, a sleeve that holds 2 N,
    /// 14-bit encoders with 2e-4 rad noise, 10,000 counts/m), e = 0.01 N,
    /// Max 12 N.
    fn default() -> Self {
        let angle = AngleCal {
            bits: 14,
            offset_rad: 0.0,
            direction: 1,
            noise_rad: 2e-4,
            offset_sigma_rad: 0.0,
        };
        Config {
            alpha_rad: 30f64.to_radians(),
            p1_n: 5.0,
            b_nm2: 0.1,
            b_rel_sigma: 5e-4,
            lbar_m: 0.5,
            l_star_m: 0.1,
            psi0: angle,
            psie: angle,
            quad: LengthCal {
                counts_per_m: 1e4,
                zero_count: 1000,
                a_at_zero_m: 0.0,
                direction: 1,
                noise_m: 0.0,
            },
            scale_interval_n: 0.01,
            capacity_n: 12.0,
            stable_band_e: 1.0,
            stable_window_s: 0.3,
            filter_s: 0.5,
            max_chi2: 25.0,
            max_friction_n: 2.0,
            end_margin_m: 1e-3,
            zero_tracking_band_e: 0.5,
            zero_tracking_gain: 0.01,
            gravity_mps2: STANDARD_GRAVITY_MPS2,
            display_unit: Unit::Gram,
            baud: 115_200,
            homing: 0,
            spring_n_per_m: 0.0,
            spring_rest_m: 0.25,
            index_a_m: -1.0,
        }
    }
}

/// The fewest scale intervals e up to the capacity Max: OIML R76's
/// smallest number of verification intervals n = Max/e for classes II
/// to IIII (class I needs 50,000); a coarser e would show a few steps.
pub const MIN_INTERVALS: f64 = 100.0;

/// Format version of [`Config::encode`] (the store's record format);
/// bump when the layout changes and keep reading the older ones.
///
/// * 4: the [`Config::floats`] (29) and the six bytes, the zero count, the
///   baud rate and the homing: [`CONFIG_BYTES`].
/// * 3 (firmware 0.3, issue 12): 26 floats (no spring), the six bytes,
///   the zero count and the baud rate: [`CONFIG_V3_BYTES`]. Main then
///   wrote two more layouts under the same number while the homing and the
///   spring came in (26 floats and the homing, then today's layout); they
///   are read too ([`Config::decode_v3`]).
/// * 2 (firmware 0.2): 25 floats, the six bytes, the zero count.
/// * 1 (firmware 0.1): see [`Config::decode_v1`].
pub const CONFIG_FORMAT: u16 = 4;

/// Number of f64 fields in the encoding.
const FLOATS: usize = 29;

/// Encoded size of a [`Config`] (bytes): the floats, six bytes (bits and
/// directions, the display unit), the zero count, the baud rate and the
/// homing.
pub const CONFIG_BYTES: usize = 8 * FLOATS + 6 + 4 + 4 + 1;

/// Encoded size of a format-3 configuration as main last wrote it: 28
/// floats (the spring, no index mark) and the rest as format 4.
pub const CONFIG_V3_LATE_BYTES: usize = 8 * 28 + 6 + 4 + 4 + 1;

/// Encoded size of a format-3 configuration as firmware 0.3 wrote it:
/// 26 floats, the six bytes, the zero count, the baud rate.
pub const CONFIG_V3_BYTES: usize = 8 * 26 + 6 + 4 + 4;

/// Encoded size of a format-2 configuration (firmware 0.2): 25 floats,
/// no gravity, unit or baud rate.
pub const CONFIG_V2_BYTES: usize = 8 * 25 + 6 + 4;

/// Encoded size of a format-1 configuration (firmware 0.1).
pub const CONFIG_V1_BYTES: usize = 8 * 20 + 6 * 2 + 4;

fn in_range(v: f64, lo: f64, hi: f64) -> bool {
    v >= lo && v <= hi
}

impl Config {
    /// The f64 fields in their encoded order.
    fn floats(&mut self) -> [&mut f64; FLOATS] {
        let Config {
            alpha_rad,
            p1_n,
            b_nm2,
            b_rel_sigma,
            lbar_m,
            l_star_m,
            psi0,
            psie,
            quad,
            scale_interval_n,
            capacity_n,
            stable_band_e,
            stable_window_s,
            filter_s,
            max_chi2,
            max_friction_n,
            end_margin_m,
            zero_tracking_band_e,
            zero_tracking_gain,
            gravity_mps2,
            display_unit: _,
            baud: _,
            homing: _,
            spring_n_per_m,
            spring_rest_m,
            index_a_m,
        } = self;
        [
            alpha_rad,
            p1_n,
            b_nm2,
            lbar_m,
            l_star_m,
            b_rel_sigma,
            &mut psi0.offset_rad,
            &mut psi0.noise_rad,
            &mut psi0.offset_sigma_rad,
            &mut psie.offset_rad,
            &mut psie.noise_rad,
            &mut psie.offset_sigma_rad,
            &mut quad.counts_per_m,
            &mut quad.a_at_zero_m,
            &mut quad.noise_m,
            scale_interval_n,
            capacity_n,
            stable_band_e,
            stable_window_s,
            filter_s,
            max_chi2,
            max_friction_n,
            end_margin_m,
            zero_tracking_band_e,
            zero_tracking_gain,
            gravity_mps2,
            spring_n_per_m,
            spring_rest_m,
            index_a_m,
        ]
    }

    /// The value of a configuration key (`elastica_proto::config_key`);
    /// `None` for an unknown key.
    pub fn get_key(&self, id: u8) -> Option<f64> {
        use elastica_proto::config_key as key;
        Some(match id {
            key::DISPLAY_UNIT => self.display_unit.code() as f64,
            key::BAUD => self.baud as f64,
            key::PSI0_BITS => self.psi0.bits as f64,
            key::PSIE_BITS => self.psie.bits as f64,
            key::QUAD_ZERO_COUNT => self.quad.zero_count as f64,
            key::HOMING => self.homing as f64,
            _ => {
                let mut c = *self;
                *c.float_key(id)?
            }
        })
    }

    /// Sets a configuration key; `None` (and nothing changed) for an
    /// unknown key or a value its field cannot hold (a unit code or baud
    /// rate that is none). The range of every value is
    /// [`Config::validate`]'s to check.
    pub fn set_key(&mut self, id: u8, v: f64) -> Option<()> {
        use elastica_proto::config_key as key;
        match id {
            key::DISPLAY_UNIT => self.display_unit = Unit::from_key_value(v)?,
            key::BAUD => {
                if !BAUD_RATES.contains(&v) {
                    return None;
                }
                self.baud = v as u32;
            }
            key::PSI0_BITS | key::PSIE_BITS | key::HOMING => {
                if !((0.0..=255.0).contains(&v) && v == (v as u8) as f64) {
                    return None;
                }
                match id {
                    key::PSI0_BITS => self.psi0.bits = v as u8,
                    key::PSIE_BITS => self.psie.bits = v as u8,
                    _ => self.homing = v as u8,
                }
            }
            key::QUAD_ZERO_COUNT => {
                if !((i32::MIN as f64..=i32::MAX as f64).contains(&v) && v == (v as i32) as f64) {
                    return None;
                }
                self.quad.zero_count = v as i32;
            }
            _ => *self.float_key(id)? = v,
        }
        Some(())
    }

    /// Whether the zero and tare taken under `self` still hold under
    /// `new`: only keys that do not clear them
    /// (`ConfigKey::clears_zero_tare` false: the display unit, the local
    /// gravity, the baud rate, ...) differ, or nothing does.
    pub fn keeps_zero_tare(&self, new: &Config) -> bool {
        let mut probe = *new;
        for k in elastica_proto::config_key::KEYS {
            if !k.clears_zero_tare {
                if let Some(v) = self.get_key(k.id) {
                    // The key's field takes back its old value (it held it).
                    let _ = probe.set_key(k.id, v);
                }
            }
        }
        probe == *self
    }

    /// The field of a configuration key held as a float.
    fn float_key(&mut self, id: u8) -> Option<&mut f64> {
        use elastica_proto::config_key as key;
        Some(match id {
            key::ALPHA_RAD => &mut self.alpha_rad,
            key::P1_N => &mut self.p1_n,
            key::B_NM2 => &mut self.b_nm2,
            key::LBAR_M => &mut self.lbar_m,
            key::SCALE_INTERVAL_N => &mut self.scale_interval_n,
            key::STABLE_BAND_E => &mut self.stable_band_e,
            key::MAX_FRICTION_N => &mut self.max_friction_n,
            key::B_REL_SIGMA => &mut self.b_rel_sigma,
            key::CAPACITY_N => &mut self.capacity_n,
            key::STABLE_WINDOW_S => &mut self.stable_window_s,
            key::GRAVITY_MPS2 => &mut self.gravity_mps2,
            key::QUAD_COUNTS_PER_M => &mut self.quad.counts_per_m,
            key::SPRING_N_PER_M => &mut self.spring_n_per_m,
            key::SPRING_REST_M => &mut self.spring_rest_m,
            key::INDEX_A_M => &mut self.index_a_m,
            _ => return None,
        })
    }

    /// Checks every value against its domain, once for every path (a
    /// pipeline, a stored record, a request): each configuration key
    /// against its range in `elastica_proto::config_key`, the scale
    /// through core's `Scale` (which it returns), the rod's stiffness
    /// within 1e-4 to 1e4 of `P1 lbar^2`, and each other field. Nothing
    /// else decides whether a configuration may be used.
    pub fn validate(&self) -> Result<Scale, ConfigError> {
        for k in elastica_proto::config_key::KEYS {
            if !self.get_key(k.id).is_some_and(|v| k.accepts(v)) {
                return Err(ConfigError::Field(k.name));
            }
        }
        let scale = Scale::new(
            self.alpha_rad,
            self.p1_n,
            self.b_nm2,
            self.lbar_m,
            self.l_star_m,
        )?;
        let f = |ok: bool, name: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(ConfigError::Field(name))
            }
        };
        // The rod's flexibility B/(P1 lbar^2): core's `Scale` above has
        // checked its lower end (MIN_FLEXIBILITY); the instrument's tables
        // reach up to 1e4, short of core's 1e12.
        let group = self.b_nm2 / (self.p1_n * self.lbar_m * self.lbar_m);
        f(group <= 1e4, "b_nm2")?;
        let big = 1e12;
        for (a, n) in [(&self.psi0, "psi0"), (&self.psie, "psie")] {
            f((8..=16).contains(&a.bits), n)?;
            f(a.direction == 1 || a.direction == -1, n)?;
            f(in_range(a.offset_rad, -10.0, 10.0), n)?;
            f(in_range(a.noise_rad, 0.0, 1.0), n)?;
            f(in_range(a.offset_sigma_rad, 0.0, 1.0), n)?;
        }
        let q = &self.quad;
        f(in_range(q.counts_per_m, 1.0, 1e9), "quad_counts_per_m")?;
        f(q.direction == 1 || q.direction == -1, "quad_direction")?;
        f(in_range(q.a_at_zero_m, -big, big), "quad_a_at_zero_m")?;
        f(in_range(q.noise_m, 0.0, self.lbar_m), "quad_noise_m")?;
        f(in_range(self.filter_s, 1e-3, 600.0), "filter_s")?;
        f(in_range(self.max_chi2, 1e-3, big), "max_chi2")?;
        f(
            in_range(self.end_margin_m, 0.0, 0.5 * self.lbar_m),
            "end_margin_m",
        )?;
        f(
            in_range(self.zero_tracking_band_e, 0.0, 1e3),
            "zero_tracking_band_e",
        )?;
        f(
            in_range(self.zero_tracking_gain, 0.0, 1.0),
            "zero_tracking_gain",
        )?;
        f(
            in_range(self.spring_rest_m, 0.0, self.lbar_m),
            "spring_rest_m",
        )?;
        f(self.index_a_m <= self.lbar_m, "index_a_m")?;
        // The display interval against the capacity: at least
        // MIN_INTERVALS intervals e up to Max, and every weight up to
        // Max + 9 e (either sign) fits MT-SICS's weight field in the
        // display unit.
        f(
            self.capacity_n / self.scale_interval_n >= MIN_INTERVALS,
            "scale_interval_n",
        )?;
        f(
            elastica_proto::sics::Shown::new(
                self.scale_interval_n,
                self.display_unit,
                self.gravity_mps2,
            )
            .is_some_and(|s| s.fits(self.capacity_n + 9.0 * self.scale_interval_n)),
            "display_unit",
        )?;
        Ok(scale)
    }

    /// Writes the configuration (little-endian) into `out`; returns the
    /// length, or `None` if `out` is shorter than [`CONFIG_BYTES`].
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let out = out.get_mut(..CONFIG_BYTES)?;
        let mut c = *self;
        for (chunk, v) in out.chunks_exact_mut(8).zip(c.floats()) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
        let o = 8 * FLOATS;
        out[o..o + 6].copy_from_slice(&[
            self.psi0.bits,
            self.psie.bits,
            self.psi0.direction as u8,
            self.psie.direction as u8,
            self.quad.direction as u8,
            self.display_unit.code(),
        ]);
        out[o + 6..o + 10].copy_from_slice(&self.quad.zero_count.to_le_bytes());
        out[o + 10..o + 14].copy_from_slice(&self.baud.to_le_bytes());
        out[o + 14] = self.homing;
        Some(CONFIG_BYTES)
    }

    /// Reads a configuration written by [`Config::encode`]; `None` for a
    /// wrong length or a value [`Config::validate`] refuses.
    pub fn decode(b: &[u8]) -> Option<Config> {
        if b.len() != CONFIG_BYTES {
            return None;
        }
        Config::decode_floats(b, FLOATS)
    }

    /// Reads a format-3 configuration in any of its layouts, told apart by
    /// length: [`CONFIG_V3_BYTES`] (firmware 0.3: no homing, no spring),
    /// one byte more (the homing, no spring) or [`CONFIG_V3_LATE_BYTES`]
    /// (the spring too, written as format 3 before the number was bumped).
    /// The missing fields take their defaults.
    pub fn decode_v3(b: &[u8]) -> Option<Config> {
        match b.len() {
            n if n == CONFIG_V3_BYTES || n == CONFIG_V3_BYTES + 1 => Config::decode_floats(b, 26),
            CONFIG_V3_LATE_BYTES => Config::decode_floats(b, 28),
            _ => None,
        }
    }

    /// Reads a format-2 configuration (firmware 0.2): everything kept, the
    /// local gravity, display unit and baud rate at their defaults.
    pub fn decode_v2(b: &[u8]) -> Option<Config> {
        if b.len() != CONFIG_V2_BYTES {
            return None;
        }
        Config::decode_floats(b, 25)
    }

    /// The layout of formats 2 to 4: `floats` f64 fields in
    /// [`Config::floats`]' order (the missing ones at their defaults), the
    /// six bytes, the zero count, then (from 26 floats on, format 3) the
    /// baud rate and (where `b` holds it) the homing.
    fn decode_floats(b: &[u8], floats: usize) -> Option<Config> {
        let mut c = Config::default();
        for (chunk, v) in b.chunks_exact(8).take(floats).zip(c.floats()) {
            *v = f64::from_le_bytes(chunk.try_into().ok()?);
        }
        let o = 8 * floats;
        let bytes = b.get(o..o + 10)?;
        c.psi0.bits = bytes[0];
        c.psie.bits = bytes[1];
        c.psi0.direction = bytes[2] as i8;
        c.psie.direction = bytes[3] as i8;
        c.quad.direction = bytes[4] as i8;
        c.quad.zero_count = i32::from_le_bytes(bytes[6..10].try_into().ok()?);
        if floats >= 26 {
            c.display_unit = Unit::from_code(bytes[5])?;
            c.baud = u32::from_le_bytes(b.get(o + 10..o + 14)?.try_into().ok()?);
            if let Some(h) = b.get(o + 14) {
                c.homing = *h;
            }
        }
        c.validate().ok().map(|_| c)
    }

    /// Reads a format-1 configuration (firmware 0.1): its calibration is
    /// kept (the standard deviations, which included the quantisation
    /// then, become the noise beside it); the timing of the filters and
    /// the stability window, counted in samples then, take today's
    /// defaults. `None` for a wrong length or a refused value.
    pub fn decode_v1(b: &[u8]) -> Option<Config> {
        if b.len() != CONFIG_V1_BYTES {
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
        let noise = |sigma: f64, quantum: f64| {
            libm::sqrt((sigma * sigma - quantum * quantum / 12.0).max(0.0))
        };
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
        c.validate().ok().map(|_| c)
    }
}

/// One code of a `bits`-bit angle encoder (rad), for 8 to 16 bits (other
/// widths are clamped; `validate` refuses them).
pub fn code_rad(bits: u8) -> f64 {
    core::f64::consts::TAU / (1u32 << bits.clamp(8, 16)) as f64
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn round_trips_and_validates() {
        let mut c = Config::default();
        c.psie.offset_rad = -0.0123;
        c.quad.zero_count = -42;
        c.quad.direction = -1;
        c.b_rel_sigma = 1e-3;
        c.gravity_mps2 = 9.7803;
        c.display_unit = Unit::Millinewton;
        c.baud = 9600;
        let mut b = [0u8; CONFIG_BYTES];
        assert_eq!(c.encode(&mut b), Some(CONFIG_BYTES));
        assert_eq!(Config::decode(&b), Some(c));
        assert_eq!(Config::decode(&b[..10]), None);
        for bad in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
            let mut d = c;
            d.scale_interval_n = bad;
            assert!(d.validate().is_err(), "scale interval {bad}");
            let mut e = b;
            d.encode(&mut e);
            assert_eq!(Config::decode(&e), None);
        }
        let mut d = c;
        d.stable_band_e = -1.0;
        assert_eq!(d.validate(), Err(ConfigError::Field("stable_band_e")));
        d = c;
        d.psi0.bits = 17;
        assert!(d.validate().is_err());
        d = c;
        d.b_nm2 = f64::NAN;
        assert_eq!(d.validate(), Err(ConfigError::Field("b_nm2")));
        // A stiffness 1e40 times the rod's scale: no weight it could give
        // would be finite.
        d.b_nm2 = 1e40;
        assert!(d.validate().is_err());
        d.b_nm2 = 2e4;
        assert_eq!(
            d.validate(),
            Err(ConfigError::Field("b_nm2")),
            "B/(P1 lbar^2) 1e4+"
        );
        // An inclination beyond the horizontal is the scale's to refuse.
        d = c;
        d.alpha_rad = 2.0;
        assert_eq!(d.validate(), Err(ConfigError::Field("alpha_rad")));
    }

    /// A record of firmware 0.2 keeps everything; the gravity, unit and
    /// baud rate it did not have take their defaults.
    #[test]
    fn a_format_2_record_keeps_everything() {
        let mut c = Config {
            b_nm2: 0.0987,
            gravity_mps2: 9.7,
            display_unit: Unit::Kilogram,
            baud: 9600,
            homing: 2,
            ..Config::default()
        };
        c.quad.zero_count = -42;
        let mut b = [0u8; CONFIG_BYTES];
        c.encode(&mut b).unwrap();
        // Format 2: floats 26 to 29, the unit, baud rate and homing absent.
        let o = 8 * FLOATS;
        let mut v2 = std::vec::Vec::new();
        v2.extend_from_slice(&b[..200]);
        v2.extend_from_slice(&b[o..CONFIG_BYTES - 5]);
        v2[200 + 5] = 0;
        assert_eq!(v2.len(), CONFIG_V2_BYTES);
        let d = Config::decode_v2(&v2).unwrap();
        assert_eq!(
            d,
            Config {
                gravity_mps2: STANDARD_GRAVITY_MPS2,
                display_unit: Unit::Gram,
                baud: 115_200,
                homing: 0,
                ..c
            }
        );
        assert_eq!(Config::decode_v2(&b), None, "not a format-2 length");
        // Format 4 refuses a unit or baud rate that is none.
        let mut bad = b;
        bad[o + 5] = 9;
        assert_eq!(Config::decode(&bad), None);
        let mut bad = b;
        bad[CONFIG_BYTES - 5..CONFIG_BYTES - 1].copy_from_slice(&1234u32.to_le_bytes());
        assert_eq!(Config::decode(&bad), None);
        let mut bad = b;
        bad[CONFIG_BYTES - 1] = 3;
        assert_eq!(Config::decode(&bad), None, "no homing 3");
    }

    #[test]
    fn keys_get_and_set_their_fields() {
        use elastica_proto::config_key as key;
        let mut c = Config::default();
        assert_eq!(c.get_key(key::DISPLAY_UNIT), Some(0.0));
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 4.0), Some(()));
        assert_eq!(c.display_unit, Unit::Millinewton);
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 5.0), None);
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 0.5), None);
        assert_eq!(c.set_key(key::BAUD, 9600.0), Some(()));
        assert_eq!(c.get_key(key::BAUD), Some(9600.0));
        assert_eq!(c.set_key(key::BAUD, 9601.0), None);
        assert_eq!(c.set_key(key::GRAVITY_MPS2, 9.8), Some(()));
        assert_eq!(c.get_key(key::GRAVITY_MPS2), Some(9.8));
        assert_eq!(c.set_key(99, 1.0), None);
        assert_eq!(c.get_key(99), None);
        c.gravity_mps2 = 0.5;
        assert_eq!(c.validate(), Err(ConfigError::Field("gravity_mps2")));
        // Every key of the wire has a field.
        let d = Config::default();
        for k in key::KEYS {
            let v = d.get_key(k.id);
            assert!(v.is_some_and(|v| k.accepts(v)), "{}", k.name);
        }
    }

    /// A record of firmware 0.1 keeps its calibration.
    #[test]
    fn a_format_1_record_keeps_its_calibration() {
        let mut b = [0u8; CONFIG_V1_BYTES];
        let q = code_rad(14);
        let sigma = libm::sqrt(2e-4 * 2e-4 + q * q / 12.0);
        let floats = [
            0.5,
            5.0,
            0.0987,
            0.5,
            0.1,
            0.001,
            sigma,
            -0.002,
            sigma,
            2e4,
            0.01,
            0.5 / 2e4 / 3f64.sqrt(),
            0.02,
            2.0,
            25.0,
            3.0,
            1e-3,
            2.0,
            0.5,
            0.01,
        ];
        for (i, v) in floats.iter().enumerate() {
            b[8 * i..8 * i + 8].copy_from_slice(&v.to_le_bytes());
        }
        b[160..166].copy_from_slice(&[50, 0, 20, 0, 30, 0]);
        b[166..170].copy_from_slice(&[14, 14, 1, 0xFF]);
        b[170..172].copy_from_slice(&1i16.to_le_bytes());
        b[172..176].copy_from_slice(&(-7i32).to_le_bytes());
        let c = Config::decode_v1(&b).unwrap();
        assert_eq!(
            (c.alpha_rad, c.b_nm2, c.scale_interval_n),
            (0.5, 0.0987, 0.02)
        );
        assert_eq!(
            (c.psi0.offset_rad, c.psie.offset_rad, c.psie.direction),
            (0.001, -0.002, -1)
        );
        assert_eq!(
            (c.quad.counts_per_m, c.quad.zero_count, c.quad.a_at_zero_m),
            (2e4, -7, 0.01)
        );
        assert!(
            (c.psi0.noise_rad - 2e-4).abs() < 1e-12,
            "{}",
            c.psi0.noise_rad
        );
        assert!(
            c.quad.noise_m < 1e-12,
            "the old sigma was the quantisation alone"
        );
        assert_eq!(c.stable_window_s, Config::default().stable_window_s);
        b[0..8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(Config::decode_v1(&b), None);
    }
}
