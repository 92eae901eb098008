//! Configuration and calibration of the instrument (all units in names):
//! the typed fields the pipeline reads, each one key of the schema
//! `elastica_proto::config_key` ([`Config::field`] maps them), and its one
//! validation ([`Config::validate`], in `validate.rs`). The stored record
//! is the log of these keys (`crate::record`); the formats of older
//! firmware are read by `crate::legacy`.

mod validate;

pub use validate::{FROZEN_CHECK_MAX_READINGS, MAX_TABLE_FLEXIBILITY, MIN_INTERVALS, Warning};

use elastica_proto::config_key::{self as key, KEYS};
use elastica_proto::unit::Unit;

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

/// Everything the pipeline needs. Every field is a key of
/// `elastica_proto::config_key` (its meaning, unit, domain and default
/// are there).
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
    /// Zero tracking: while stable and within this many e of gross zero,
    /// the zero follows the reading at `zero_tracking_gain` per sample (at
    /// most 0.5 e/s, within 4 % of Max of the adjusted zero).
    pub zero_tracking_band_e: f64,
    /// Fraction of the remaining zero error corrected per sample, 0 (off)
    /// to 1.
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
    /// Whether the length encoder has an index mark
    /// (`elastica_proto::config_key::QUAD_INDEX`): 0 none, its input
    /// ignored; 1 one mark on the scale.
    pub quad_index: u8,
    /// Initial zero at power-up (`elastica_proto::config_key::INITIAL_ZERO`):
    /// 0 off, 1 on.
    pub initial_zero: u8,
    /// The local gravity the last calibration weighed its masses at
    /// (m/s^2), 0 for none: what the host warns about when
    /// `gravity_mps2` changes (the firmware does not use it).
    pub calibration_gravity_mps2: f64,
    /// Correlations of the calibration's errors (the calibrate fit's):
    /// B and the left-tip offset, B and the right-tip offset, the two
    /// offsets (`elastica_proto::config_key::B_PSI0_OFFSET_CORR` and on).
    /// Together with `b_rel_sigma` and the offsets' sigmas they carry the
    /// calibration's covariance to each weight.
    pub cal_corr: [f64; 3],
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

/// The field behind a configuration key, by its type.
#[derive(Debug)]
pub enum Field<'a> {
    /// A real number.
    Real(&'a mut f64),
    /// A small count (bits, a code).
    Byte(&'a mut u8),
    /// A sense, +1 or -1.
    Sense(&'a mut i8),
    /// A signed count.
    Count(&'a mut i32),
    /// A baud rate.
    Baud(&'a mut u32),
    /// A display unit (its code).
    Unit(&'a mut Unit),
}

impl Field<'_> {
    /// Sets the value; `None` (nothing changed) when the field cannot hold
    /// it (a fraction for a count, a unit code that is none). Its domain is
    /// [`Config::validate`]'s to check.
    fn set(&mut self, v: f64) -> Option<()> {
        fn whole<T: TryFrom<i64>>(v: f64) -> Option<T> {
            let i = v as i64;
            if i as f64 == v {
                T::try_from(i).ok()
            } else {
                None
            }
        }
        match self {
            Field::Real(f) => **f = v,
            Field::Byte(f) => **f = whole(v)?,
            Field::Sense(f) => **f = whole(v)?,
            Field::Count(f) => **f = whole(v)?,
            Field::Baud(f) => **f = whole(v)?,
            Field::Unit(f) => **f = Unit::from_key_value(v)?,
        }
        Some(())
    }
}

impl Default for Config {
    /// Every key at its default in the schema: the reference instrument
    /// of the simulator (alpha 30 deg, P1 5 N, B 0.1 N m^2 known to
    /// 0.05 %, lbar 0.5 m, a sleeve that holds 2 N, 14-bit encoders with
    /// 2e-4 rad noise, 10,000 counts/m), e = 0.01 N, Max 12 N.
    fn default() -> Self {
        let angle = AngleCal {
            bits: 0,
            offset_rad: 0.0,
            direction: 0,
            noise_rad: 0.0,
            offset_sigma_rad: 0.0,
        };
        let mut c = Config {
            alpha_rad: 0.0,
            p1_n: 0.0,
            b_nm2: 0.0,
            b_rel_sigma: 0.0,
            lbar_m: 0.0,
            l_star_m: 0.0,
            psi0: angle,
            psie: angle,
            quad: LengthCal {
                counts_per_m: 0.0,
                zero_count: 0,
                a_at_zero_m: 0.0,
                direction: 0,
                noise_m: 0.0,
            },
            scale_interval_n: 0.0,
            capacity_n: 0.0,
            stable_band_e: 0.0,
            stable_window_s: 0.0,
            filter_s: 0.0,
            max_chi2: 0.0,
            max_friction_n: 0.0,
            end_margin_m: 0.0,
            zero_tracking_band_e: 0.0,
            zero_tracking_gain: 0.0,
            gravity_mps2: 0.0,
            display_unit: Unit::Gram,
            baud: 0,
            homing: 0,
            spring_n_per_m: 0.0,
            spring_rest_m: 0.0,
            index_a_m: 0.0,
            quad_index: 0,
            initial_zero: 0,
            calibration_gravity_mps2: 0.0,
            cal_corr: [0.0; 3],
        };
        for k in KEYS.iter() {
            // Every default is in its key's domain (the schema's test), so
            // its field holds it.
            let _ = c.set_key(k.id, k.default);
        }
        c
    }
}

/// The one map from the schema's keys to the typed fields: a new key is a
/// row of the schema, a row here and its use. Makes [`Config::field`]
/// (the field to set) and [`Config::get_key`] (the value, read in place).
macro_rules! key_fields {
    ($($key:path => $kind:ident($($f:tt)+)),* $(,)?) => {
        impl Config {
            /// The field of a configuration key; `None` for an unknown key.
            pub fn field(&mut self, id: u8) -> Option<Field<'_>> {
                Some(match id {
                    $($key => Field::$kind(&mut self.$($f)+),)*
                    _ => return None,
                })
            }

            /// The value of a configuration key
            /// (`elastica_proto::config_key`); `None` for an unknown key.
            pub fn get_key(&self, id: u8) -> Option<f64> {
                Some(match id {
                    $($key => KeyValue::key_value(&self.$($f)+),)*
                    _ => return None,
                })
            }
        }
    };
}

key_fields! {
    key::ALPHA_RAD => Real(alpha_rad),
    key::P1_N => Real(p1_n),
    key::B_NM2 => Real(b_nm2),
    key::LBAR_M => Real(lbar_m),
    key::SCALE_INTERVAL_N => Real(scale_interval_n),
    key::STABLE_BAND_E => Real(stable_band_e),
    key::MAX_FRICTION_N => Real(max_friction_n),
    key::B_REL_SIGMA => Real(b_rel_sigma),
    key::CAPACITY_N => Real(capacity_n),
    key::STABLE_WINDOW_S => Real(stable_window_s),
    key::GRAVITY_MPS2 => Real(gravity_mps2),
    key::DISPLAY_UNIT => Unit(display_unit),
    key::BAUD => Baud(baud),
    key::PSI0_BITS => Byte(psi0.bits),
    key::PSIE_BITS => Byte(psie.bits),
    key::QUAD_COUNTS_PER_M => Real(quad.counts_per_m),
    key::QUAD_ZERO_COUNT => Count(quad.zero_count),
    key::HOMING => Byte(homing),
    key::SPRING_N_PER_M => Real(spring_n_per_m),
    key::SPRING_REST_M => Real(spring_rest_m),
    key::INDEX_A_M => Real(index_a_m),
    key::L_STAR_M => Real(l_star_m),
    key::PSI0_OFFSET_RAD => Real(psi0.offset_rad),
    key::PSI0_DIRECTION => Sense(psi0.direction),
    key::PSI0_NOISE_RAD => Real(psi0.noise_rad),
    key::PSI0_OFFSET_SIGMA_RAD => Real(psi0.offset_sigma_rad),
    key::PSIE_OFFSET_RAD => Real(psie.offset_rad),
    key::PSIE_DIRECTION => Sense(psie.direction),
    key::PSIE_NOISE_RAD => Real(psie.noise_rad),
    key::PSIE_OFFSET_SIGMA_RAD => Real(psie.offset_sigma_rad),
    key::QUAD_A_AT_ZERO_M => Real(quad.a_at_zero_m),
    key::QUAD_DIRECTION => Sense(quad.direction),
    key::QUAD_NOISE_M => Real(quad.noise_m),
    key::FILTER_S => Real(filter_s),
    key::MAX_CHI2 => Real(max_chi2),
    key::END_MARGIN_M => Real(end_margin_m),
    key::ZERO_TRACKING_BAND_E => Real(zero_tracking_band_e),
    key::ZERO_TRACKING_GAIN => Real(zero_tracking_gain),
    key::QUAD_INDEX => Byte(quad_index),
    key::INITIAL_ZERO => Byte(initial_zero),
    key::CALIBRATION_GRAVITY_MPS2 => Real(calibration_gravity_mps2),
    key::B_PSI0_OFFSET_CORR => Real(cal_corr[0]),
    key::B_PSIE_OFFSET_CORR => Real(cal_corr[1]),
    key::OFFSETS_CORR => Real(cal_corr[2]),
}

/// A field's value as its key carries it.
trait KeyValue {
    fn key_value(&self) -> f64;
}

impl KeyValue for f64 {
    fn key_value(&self) -> f64 {
        *self
    }
}

/// The counts' values, as the key carries them.
macro_rules! key_value_as_f64 {
    ($($t:ty),*) => {$(
        impl KeyValue for $t {
            fn key_value(&self) -> f64 {
                *self as f64
            }
        }
    )*};
}
key_value_as_f64!(u8, i8, i32, u32);

impl KeyValue for Unit {
    fn key_value(&self) -> f64 {
        self.code() as f64
    }
}

impl Config {
    /// Sets a configuration key; `None` (and nothing changed) for an
    /// unknown key or a value its field cannot hold (a unit code that is
    /// none, a fraction of a count). The domain of every value is
    /// [`Config::validate`]'s to check.
    pub fn set_key(&mut self, id: u8, v: f64) -> Option<()> {
        self.field(id)?.set(v)
    }

    /// Whether the zero and tare taken under `self` still hold under
    /// `new`: only keys that do not clear them
    /// (`ConfigKey::clears_zero_tare` false: the display unit, the local
    /// gravity, the baud rate, ...) differ, or nothing does.
    pub fn keeps_zero_tare(&self, new: &Config) -> bool {
        KEYS.iter()
            .filter(|k| k.clears_zero_tare)
            .all(|k| self.get_key(k.id).map(f64::to_bits) == new.get_key(k.id).map(f64::to_bits))
    }
}

/// One code of a `bits`-bit angle encoder (rad), for 8 to 16 bits (other
/// widths are clamped; `validate` refuses them).
pub fn code_rad(bits: u8) -> f64 {
    core::f64::consts::TAU / (1u32 << bits.clamp(8, 16)) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_get_and_set_their_fields() {
        let mut c = Config::default();
        assert_eq!(c.get_key(key::DISPLAY_UNIT), Some(0.0));
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 4.0), Some(()));
        assert_eq!(c.display_unit, Unit::Millinewton);
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 5.0), None);
        assert_eq!(c.set_key(key::DISPLAY_UNIT, 0.5), None);
        assert_eq!(c.set_key(key::BAUD, 9600.0), Some(()));
        assert_eq!(c.get_key(key::BAUD), Some(9600.0));
        assert_eq!(
            c.set_key(key::BAUD, 9601.0),
            Some(()),
            "held; validate refuses it"
        );
        assert_eq!(c.validate(), Err(ConfigError::Field("baud")));
        c.baud = 9600;
        assert_eq!(c.set_key(key::PSI0_BITS, 12.5), None);
        assert_eq!(c.set_key(key::PSI0_BITS, 256.0), None);
        assert_eq!(c.set_key(key::QUAD_ZERO_COUNT, 3e9), None);
        assert_eq!(c.set_key(key::QUAD_DIRECTION, -1.0), Some(()));
        assert_eq!(c.quad.direction, -1);
        assert_eq!(c.set_key(key::PSIE_NOISE_RAD, 3e-4), Some(()));
        assert_eq!(c.psie.noise_rad, 3e-4);
        assert_eq!(c.set_key(key::GRAVITY_MPS2, 9.8), Some(()));
        assert_eq!(c.get_key(key::GRAVITY_MPS2), Some(9.8));
        assert_eq!(c.set_key(99, 1.0), None);
        assert_eq!(c.get_key(99), None);
        c.gravity_mps2 = 0.5;
        assert_eq!(c.validate(), Err(ConfigError::Field("gravity_mps2")));
    }

    /// Every key has a field, every field a key: setting each key to a
    /// value of its domain other than the default changes exactly one
    /// field, so no two keys share one and the default leaves none out.
    #[test]
    fn every_field_is_one_key() {
        let d = Config::default();
        for k in KEYS {
            assert_eq!(d.get_key(k.id), Some(k.default), "{}", k.name);
            let other = if k.values.is_empty() {
                if k.default < k.max { k.max } else { k.min }
            } else {
                *k.values.iter().find(|&&v| v != k.default).unwrap()
            };
            let mut c = d;
            c.set_key(k.id, other).unwrap();
            assert_ne!(c, d, "{}", k.name);
            for o in KEYS.iter().filter(|o| o.id != k.id) {
                assert_eq!(
                    c.get_key(o.id),
                    d.get_key(o.id),
                    "{} moved {}",
                    k.name,
                    o.name
                );
            }
        }
    }

    #[test]
    fn the_zero_and_tare_are_kept_only_across_keys_that_keep_them() {
        let c = Config::default();
        let mut d = c;
        d.display_unit = Unit::Kilogram;
        d.gravity_mps2 = 9.79;
        assert!(c.keeps_zero_tare(&d));
        d.b_nm2 = 0.11;
        assert!(!c.keeps_zero_tare(&d));
    }
}
