//! The simulator as the sensor source (feature `sim`): what a board without
//! encoders (the emulated one, the desktop's virtual instrument) feeds the
//! application in place of its drivers.
//!
//! The sliding length is taken as the simulator's true quadrature count,
//! i.e. as a hardware timer in encoder mode would decode the A/B lines
//! without faults; angle readings keep their own rate, noise and faults.

use crate::pipeline::{AngleSample, RawSample};
use elastica_sim::Sample;
use elastica_sim::sensors::AngleReading;

fn angle(r: AngleReading) -> Option<AngleSample> {
    r.fresh.then_some(AngleSample {
        code: r.code,
        valid: r.valid,
    })
}

/// The raw sample the drivers would have produced for this simulator tick.
pub fn raw_sample(s: &Sample) -> RawSample {
    RawSample {
        psi0: angle(s.psi0),
        psie: angle(s.psie),
        quad_count: s.truth.quad_count as i32,
        quad_invalid: 0,
    }
}

/// The simulator's time as the application's millisecond clock.
pub fn now_ms(s: &Sample) -> u32 {
    let ms = libm::round(s.t_s * 1000.0);
    if ms.is_finite() && ms >= 0.0 {
        ms as u32
    } else {
        0
    }
}
