//! Configuration and calibration of the instrument (all units in names).

/// Calibration of one absolute angle encoder: `psi = dir * code * 2 pi / 2^bits - offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleCal {
    /// Resolution (bits).
    pub bits: u8,
    /// Zero offset (rad).
    pub offset_rad: f64,
    /// +1 or -1: the sense of rotation.
    pub direction: i8,
    /// Standard deviation of one reading (rad).
    pub sigma_rad: f64,
}

/// Calibration of the sliding-length encoder: `a = a_at_zero + dir (count - zero_count) / counts_per_m`.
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
    /// Standard deviation of a (m).
    pub sigma_m: f64,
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
    /// A reading is stable when the window's spread is within this many e.
    pub stable_band_e: f64,
    /// Stability window (samples, at most 64).
    pub stable_window: u16,
    /// Exponential filter length (samples; 1 = no filtering).
    pub filter_samples: u16,
    /// Chi-square per degree of freedom above which readings are inconsistent.
    pub max_chi2: f64,
    /// Held axial force above which the sleeve cannot be trusted (N).
    pub max_friction_n: f64,
    /// Distance from either end of the rod treated as an end stop (m).
    pub end_margin_m: f64,
    /// Identical angle codes in a row that mean a stuck encoder.
    pub stuck_samples: u16,
    /// Invalid quadrature transitions per second that mean a faulty encoder.
    pub max_invalid_per_s: f64,
    /// Zero tracking: while stable and within this many e of zero, the zero
    /// follows the reading at `zero_tracking_gain` per sample.
    pub zero_tracking_band_e: f64,
    /// Fraction of the remaining zero error corrected per sample.
    pub zero_tracking_gain: f64,
}

impl Default for Config {
    /// The reference instrument of the simulator (alpha 30 deg, P1 5 N,
    /// B 0.1 N m^2, lbar 0.5 m, 14-bit encoders, 10,000 counts/m), e = 0.01 N.
    fn default() -> Self {
        let angle = AngleCal {
            bits: 14,
            offset_rad: 0.0,
            direction: 1,
            sigma_rad: 2.2e-4,
        };
        Config {
            alpha_rad: 30f64.to_radians(),
            p1_n: 5.0,
            b_nm2: 0.1,
            lbar_m: 0.5,
            l_star_m: 0.1,
            psi0: angle,
            psie: angle,
            quad: LengthCal {
                counts_per_m: 1e4,
                zero_count: 1000,
                a_at_zero_m: 0.0,
                direction: 1,
                sigma_m: 3e-5,
            },
            scale_interval_n: 0.01,
            stable_band_e: 2.0,
            stable_window: 50,
            filter_samples: 20,
            max_chi2: 25.0,
            max_friction_n: 3.0,
            end_margin_m: 1e-3,
            stuck_samples: 30,
            max_invalid_per_s: 2.0,
            zero_tracking_band_e: 0.5,
            zero_tracking_gain: 0.01,
        }
    }
}

/// Format version of [`Config::encode`]; bump when the layout changes.
pub const CONFIG_FORMAT: u16 = 1;

/// Encoded size of a [`Config`] (bytes).
pub const CONFIG_BYTES: usize = 8 * 20 + 6 * 2 + 4;

impl Config {
    /// The numbers of the configuration in a fixed order (f64 each).
    fn floats(&self) -> [f64; 20] {
        [
            self.alpha_rad,
            self.p1_n,
            self.b_nm2,
            self.lbar_m,
            self.l_star_m,
            self.psi0.offset_rad,
            self.psi0.sigma_rad,
            self.psie.offset_rad,
            self.psie.sigma_rad,
            self.quad.counts_per_m,
            self.quad.a_at_zero_m,
            self.quad.sigma_m,
            self.scale_interval_n,
            self.stable_band_e,
            self.max_chi2,
            self.max_friction_n,
            self.end_margin_m,
            self.max_invalid_per_s,
            self.zero_tracking_band_e,
            self.zero_tracking_gain,
        ]
    }

    /// Writes the configuration (little-endian) into `out`; returns the
    /// length, or `None` if `out` is shorter than [`CONFIG_BYTES`].
    pub fn encode(&self, out: &mut [u8]) -> Option<usize> {
        let out = out.get_mut(..CONFIG_BYTES)?;
        let mut at = 0;
        let mut put = |b: &[u8]| {
            out[at..at + b.len()].copy_from_slice(b);
            at += b.len();
        };
        for v in self.floats() {
            put(&v.to_le_bytes());
        }
        for v in [self.stable_window, self.filter_samples, self.stuck_samples] {
            put(&v.to_le_bytes());
        }
        put(&[
            self.psi0.bits,
            self.psie.bits,
            self.psi0.direction as u8,
            self.psie.direction as u8,
        ]);
        put(&(self.quad.direction as i16).to_le_bytes());
        put(&self.quad.zero_count.to_le_bytes());
        Some(CONFIG_BYTES)
    }

    /// Reads a configuration written by [`Config::encode`]; `None` for a
    /// wrong length or values out of their domains (the caller then keeps
    /// its defaults).
    pub fn decode(b: &[u8]) -> Option<Config> {
        if b.len() != CONFIG_BYTES {
            return None;
        }
        let f = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[8 * i..8 * i + 8]);
            f64::from_le_bytes(w)
        };
        let o = 160;
        let u16_at = |j: usize| u16::from_le_bytes([b[o + j], b[o + j + 1]]);
        let dir = |x: i8| if x == 1 || x == -1 { Some(x) } else { None };
        let c = Config {
            alpha_rad: f(0),
            p1_n: f(1),
            b_nm2: f(2),
            lbar_m: f(3),
            l_star_m: f(4),
            psi0: AngleCal {
                bits: b[o + 6],
                offset_rad: f(5),
                direction: dir(b[o + 8] as i8)?,
                sigma_rad: f(6),
            },
            psie: AngleCal {
                bits: b[o + 7],
                offset_rad: f(7),
                direction: dir(b[o + 9] as i8)?,
                sigma_rad: f(8),
            },
            quad: LengthCal {
                counts_per_m: f(9),
                zero_count: i32::from_le_bytes([b[o + 12], b[o + 13], b[o + 14], b[o + 15]]),
                a_at_zero_m: f(10),
                direction: dir(i16::from_le_bytes([b[o + 10], b[o + 11]]) as i8)?,
                sigma_m: f(11),
            },
            scale_interval_n: f(12),
            stable_band_e: f(13),
            stable_window: u16_at(0),
            filter_samples: u16_at(2),
            max_chi2: f(14),
            max_friction_n: f(15),
            end_margin_m: f(16),
            stuck_samples: u16_at(4),
            max_invalid_per_s: f(17),
            zero_tracking_band_e: f(18),
            zero_tracking_gain: f(19),
        };
        let finite = c.floats().iter().all(|v| v.is_finite());
        let bits_ok = (8..=16).contains(&c.psi0.bits) && (8..=16).contains(&c.psie.bits);
        (finite && bits_ok && c.quad.counts_per_m > 0.0 && c.scale_interval_n > 0.0).then_some(c)
    }
}
