//! Zero and tare: the part of the pipeline's state that a user sets with a
//! command and expects to find again after a restart (stored as items of
//! the record, `crate::record::zero_items`), with the rules of each
//! command and of zero tracking, in one place.

/// The zero-setting range: zero setting and zero tracking together move
/// the zero at most this fraction of Max from the adjusted zero (OIML R76,
/// 4.5.1: 4 %).
pub const ZERO_SETTING_RANGE: f64 = 0.04;

/// The initial zero-setting range at power-up: at most this fraction of
/// Max from the adjusted zero (OIML R76, 4.5.1: 20 %).
pub const INITIAL_ZERO_RANGE: f64 = 0.20;

/// The fastest zero tracking: this many scale intervals e per second
/// (OIML R76, 4.5.4: 0.5 e/s).
pub const MAX_TRACKING_E_PER_S: f64 = 0.5;

/// Zero and tare of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZeroTare {
    /// The gross weight a zero command (or the initial zero) set as zero
    /// (N): the stored zero, zero tracking not included.
    pub zero_n: f64,
    /// The tare, on top of the zero (N); 0 when untared.
    pub tare_n: f64,
    /// Whether a Zero command has set `zero_n`.
    pub zeroed: bool,
    /// Whether a Tare command is in force (`tare_n` may then be 0).
    pub tared: bool,
    /// The adjusted zero (N): the gross weight of the first zero after the
    /// instrument's adjustment (its calibration and scale; a change of any
    /// key that clears the zero is a new adjustment). The zero-setting
    /// ranges are measured from it. `None` until that zero.
    pub adjusted_n: Option<f64>,
    /// What zero tracking has added to `zero_n` since the last zero (N):
    /// kept in RAM only, never stored (after a restart it is 0).
    pub tracking_n: f64,
}

/// A tare the instrument cannot take: negative, not finite or above the
/// capacity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BadTare;

/// A zero the instrument cannot set: the gross weight is outside the
/// zero-setting range around the adjusted zero (or not finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutOfZeroRange {
    /// Whether the load is above the range (else below it).
    pub above: bool,
}

impl ZeroTare {
    /// The zero in force (N): the stored zero and what tracking added.
    pub fn zero_in_force(&self) -> f64 {
        self.zero_n + self.tracking_n
    }

    /// Whether zeroing at the gross weight `g` (N) stays within `fraction`
    /// of the capacity `max_n` (N) of the adjusted zero (always, before
    /// the first zero).
    pub fn check_range(&self, g: f64, fraction: f64, max_n: f64) -> Result<(), OutOfZeroRange> {
        let off = g - self.adjusted_n.unwrap_or(g);
        if !off.is_finite() {
            return Err(OutOfZeroRange { above: false });
        }
        if off.abs() > fraction * max_n {
            return Err(OutOfZeroRange { above: off > 0.0 });
        }
        Ok(())
    }

    /// Zero at the gross weight `g` (N), within the zero-setting range (4 %
    /// of `max_n`) of the adjusted zero; any tare is cleared. The first
    /// zero after an adjustment sets the adjusted zero.
    pub fn zero_at(&mut self, g: f64, max_n: f64) -> Result<(), OutOfZeroRange> {
        self.check_range(g, ZERO_SETTING_RANGE, max_n)?;
        self.set_zero(g);
        Ok(())
    }

    /// The initial zero at power-up at the gross weight `g` (N): as a zero
    /// command, within the initial range (20 % of `max_n`) instead.
    pub fn initial_zero(&mut self, g: f64, max_n: f64) -> Result<(), OutOfZeroRange> {
        self.check_range(g, INITIAL_ZERO_RANGE, max_n)?;
        self.set_zero(g);
        Ok(())
    }

    fn set_zero(&mut self, g: f64) {
        *self = ZeroTare {
            zero_n: g,
            tare_n: 0.0,
            zeroed: true,
            tared: false,
            adjusted_n: Some(self.adjusted_n.unwrap_or(g)),
            tracking_n: 0.0,
        };
    }

    /// Tares the gross weight `g` (N): the tare is its part above the
    /// zero, from 0 (a net within half an interval `e_n` under zero shows
    /// as zero and tares as 0) to the capacity `max_n`; a negative net is
    /// refused (zero instead).
    pub fn tare_at(&mut self, g: f64, e_n: f64, max_n: f64) -> Result<(), BadTare> {
        let t = g - self.zero_in_force();
        if !(t >= -0.5 * e_n && t <= max_n) {
            return Err(BadTare);
        }
        self.tare_n = t.max(0.0);
        // Tared even when the load is the zero itself (tare_n 0).
        self.tared = true;
        Ok(())
    }

    /// Presets a known tare (N), from 0 to the capacity `max_n`.
    pub fn preset(&mut self, tare_n: f64, max_n: f64) -> Result<(), BadTare> {
        if !(tare_n >= 0.0 && tare_n <= max_n) {
            return Err(BadTare);
        }
        self.tare_n = tare_n;
        self.tared = true;
        Ok(())
    }

    /// Removes the tare.
    pub fn clear_tare(&mut self) {
        self.tare_n = 0.0;
        self.tared = false;
    }

    /// The net weight of the gross weight `g` (N).
    pub fn net(&self, g: f64) -> f64 {
        g - self.zero_in_force() - self.tare_n
    }

    /// How many fit sigmas the net weight carries: the reading's own, the
    /// zero's and the tare's (each taken from one reading).
    pub fn sigmas(&self) -> f64 {
        1.0 + f64::from(u8::from(self.zeroed)) + f64::from(u8::from(self.tared))
    }

    /// Zero tracking (OIML R76, 4.5.4) on a stable gross weight `g` (N):
    /// only with the gross weight within `band_n` of the zero in force
    /// (the display at zero, or at the negative net of the tare when tared:
    /// gross zero), the zero moves toward it by `gain` of the difference,
    /// at most `max_step_n` (N) at a time, and never beyond the
    /// zero-setting range (4 % of `max_n`) of the adjusted zero. Only
    /// [`ZeroTare::tracking_n`] changes: the stored zero does not.
    pub fn track(&mut self, g: f64, band_n: f64, gain: f64, max_step_n: f64, max_n: f64) {
        let d = g - self.zero_in_force();
        if !(d.abs() <= band_n && max_step_n >= 0.0) {
            return;
        }
        // core's clamp: f64::clamp's panic path would link float
        // formatting into the board image (18 KB).
        let step = elastica_core::clamp(gain * d, -max_step_n, max_step_n);
        let z = self.zero_in_force() + step;
        let lim = ZERO_SETTING_RANGE * max_n;
        let z = match self.adjusted_n {
            Some(a) => elastica_core::clamp(z, a - lim, a + lim),
            None => z,
        };
        if z.is_finite() {
            self.tracking_n = z - self.zero_n;
        }
    }

    /// Whether every value is finite (a stored set that is not is not
    /// restored).
    pub fn is_finite(&self) -> bool {
        self.zero_n.is_finite()
            && self.tare_n.is_finite()
            && self.tracking_n.is_finite()
            && self.adjusted_n.is_none_or(f64::is_finite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_tare_and_tracking() {
        let mut z = ZeroTare::default();
        z.zero_at(6.0, 12.0).unwrap();
        assert_eq!((z.zeroed, z.tared, z.net(6.5)), (true, false, 0.5));
        assert_eq!(
            z.adjusted_n,
            Some(6.0),
            "the first zero is the adjusted zero"
        );
        assert_eq!(
            z.tare_at(5.996, 0.01, 12.0),
            Ok(()),
            "within half an e under zero"
        );
        assert_eq!((z.tare_n, z.tared), (0.0, true));
        assert_eq!(z.tare_at(5.9, 0.01, 12.0), Err(BadTare), "a negative net");
        assert_eq!(z.tare_at(6.5, 0.01, 12.0), Ok(()));
        assert_eq!(z.net(7.0), 0.5);
        assert_eq!(z.sigmas(), 3.0);
        z.track(6.5, 0.005, 0.5, 1.0, 12.0);
        assert_eq!(z.zero_in_force(), 6.0, "no tracking at the tared load");
        // Tared, at gross zero (net -tare): tracking is allowed (R76 4.5.4).
        z.track(6.004, 0.005, 0.5, 1.0, 12.0);
        assert_eq!(z.zero_in_force(), 6.002);
        assert_eq!(z.zero_n, 6.0, "tracking never moves the stored zero");
        z.clear_tare();
        z.track(6.1, 0.005, 0.5, 1.0, 12.0);
        assert_eq!(z.zero_in_force(), 6.002, "outside the band");
        // At most max_step_n a step.
        z.track(6.006, 0.005, 1.0, 0.001, 12.0);
        assert!((z.zero_in_force() - 6.003).abs() < 1e-12);
        assert_eq!(z.preset(-1.0, 12.0), Err(BadTare));
        assert_eq!(z.preset(f64::NAN, 12.0), Err(BadTare));
        assert_eq!(z.preset(13.0, 12.0), Err(BadTare));
        assert_eq!(z.preset(2.0, 12.0), Ok(()));
        z.zero_at(6.3, 12.0).unwrap();
        assert!(
            !z.tared && z.tare_n == 0.0 && z.tracking_n == 0.0,
            "a zero clears the tare and tracking"
        );
        assert_eq!(
            z.adjusted_n,
            Some(6.0),
            "later zeros keep the adjusted zero"
        );
    }

    #[test]
    fn the_zero_setting_ranges_hold() {
        let (max, a) = (12.0, 6.0);
        let mut z = ZeroTare::default();
        z.zero_at(a, max).unwrap();
        // 4 % of 12 N is 0.48 N either way.
        assert_eq!(
            z.zero_at(a + 0.49, max),
            Err(OutOfZeroRange { above: true })
        );
        assert_eq!(
            z.zero_at(a - 0.49, max),
            Err(OutOfZeroRange { above: false })
        );
        assert_eq!(z.zero_n, a, "a refused zero changes nothing");
        assert!(z.zero_at(a + 0.47, max).is_ok());
        assert_eq!(
            z.zero_at(f64::NAN, max),
            Err(OutOfZeroRange { above: false })
        );
        // Tracking stops at the range's edge.
        for _ in 0..1000 {
            z.track(a + 0.5, 1.0, 1.0, 0.01, max);
        }
        assert!((z.zero_in_force() - (a + 0.48)).abs() < 1e-12);
        // The initial zero has 20 %: 2.4 N.
        assert!(z.initial_zero(a + 2.3, max).is_ok());
        assert_eq!(
            z.initial_zero(a + 2.5, max),
            Err(OutOfZeroRange { above: true })
        );
        // Before any adjusted zero, any zero is in range.
        let mut fresh = ZeroTare::default();
        assert!(fresh.zero_at(100.0, max).is_ok());
    }
}
