//! Zero and tare: the part of the pipeline's state that a user sets with a
//! command and expects to find again after a restart (stored as items of
//! the record, `crate::record::zero_items`), with the rules of each
//! command and of zero tracking, in one place.

/// Zero and tare of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZeroTare {
    /// The gross weight that reads as zero (N).
    pub zero_n: f64,
    /// The tare, on top of the zero (N); 0 when untared.
    pub tare_n: f64,
    /// Whether a Zero command has set `zero_n`.
    pub zeroed: bool,
    /// Whether a Tare command is in force (`tare_n` may then be 0).
    pub tared: bool,
}

/// A tare the instrument cannot take: negative, not finite or above the
/// capacity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BadTare;

impl ZeroTare {
    /// Zero at the gross weight `g` (N); any tare is cleared.
    pub fn zero_at(&mut self, g: f64) {
        *self = ZeroTare {
            zero_n: g,
            tare_n: 0.0,
            zeroed: true,
            tared: false,
        };
    }

    /// Tares the gross weight `g` (N): the tare is its part above the
    /// zero, from 0 (a net within half an interval `e_n` under zero shows
    /// as zero and tares as 0) to the capacity `max_n`; a negative net is
    /// refused (zero instead).
    pub fn tare_at(&mut self, g: f64, e_n: f64, max_n: f64) -> Result<(), BadTare> {
        let t = g - self.zero_n;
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
        g - self.zero_n - self.tare_n
    }

    /// How many fit sigmas the net weight carries: the reading's own, the
    /// zero's and the tare's (each taken from one reading).
    pub fn sigmas(&self) -> f64 {
        1.0 + f64::from(u8::from(self.zeroed)) + f64::from(u8::from(self.tared))
    }

    /// Zero tracking on a stable gross weight `g` (N): untared and within
    /// `band_n` of the zero, the zero moves toward it by `gain` of the
    /// difference.
    pub fn track(&mut self, g: f64, band_n: f64, gain: f64) {
        if !self.tared && (g - self.zero_n).abs() <= band_n {
            self.zero_n += gain * (g - self.zero_n);
        }
    }

    /// Whether both values are finite (a stored pair that is not is not
    /// restored).
    pub fn is_finite(&self) -> bool {
        self.zero_n.is_finite() && self.tare_n.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_tare_and_tracking() {
        let mut z = ZeroTare::default();
        z.zero_at(6.0);
        assert_eq!((z.zeroed, z.tared, z.net(6.5)), (true, false, 0.5));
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
        z.track(6.001, 0.005, 0.5);
        assert_eq!(z.zero_n, 6.0, "no tracking while tared");
        z.clear_tare();
        z.track(6.004, 0.005, 0.5);
        assert_eq!(z.zero_n, 6.002);
        z.track(6.1, 0.005, 0.5);
        assert_eq!(z.zero_n, 6.002, "outside the band");
        assert_eq!(z.preset(-1.0, 12.0), Err(BadTare));
        assert_eq!(z.preset(f64::NAN, 12.0), Err(BadTare));
        assert_eq!(z.preset(13.0, 12.0), Err(BadTare));
        assert_eq!(z.preset(2.0, 12.0), Ok(()));
        z.zero_at(1.0);
        assert!(!z.tared && z.tare_n == 0.0, "a zero clears the tare");
    }
}
