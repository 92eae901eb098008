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

/// Sleeve inclination from the vertical (rad).
pub const ALPHA_RAD: u8 = 1;
/// Counterweight (N).
pub const P1_N: u8 = 2;
/// Bending stiffness (N m^2).
pub const B_NM2: u8 = 3;
/// Free length outside the sleeve (m).
pub const LBAR_M: u8 = 4;
/// Scale interval e (N).
pub const SCALE_INTERVAL_N: u8 = 5;
/// Stability band (scale intervals e).
pub const STABLE_BAND_E: u8 = 6;
/// The sleeve's breakaway friction (N).
pub const MAX_FRICTION_N: u8 = 7;
/// Relative standard uncertainty of B (calibration and untracked drift).
pub const B_REL_SIGMA: u8 = 8;
/// Capacity Max (N).
pub const CAPACITY_N: u8 = 9;
/// Stability window (s).
pub const STABLE_WINDOW_S: u8 = 10;

/// Local gravity (m/s^2): turns the weight into a mass for display.
pub const GRAVITY_MPS2: u8 = 11;
/// Display unit of MT-SICS weights (a [`crate::unit::Unit`] code: 0 g,
/// 1 kg, 2 mg, 3 N, 4 mN).
pub const DISPLAY_UNIT: u8 = 12;
/// Baud rate of the board's serial line (8N1), in force from the next
/// start.
pub const BAUD: u8 = 13;

/// Resolution of the left-tip angle encoder (bits, 8 to 16).
pub const PSI0_BITS: u8 = 14;
/// Resolution of the right-tip angle encoder (bits, 8 to 16).
pub const PSIE_BITS: u8 = 15;
/// Scale of the sliding-length encoder (counts per metre).
pub const QUAD_COUNTS_PER_M: u8 = 16;
/// The sliding-length count at the reference a = 0 (counts), used when
/// the count is right from start (`homing` 0).
pub const QUAD_ZERO_COUNT: u8 = 17;
/// Homing of the sliding length: 0 none (the count is right from start:
/// the rod sits at the reference when the board starts, or the encoder is
/// absolute); 1 at the weight's end stop (a = 0); 2 at the counterweight's
/// (a = lbar). With 1 or 2 the instrument gives no weight after a start
/// until it is homed.
pub const HOMING: u8 = 18;

/// A centring spring's stiffness (N/m); 0: none.
pub const SPRING_N_PER_M: u8 = 19;
/// The centring spring's rest length (m).
pub const SPRING_REST_M: u8 = 20;
/// The sliding length at the length encoder's index mark (m): learned at
/// the first pass over the mark after homing at a stop, and stored, so
/// that after a start one pass over the mark homes the instrument (no
/// push to the stop); negative: none known (no mark, or not learned yet).
pub const INDEX_A_M: u8 = 21;

/// The baud rates a board offers.
pub const BAUD_RATES: [f64; 8] = [
    1200.0, 2400.0, 4800.0, 9600.0, 19200.0, 38400.0, 57600.0, 115200.0,
];

/// Every key, in number order.
pub const KEYS: [ConfigKey; 21] = [
    ConfigKey {
        id: ALPHA_RAD,
        name: "alpha_rad",
        about: "sleeve inclination from the vertical (rad)",
        min: 0.0,
        max: core::f64::consts::FRAC_PI_2,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: P1_N,
        name: "p1_n",
        about: "counterweight (N)",
        min: POSITIVE,
        max: 1e6,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: B_NM2,
        name: "b_nm2",
        about: "bending stiffness (N m^2)",
        min: POSITIVE,
        max: 1e6,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: LBAR_M,
        name: "lbar_m",
        about: "free length outside the sleeve (m)",
        min: POSITIVE,
        max: 100.0,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: SCALE_INTERVAL_N,
        name: "scale_interval_n",
        about: "scale interval e (N)",
        min: 1e-9,
        max: 1e6,
        values: &[],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: STABLE_BAND_E,
        name: "stable_band_e",
        about: "spread of a stable reading over the stability window (scale intervals e)",
        min: 1e-3,
        max: 1e3,
        values: &[],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: MAX_FRICTION_N,
        name: "max_friction_n",
        about: "breakaway friction of the sleeve: a larger held force is 'inconsistent' (N)",
        min: 1e-9,
        max: 1e6,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: B_REL_SIGMA,
        name: "b_rel_sigma",
        about: "relative standard uncertainty of B, calibration and untracked drift (1)",
        min: 0.0,
        max: 0.5,
        values: &[],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: CAPACITY_N,
        name: "capacity_n",
        about: "capacity Max: above Max + 9 e the reading is over range (N)",
        min: 1e-9,
        max: 1e6,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: STABLE_WINDOW_S,
        name: "stable_window_s",
        about: "stability window (s)",
        min: 1e-3,
        max: 60.0,
        values: &[],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: GRAVITY_MPS2,
        name: "gravity_mps2",
        about: "local gravity: MT-SICS weights in g, kg, mg are the weight divided by it (m/s^2)",
        min: 1.0,
        max: 30.0,
        values: &[],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: DISPLAY_UNIT,
        name: "display_unit",
        about: "unit of MT-SICS weights: 0 g, 1 kg, 2 mg, 3 N, 4 mN (the host also takes the symbol)",
        min: 0.0,
        max: 4.0,
        values: &[0.0, 1.0, 2.0, 3.0, 4.0],
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: BAUD,
        name: "baud",
        about: "baud rate of the board's serial line, 8N1, from the next start (1200 to 115200)",
        min: 1200.0,
        max: 115200.0,
        values: &BAUD_RATES,
        clears_zero_tare: false,
        integer: false,
    },
    ConfigKey {
        id: PSI0_BITS,
        name: "psi0_bits",
        about: "resolution of the left-tip angle encoder (bits, 8 to 16)",
        min: 8.0,
        max: 16.0,
        values: &[],
        clears_zero_tare: true,
        integer: true,
    },
    ConfigKey {
        id: PSIE_BITS,
        name: "psie_bits",
        about: "resolution of the right-tip angle encoder (bits, 8 to 16)",
        min: 8.0,
        max: 16.0,
        values: &[],
        clears_zero_tare: true,
        integer: true,
    },
    ConfigKey {
        id: QUAD_COUNTS_PER_M,
        name: "quad_counts_per_m",
        about: "scale of the sliding-length encoder (counts/m)",
        min: 1.0,
        max: 1e9,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: QUAD_ZERO_COUNT,
        name: "quad_zero_count",
        about: "sliding-length count at a = 0 when the count is right from start, homing 0 (counts)",
        min: -2_147_483_648.0,
        max: 2_147_483_647.0,
        values: &[],
        clears_zero_tare: true,
        integer: true,
    },
    ConfigKey {
        id: HOMING,
        name: "homing",
        about: "homing of the sliding length: 0 none (right from start), 1 at the weight's end stop, 2 at the counterweight's",
        min: 0.0,
        max: 2.0,
        values: &[0.0, 1.0, 2.0],
        clears_zero_tare: true,
        integer: true,
    },
    ConfigKey {
        id: SPRING_N_PER_M,
        name: "spring_n_per_m",
        about: "centring spring's stiffness, 0 for none (N/m)",
        min: 0.0,
        max: 1e6,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: SPRING_REST_M,
        name: "spring_rest_m",
        about: "centring spring's rest length, from 0 to lbar (m)",
        min: 0.0,
        max: 100.0,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
    ConfigKey {
        id: INDEX_A_M,
        name: "index_a_m",
        about: "sliding length at the length encoder's index mark, learned after homing and stored; -1 none known (m)",
        min: -1.0,
        max: 100.0,
        values: &[],
        clears_zero_tare: true,
        integer: false,
    },
];

/// The key of this name.
pub fn by_name(name: &str) -> Option<ConfigKey> {
    KEYS.iter().find(|k| k.name == name).copied()
}

/// The key of this number.
pub fn by_id(id: u8) -> Option<ConfigKey> {
    KEYS.iter().find(|k| k.id == id).copied()
}
