//! The configuration keys of `GetConfig`/`SetConfig`: number, name (as
//! the host and its files spell it) and meaning with the unit. The device
//! maps each to its configuration field; the host names them from here.

/// One configuration key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigKey {
    /// Its number on the wire.
    pub id: u8,
    /// Its name, with the unit.
    pub name: &'static str,
    /// What it is, with the unit spelled out.
    pub about: &'static str,
    /// Its unit ("1" for a pure number, "code" for a code from `values`).
    pub unit: &'static str,
    /// Its value in a configuration that does not set it (the factory
    /// configuration, and a stored record without it when it is a
    /// setting).
    pub default: f64,
    /// Part of the calibration: a stored record without it leaves the
    /// instrument uncalibrated (no weight, `uncalibrated` in the status)
    /// rather than take the default, because a default B, offset or
    /// geometry would give a wrong weight, not a rough one. The other
    /// keys are settings and take their default.
    pub calibration: bool,
    /// The smallest value accepted (inclusive).
    pub min: f64,
    /// The largest value accepted (inclusive).
    pub max: f64,
    /// The values accepted, when only some are (a code, a baud rate);
    /// empty when every value from `min` to `max` is.
    pub values: &'static [f64],
    /// Only whole numbers are accepted (a count).
    pub integer: bool,
    /// Whether a change of it clears the zero and the tare: true for
    /// every key that changes the gross weight the instrument computes
    /// from the same sensors (the scale, the encoders, the length
    /// reference, the spring), or the range the zero is judged against
    /// (the capacity); false for those that change only how a weight is
    /// shown or judged (the display unit, the local gravity, the baud
    /// rate, the scale interval, the stability criteria, B's
    /// uncertainty), which keep the zero and the tare in newtons.
    pub clears_zero_tare: bool,
}

impl ConfigKey {
    /// Whether `v` is in the key's domain (finite and within its range);
    /// the device checks the whole configuration besides (a scale that
    /// has an equilibrium, every other field).
    pub fn accepts(&self, v: f64) -> bool {
        v >= self.min
            && v <= self.max
            && (self.values.is_empty() || self.values.contains(&v))
            && (!self.integer || v == (v as i64) as f64)
    }
}

/// The smallest positive value (for quantities that must be above 0).
const POSITIVE: f64 = f64::MIN_POSITIVE;

impl ConfigKey {
    /// A real-valued key from `min` to `max` (inclusive) that is a
    /// setting and clears the zero and tare; the builders below say
    /// otherwise, and [`keys!`] gives it its number.
    const fn real(
        name: &'static str,
        unit: &'static str,
        default: f64,
        (min, max): (f64, f64),
        about: &'static str,
    ) -> ConfigKey {
        ConfigKey {
            id: 0,
            name,
            about,
            unit,
            default,
            calibration: false,
            min,
            max,
            values: &[],
            integer: false,
            clears_zero_tare: true,
        }
    }
    /// Only whole numbers.
    const fn whole(mut self) -> Self {
        self.integer = true;
        self
    }
    /// Only these values.
    const fn only(mut self, values: &'static [f64]) -> Self {
        self.values = values;
        self
    }
    /// Part of the calibration.
    const fn cal(mut self) -> Self {
        self.calibration = true;
        self
    }
    /// Changes only how a weight is shown or judged: keeps the zero and
    /// the tare.
    const fn keeps(mut self) -> Self {
        self.clears_zero_tare = false;
        self
    }
}

/// The baud rates a board offers.
///
/// 1200 baud is none: at the STM32's 96 to 100 MHz bus clock its divisor
/// does not fit USART's 16-bit BRR.
pub const BAUD_RATES: [f64; 7] = [2400.0, 4800.0, 9600.0, 19200.0, 38400.0, 57600.0, 115200.0];

/// The sense of rotation or counting: +1 or -1.
const SENSE: [f64; 2] = [-1.0, 1.0];

/// Large magnitudes for lengths and counts that have no physical bound
/// but must be finite (m).
const BIG: f64 = 1e12;

macro_rules! keys {
    ($($(#[$doc:meta])* $konst:ident = $id:literal: $key:expr;)*) => {
        $($(#[$doc])* pub const $konst: u8 = $id;)*
        /// Every key, in number order: the one schema of the
        /// configuration (the device's fields, the stored record, the
        /// host's files and checks all follow it).
        pub const KEYS: [ConfigKey; [$($id),*].len()] = [$(ConfigKey { id: $id, ..$key }),*];
    };
}

keys! {
    /// Sleeve inclination from the vertical (rad).
    ALPHA_RAD = 1: ConfigKey::real("alpha_rad", "rad", 30f64.to_radians(),
        (0.0, core::f64::consts::FRAC_PI_2), "sleeve inclination from the vertical (rad)").cal();
    /// Counterweight (N).
    P1_N = 2: ConfigKey::real("p1_n", "N", 5.0, (POSITIVE, 1e6), "counterweight (N)").cal();
    /// Bending stiffness (N m^2).
    B_NM2 = 3: ConfigKey::real("b_nm2", "N m^2", 0.1, (POSITIVE, 1e6),
        "bending stiffness (N m^2)").cal();
    /// Free length outside the sleeve (m).
    LBAR_M = 4: ConfigKey::real("lbar_m", "m", 0.5, (POSITIVE, 100.0),
        "free length outside the sleeve (m)").cal();
    /// Scale interval e (N).
    SCALE_INTERVAL_N = 5: ConfigKey::real("scale_interval_n", "N", 0.01, (1e-9, 1e6),
        "scale interval e (N)").keeps();
    /// Stability band (scale intervals e).
    STABLE_BAND_E = 6: ConfigKey::real("stable_band_e", "e", 1.0, (1e-3, 1e3),
        "spread of a stable reading over the stability window (scale intervals e)").keeps();
    /// The sleeve's breakaway friction (N).
    MAX_FRICTION_N = 7: ConfigKey::real("max_friction_n", "N", 2.0, (1e-9, 1e6),
        "breakaway friction of the sleeve: a larger held force is 'inconsistent' (N)");
    /// Relative standard uncertainty of B (calibration and untracked drift).
    B_REL_SIGMA = 8: ConfigKey::real("b_rel_sigma", "1", 5e-4, (0.0, 0.5),
        "relative standard uncertainty of B, calibration and untracked drift (1)").keeps();
    /// Capacity Max (N).
    CAPACITY_N = 9: ConfigKey::real("capacity_n", "N", 12.0, (1e-9, 1e6),
        "capacity Max: above Max + 9 e the reading is over range (N)");
    /// Stability window (s).
    STABLE_WINDOW_S = 10: ConfigKey::real("stable_window_s", "s", 0.3, (1e-3, 60.0),
        "stability window (s)").keeps();
    /// Local gravity (m/s^2): turns the weight into a mass for display.
    GRAVITY_MPS2 = 11: ConfigKey::real("gravity_mps2", "m/s^2", crate::unit::STANDARD_GRAVITY_MPS2,
        (1.0, 30.0), "local gravity: MT-SICS weights in g, kg, mg are the weight divided by it (m/s^2)").keeps();
    /// Display unit of MT-SICS weights (a [`crate::unit::Unit`] code: 0 g,
    /// 1 kg, 2 mg, 3 N, 4 mN).
    DISPLAY_UNIT = 12: ConfigKey::real("display_unit", "code", 0.0, (0.0, 4.0),
        "unit of MT-SICS weights: 0 g, 1 kg, 2 mg, 3 N, 4 mN (the host also takes the symbol)")
        .only(&[0.0, 1.0, 2.0, 3.0, 4.0]).keeps();
    /// Baud rate of the board's serial line (8N1), in force from the next
    /// start.
    BAUD = 13: ConfigKey::real("baud", "baud", 115200.0, (2400.0, 115200.0),
        "baud rate of the board's UART, 8N1, from the next start (2400 to 115200; a USB port ignores it)")
        .only(&BAUD_RATES).keeps();
    /// Resolution of the left-tip angle encoder (bits, 8 to 16).
    PSI0_BITS = 14: ConfigKey::real("psi0_bits", "bits", 14.0, (8.0, 16.0),
        "resolution of the left-tip angle encoder (bits, 8 to 16)").whole().cal();
    /// Resolution of the right-tip angle encoder (bits, 8 to 16).
    PSIE_BITS = 15: ConfigKey::real("psie_bits", "bits", 14.0, (8.0, 16.0),
        "resolution of the right-tip angle encoder (bits, 8 to 16)").whole().cal();
    /// Scale of the sliding-length encoder (counts per metre).
    QUAD_COUNTS_PER_M = 16: ConfigKey::real("quad_counts_per_m", "counts/m", 1e4, (1.0, 1e9),
        "scale of the sliding-length encoder (counts/m)").cal();
    /// The sliding-length count at the reference a = 0 (counts), used when
    /// the count is right from start (`homing` 0).
    QUAD_ZERO_COUNT = 17: ConfigKey::real("quad_zero_count", "counts", 1000.0,
        (-2_147_483_648.0, 2_147_483_647.0),
        "sliding-length count at the reference when the count is right from start, homing 0 (counts)")
        .whole().cal();
    /// Homing of the sliding length: 0 none (the count is right from start:
    /// the rod sits at the reference when the board starts, or the encoder is
    /// absolute); 1 at the weight's end stop (a = 0); 2 at the counterweight's
    /// (a = lbar). With 1 or 2 the instrument gives no weight after a start
    /// until it is homed.
    HOMING = 18: ConfigKey::real("homing", "code", 0.0, (0.0, 2.0),
        "homing of the sliding length: 0 none (right from start), 1 at the weight's end stop, 2 at the counterweight's")
        .only(&[0.0, 1.0, 2.0]).whole();
    /// A centring spring's stiffness (N/m); 0: none.
    SPRING_N_PER_M = 19: ConfigKey::real("spring_n_per_m", "N/m", 0.0, (0.0, 1e6),
        "centring spring's stiffness, 0 for none (N/m)");
    /// The centring spring's rest length (m).
    SPRING_REST_M = 20: ConfigKey::real("spring_rest_m", "m", 0.25, (0.0, 100.0),
        "centring spring's rest length, from 0 to lbar (m)");
    /// The sliding length at the length encoder's index mark (m): learned at
    /// the first pass over the mark after homing at a stop, and stored, so
    /// that after a start one pass over the mark homes the instrument (no
    /// push to the stop); negative: none known (no mark, or not learned yet).
    INDEX_A_M = 21: ConfigKey::real("index_a_m", "m", -1.0, (-1.0, 100.0),
        "sliding length at the length encoder's index mark, learned after homing and stored; -1 none known (m)");
    /// Sleeve length l* (m).
    L_STAR_M = 22: ConfigKey::real("l_star_m", "m", 0.1, (POSITIVE, 100.0),
        "length of the sleeve (m)").cal();
    /// Zero offset of the left-tip encoder (rad).
    PSI0_OFFSET_RAD = 23: ConfigKey::real("psi0_offset_rad", "rad", 0.0, (-10.0, 10.0),
        "zero offset of the left-tip encoder: psi0 = dir code 2 pi / 2^bits - offset (rad)").cal();
    /// Sense of rotation of the left-tip encoder (+1 or -1).
    PSI0_DIRECTION = 24: ConfigKey::real("psi0_direction", "1", 1.0, (-1.0, 1.0),
        "sense of rotation of the left-tip encoder, +1 or -1").only(&SENSE).whole().cal();
    /// Noise of one left-tip reading before quantisation (rad).
    PSI0_NOISE_RAD = 25: ConfigKey::real("psi0_noise_rad", "rad", 2e-4, (0.0, 1.0),
        "standard deviation of one left-tip reading before quantisation (rad)");
    /// Standard uncertainty of the left-tip offset (rad).
    PSI0_OFFSET_SIGMA_RAD = 26: ConfigKey::real("psi0_offset_sigma_rad", "rad", 0.0, (0.0, 1.0),
        "standard uncertainty of psi0_offset_rad from its calibration, a systematic error (rad)");
    /// Zero offset of the right-tip encoder (rad).
    PSIE_OFFSET_RAD = 27: ConfigKey::real("psie_offset_rad", "rad", 0.0, (-10.0, 10.0),
        "zero offset of the right-tip encoder: psie = dir code 2 pi / 2^bits - offset (rad)").cal();
    /// Sense of rotation of the right-tip encoder (+1 or -1).
    PSIE_DIRECTION = 28: ConfigKey::real("psie_direction", "1", 1.0, (-1.0, 1.0),
        "sense of rotation of the right-tip encoder, +1 or -1").only(&SENSE).whole().cal();
    /// Noise of one right-tip reading before quantisation (rad).
    PSIE_NOISE_RAD = 29: ConfigKey::real("psie_noise_rad", "rad", 2e-4, (0.0, 1.0),
        "standard deviation of one right-tip reading before quantisation (rad)");
    /// Standard uncertainty of the right-tip offset (rad).
    PSIE_OFFSET_SIGMA_RAD = 30: ConfigKey::real("psie_offset_sigma_rad", "rad", 0.0, (0.0, 1.0),
        "standard uncertainty of psie_offset_rad from its calibration, a systematic error (rad)");
    /// The sliding length at the reference count (m).
    QUAD_A_AT_ZERO_M = 31: ConfigKey::real("quad_a_at_zero_m", "m", 0.0, (-BIG, BIG),
        "sliding length at the reference count: a = a0 + dir (count + 1/2 - zero count) / counts_per_m (m)").cal();
    /// Sense of counting of the sliding-length encoder (+1 or -1).
    QUAD_DIRECTION = 32: ConfigKey::real("quad_direction", "1", 1.0, (-1.0, 1.0),
        "sense of counting of the sliding-length encoder, +1 or -1").only(&SENSE).whole().cal();
    /// Noise of the sliding length beyond the count's quantisation (m).
    QUAD_NOISE_M = 33: ConfigKey::real("quad_noise_m", "m", 0.0, (0.0, 100.0),
        "standard deviation of the sliding length beyond the count's quantisation: play, the reference (m)");
    /// Time constant of the angle filters once settled (s).
    FILTER_S = 34: ConfigKey::real("filter_s", "s", 0.5, (1e-3, 600.0),
        "time constant of the angle filters once settled (s)");
    /// Chi-square per degree of freedom above which readings disagree.
    MAX_CHI2 = 35: ConfigKey::real("max_chi2", "1", 25.0, (1e-3, BIG),
        "chi-square per degree of freedom above which the readings are 'inconsistent' (1)").keeps();
    /// Distance from either end of the rod reported as an end stop (m).
    END_MARGIN_M = 36: ConfigKey::real("end_margin_m", "m", 1e-3, (0.0, 50.0),
        "distance from either end of the travel reported as an end stop, up to lbar/2 (m)");
    /// Zero tracking band (scale intervals e).
    ZERO_TRACKING_BAND_E = 37: ConfigKey::real("zero_tracking_band_e", "e", 0.5, (0.0, 1e3),
        "zero tracking: while stable and within this many e of gross zero the zero follows the reading (e)").keeps();
    /// Zero tracking gain (1): 0 turns tracking off.
    ZERO_TRACKING_GAIN = 38: ConfigKey::real("zero_tracking_gain", "1", 0.01, (0.0, 1.0),
        "zero tracking: 0 off, else the fraction of the zero error corrected per sample, at most 0.5 e/s and 4 % of Max in all (1)").keeps();
    /// Whether the sliding-length encoder has an index mark: 0 none (the
    /// index input is ignored, as a floating pin would give noise edges),
    /// 1 one mark on the scale.
    QUAD_INDEX = 39: ConfigKey::real("quad_index", "code", 0.0, (0.0, 1.0),
        "index mark of the sliding-length encoder: 0 none (its input ignored), 1 one mark on the scale")
        .only(&[0.0, 1.0]).whole();
    /// Initial zero at power-up (OIML R76 4.5.1): 0 off (the stored zero
    /// is in force after a start), 1 on (the first stable reading after a
    /// start becomes the zero and the tare is cleared, if within 20 % of
    /// Max of the adjusted zero).
    INITIAL_ZERO = 40: ConfigKey::real("initial_zero", "code", 0.0, (0.0, 1.0),
        "initial zero at power-up: 0 off (the stored zero stays), 1 the first stable reading within 20 % of Max of the adjusted zero becomes the zero")
        .only(&[0.0, 1.0]).whole().keeps();
    /// The local gravity the last calibration weighed its masses at
    /// (m/s^2); 0 when it was given forces (or none is known).
    CALIBRATION_GRAVITY_MPS2 = 41: ConfigKey::real("calibration_gravity_mps2", "m/s^2", 0.0, (0.0, 30.0),
        "local gravity the calibration's masses were weighed at, written by calibrate; 0 none (m/s^2)").keeps();
    /// Correlation of the calibration's errors of B and of the left-tip
    /// offset (the calibrate fit's).
    B_PSI0_OFFSET_CORR = 42: ConfigKey::real("b_psi0_offset_corr", "1", 0.0, (-1.0, 1.0),
        "correlation of the calibration's errors of B and psi0_offset_rad, from the calibrate fit (1)");
    /// Correlation of the calibration's errors of B and of the right-tip
    /// offset.
    B_PSIE_OFFSET_CORR = 43: ConfigKey::real("b_psie_offset_corr", "1", 0.0, (-1.0, 1.0),
        "correlation of the calibration's errors of B and psie_offset_rad, from the calibrate fit (1)");
    /// Correlation of the calibration's errors of the two offsets.
    OFFSETS_CORR = 44: ConfigKey::real("offsets_corr", "1", 0.0, (-1.0, 1.0),
        "correlation of the calibration's errors of psi0_offset_rad and psie_offset_rad, from the calibrate fit (1)");
}

/// The key of this name.
pub fn by_name(name: &str) -> Option<ConfigKey> {
    KEYS.iter().find(|k| k.name == name).copied()
}

/// The key of this number.
pub fn by_id(id: u8) -> Option<ConfigKey> {
    KEYS.iter().find(|k| k.id == id).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_is_well_formed() {
        for (i, k) in KEYS.iter().enumerate() {
            assert_eq!(k.id as usize, i + 1, "{}: numbered in order from 1", k.name);
            assert!(
                k.accepts(k.default),
                "{}: its default in its domain",
                k.name
            );
            assert!(k.min <= k.max && !k.about.is_empty() && !k.unit.is_empty());
            assert_eq!(by_name(k.name), Some(*k));
            assert_eq!(KEYS.iter().filter(|o| o.name == k.name).count(), 1);
        }
        assert_eq!(by_id(0), None);
        assert_eq!(by_id(KEYS.len() as u8 + 1), None);
        let b = by_id(B_NM2).unwrap();
        assert!(b.calibration && b.clears_zero_tare && !b.integer);
        let unit = by_id(DISPLAY_UNIT).unwrap();
        assert!(!unit.calibration && !unit.clears_zero_tare);
        assert!(unit.accepts(4.0) && !unit.accepts(4.5) && !unit.accepts(5.0));
        let dir = by_id(QUAD_DIRECTION).unwrap();
        assert!(dir.accepts(-1.0) && dir.accepts(1.0) && !dir.accepts(0.0));
        assert!(!by_id(PSI0_BITS).unwrap().accepts(12.5));
        // 1200 baud does not fit the STM32's USART divisor: none.
        let baud = by_id(BAUD).unwrap();
        assert!(!baud.accepts(1200.0) && baud.accepts(2400.0) && baud.accepts(115_200.0));
        assert!(!by_id(ALPHA_RAD).unwrap().accepts(f64::NAN));
    }
}
