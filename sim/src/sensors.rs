//! Sensor models: absolute angle encoders (N-bit codes) at the tips and the
//! quadrature encoder on a, each with noise, offset, rate and faults.

use crate::events::Fault;
use crate::params::{AngleParams, QuadParams};
use crate::rng::Rng;
use core::f64::consts::TAU;

/// The code an ideal N-bit encoder gives for angle `x` (rad): nearest code,
/// wrapped into `[0, 2^bits)`.
pub fn angle_code(x: f64, bits: u8) -> u16 {
    let full = (1u32 << bits) as f64;
    let c = libm::floor(x / TAU * full + 0.5);
    let wrapped = c - full * libm::floor(c / full);
    wrapped as u16
}

/// The angle (rad) at the centre of a code.
pub fn code_angle(code: u16, bits: u8) -> f64 {
    code as f64 * TAU / (1u32 << bits) as f64
}

/// One angle reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AngleReading {
    /// The code (or the last one if not valid).
    pub code: u16,
    /// False during a dropout.
    pub valid: bool,
    /// True on the row where a new sample was taken.
    pub fresh: bool,
}

/// An absolute angle encoder sampling at its own rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleEncoder {
    /// Its parameters.
    pub params: AngleParams,
    fault: Fault,
    last: AngleReading,
    next_t: f64,
}

impl AngleEncoder {
    /// A healthy encoder whose first sample is at t = 0.
    pub fn new(params: AngleParams) -> Self {
        AngleEncoder {
            params,
            fault: Fault::Clear,
            last: AngleReading {
                code: 0,
                valid: false,
                fresh: false,
            },
            next_t: 0.0,
        }
    }

    /// Starts or clears a fault.
    pub fn set_fault(&mut self, f: Fault) {
        self.fault = f;
    }

    /// The reading at time `t` (s) for the true angle `psi` (rad): a new
    /// sample when one is due, else the held one (not fresh).
    pub fn read(&mut self, t: f64, psi: f64, rng: &mut Rng) -> AngleReading {
        if t + 1e-12 < self.next_t {
            return AngleReading {
                fresh: false,
                ..self.last
            };
        }
        self.next_t += 1.0 / self.params.rate_hz;
        let p = self.params;
        // Draw the noise every sample so that faults do not shift the
        // random stream of the healthy periods.
        let noise = rng.gaussian() * p.noise_rad;
        let garbage = rng.next_u64() as u16 & ((1u32 << p.bits) - 1) as u16;
        let glitch_draw = rng.uniform();
        let r = match self.fault {
            Fault::Stuck => AngleReading {
                fresh: true,
                ..self.last
            },
            Fault::StuckFlagged => AngleReading {
                code: self.last.code,
                valid: false,
                fresh: true,
            },
            Fault::Dropout => AngleReading {
                code: self.last.code,
                valid: false,
                fresh: true,
            },
            Fault::Glitches(q) if glitch_draw < q => AngleReading {
                code: garbage,
                valid: true,
                fresh: true,
            },
            _ => AngleReading {
                code: angle_code(psi + p.offset_rad + noise, p.bits),
                valid: true,
                fresh: true,
            },
        };
        self.last = r;
        r
    }
}

/// The A/B levels for a count (x4 decoding): 00, 10, 11, 01, ... for
/// increasing counts (A leads B).
pub fn quad_levels(count: i64) -> (bool, bool) {
    match count.rem_euclid(4) {
        0 => (false, false),
        1 => (true, false),
        2 => (true, true),
        _ => (false, true),
    }
}

/// The incremental encoder on the sliding length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadEncoder {
    /// Its parameters.
    pub params: QuadParams,
    fault: Fault,
    out: (bool, bool),
}

impl QuadEncoder {
    /// A healthy encoder.
    pub fn new(params: QuadParams) -> Self {
        QuadEncoder {
            params,
            fault: Fault::Clear,
            out: (false, false),
        }
    }

    /// Starts or clears a fault.
    pub fn set_fault(&mut self, f: Fault) {
        self.fault = f;
    }

    /// The true count at sliding length `a` (m).
    pub fn count(&self, a: f64) -> i64 {
        libm::floor(a * self.params.counts_per_m) as i64 + self.params.offset_counts
    }

    /// The count of the index mark's cell, if the encoder has one.
    pub fn index_count(&self) -> Option<i64> {
        (self.params.index_at_m >= 0.0).then(|| self.count(self.params.index_at_m))
    }

    /// The A/B lines at this sample for sliding length `a`.
    pub fn read(&mut self, a: f64, rng: &mut Rng) -> (bool, bool) {
        let truth = quad_levels(self.count(a));
        let draw = rng.uniform();
        let miss = rng.uniform();
        self.out = match self.fault {
            Fault::Stuck | Fault::StuckFlagged => self.out,
            Fault::Dropout => (false, false),
            // An invalid transition: both lines flip at once.
            Fault::Glitches(q) if draw < q => (!self.out.0, !self.out.1),
            Fault::Missed(q) if truth != self.out && miss < q => self.out,
            _ => truth,
        };
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_and_wrap() {
        assert_eq!(angle_code(0.0, 12), 0);
        assert_eq!(angle_code(TAU * 0.25, 12), 1024);
        assert_eq!(angle_code(-1e-9, 14), 0);
        assert_eq!(angle_code(TAU - 1e-9, 14), 0);
        assert_eq!(angle_code(TAU * 0.5 + 0.4 * TAU / 4096.0, 12), 2048);
        assert!((code_angle(1024, 12) - TAU / 4.0).abs() < 1e-15);
    }

    #[test]
    fn quadrature_is_a_gray_sequence() {
        for c in -8..8 {
            let (a, b) = quad_levels(c);
            let (a2, b2) = quad_levels(c + 1);
            assert_eq!(
                (a != a2) as u8 + (b != b2) as u8,
                1,
                "exactly one line changes per count"
            );
        }
    }
}
