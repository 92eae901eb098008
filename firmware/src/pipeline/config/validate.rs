//! The one validation of a configuration, used by every path (a
//! pipeline, a stored record, a request, the host before it sends).

use super::{Config, ConfigError};
use elastica_core::Scale;
use elastica_proto::config_key::KEYS;

/// The fewest scale intervals e up to the capacity Max: OIML R76's
/// smallest number of verification intervals n = Max/e for classes II
/// to IIII (class I needs 50,000); a coarser e would show a few steps.
pub const MIN_INTERVALS: f64 = 100.0;

/// The largest flexibility B/(P1 lbar^2) the instrument's tables reach,
/// short of core's `MAX_FLEXIBILITY` (core's `Scale` checks the lower
/// end, `MIN_FLEXIBILITY`).
pub const MAX_TABLE_FLEXIBILITY: f64 = 1e4;

/// Readings of one code in a row beyond which a frozen tip encoder is
/// told too late to trust its codes alone: at 100 Hz, a second.
pub const FROZEN_CHECK_MAX_READINGS: u32 = 100;

/// What a valid configuration still deserves a word about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Warning {
    /// A tip encoder's declared noise is too small for the frozen-code
    /// check: a healthy one can repeat a code longer than
    /// [`FROZEN_CHECK_MAX_READINGS`], so a frozen one shows only after
    /// `readings` identical codes (`u32::MAX`: never). Its own error flag
    /// and diagnostics, read by the board, are then what tells it.
    FrozenCheckSlow {
        /// The encoder's key prefix: `psi0` or `psie`.
        tip: &'static str,
        /// Identical readings after which stability is held off.
        readings: u32,
        /// The declared noise in codes.
        noise_codes: f64,
    },
}

impl Config {
    /// The warnings of a configuration that validates: a tip encoder too
    /// quiet for the frozen-code check ([`Warning::FrozenCheckSlow`]).
    pub fn warnings(&self) -> impl Iterator<Item = Warning> + use<> {
        let check = |tip: &'static str, cal: &super::AngleCal| {
            let m = crate::pipeline::angle::AngleModel::new(*cal, 0.0, 4.0, 1.0);
            let readings = m.hold_off_run();
            (readings > FROZEN_CHECK_MAX_READINGS).then(|| Warning::FrozenCheckSlow {
                tip,
                readings,
                noise_codes: cal.noise_rad / super::code_rad(cal.bits),
            })
        };
        [check("psi0", &self.psi0), check("psie", &self.psie)]
            .into_iter()
            .flatten()
    }

    /// The scale of the configuration's rod and sleeve, as core's `Scale`
    /// checks it: the part of [`Config::validate`] that makes its result
    /// (for a configuration it validated before).
    pub fn scale(&self) -> Result<Scale, ConfigError> {
        Ok(Scale::new(
            self.alpha_rad,
            self.p1_n,
            self.b_nm2,
            self.lbar_m,
            self.l_star_m,
        )?)
    }

    /// Checks every value against its domain, once for every path: each
    /// configuration key against its range in
    /// `elastica_proto::config_key`, the scale through core's `Scale`
    /// (which it returns), the rod's flexibility up to
    /// [`MAX_TABLE_FLEXIBILITY`], and the checks across keys (lengths
    /// within the travel, the scale interval against the capacity and the
    /// display). Nothing else decides whether a configuration may be used.
    pub fn validate(&self) -> Result<Scale, ConfigError> {
        for k in KEYS.iter() {
            if !self.get_key(k.id).is_some_and(|v| k.accepts(v)) {
                return Err(ConfigError::Field(k.name));
            }
        }
        let scale = self.scale()?;
        let f = |ok: bool, name: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(ConfigError::Field(name))
            }
        };
        // The calibration's correlations make a covariance (a correlation
        // matrix with no negative eigenvalue: its determinant not below 0).
        let [r1, r2, r3] = self.cal_corr;
        f(
            1.0 - r1 * r1 - r2 * r2 - r3 * r3 + 2.0 * r1 * r2 * r3 >= -1e-9,
            "offsets_corr",
        )?;
        let group = self.b_nm2 / (self.p1_n * self.lbar_m * self.lbar_m);
        f(group <= MAX_TABLE_FLEXIBILITY, "b_nm2")?;
        // Lengths along the travel, 0 to lbar.
        f(self.quad.noise_m <= self.lbar_m, "quad_noise_m")?;
        f(self.end_margin_m <= 0.5 * self.lbar_m, "end_margin_m")?;
        f(self.spring_rest_m <= self.lbar_m, "spring_rest_m")?;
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tip_encoder_too_quiet_for_the_frozen_check_is_said() {
        let mut c = Config::default();
        assert_eq!(c.warnings().count(), 0, "the default encoders dither");
        // 0.1 code of noise at 14 bits: a run of millions of one code is
        // healthy; 0.25 code: hundreds.
        c.psie.bits = 14;
        c.psie.noise_rad = 0.1 * super::super::code_rad(14);
        let mut w = c.warnings();
        let first = w.next();
        assert!(
            matches!(first, Some(Warning::FrozenCheckSlow { tip: "psie", readings, .. }) if readings > 1_000_000),
            "{first:?}"
        );
        assert_eq!(w.next(), None);
        c.psie.noise_rad = 0.25 * super::super::code_rad(14);
        assert!(matches!(
            c.warnings().next(),
            Some(Warning::FrozenCheckSlow {
                readings: 150..=300,
                ..
            })
        ));
        c.psie.noise_rad = 0.5 * super::super::code_rad(14);
        assert_eq!(c.warnings().count(), 0);
    }

    #[test]
    fn refuses_every_value_out_of_its_domain() {
        let c = Config::default();
        assert!(c.validate().is_ok());
        for bad in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
            let mut d = c;
            d.scale_interval_n = bad;
            assert!(d.validate().is_err(), "scale interval {bad}");
        }
        let mut d = c;
        d.stable_band_e = -1.0;
        assert_eq!(d.validate(), Err(ConfigError::Field("stable_band_e")));
        d = c;
        d.psi0.bits = 17;
        assert_eq!(d.validate(), Err(ConfigError::Field("psi0_bits")));
        d = c;
        d.quad.direction = 0;
        assert_eq!(d.validate(), Err(ConfigError::Field("quad_direction")));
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
        // Across keys: the spring's rest beyond the travel.
        d = c;
        d.spring_rest_m = 0.6;
        assert_eq!(d.validate(), Err(ConfigError::Field("spring_rest_m")));
        d = c;
        d.scale_interval_n = 0.2;
        assert_eq!(d.validate(), Err(ConfigError::Field("scale_interval_n")));
        // Correlations of 0.9, 0.9 and -0.9 make no covariance.
        d = c;
        d.cal_corr = [0.9, 0.9, -0.9];
        assert_eq!(d.validate(), Err(ConfigError::Field("offsets_corr")));
        d.cal_corr = [0.9, -0.9, -0.8];
        assert!(d.validate().is_ok());
    }
}
