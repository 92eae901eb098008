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
    /// The count at the reference position.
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
