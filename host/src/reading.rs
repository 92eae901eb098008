//! A reading of the measurement stream as the host takes it: its net
//! weight with the two standard deviations the instrument declares
//! (combined, and repeatability), or none. The one place that reads a
//! weight off a Measurement, for every command, the display and the
//! gateway.

use elastica_proto::{Measurement, status};

/// A weight read, in N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighed {
    /// The net weight (N).
    pub net_n: f64,
    /// Its combined standard uncertainty (N), with the calibration's.
    pub sigma_n: f64,
    /// Its repeatability (N): the type A standard uncertainty, what
    /// repeated weighings of the load scatter by.
    pub repeat_sigma_n: f64,
}

/// The weight of a reading, unless it has none (`no_weight`) or a value
/// is not finite. The wire's single-precision values are widened at their
/// shortest decimal (0.0035 stays 0.0035, not 0.003499999...).
pub fn weighed(m: &Measurement) -> Option<Weighed> {
    let w = Weighed {
        net_n: wide(m.p2_n),
        sigma_n: wide(m.sigma_n),
        repeat_sigma_n: wide(m.repeat_sigma_n),
    };
    (m.status & status::NO_WEIGHT == 0
        && w.net_n.is_finite()
        && w.sigma_n.is_finite()
        && w.repeat_sigma_n.is_finite())
    .then_some(w)
}

/// A single-precision value as the f64 of its shortest decimal.
pub fn wide(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_weight_only_when_there_is_one() {
        let mut m = Measurement {
            t_ms: 0,
            p2_n: 6.0,
            sigma_n: 0.0035,
            repeat_sigma_n: 0.0004,
            status: status::STABLE,
        };
        let w = weighed(&m).unwrap();
        assert_eq!(
            (w.net_n, w.sigma_n, w.repeat_sigma_n),
            (6.0, 0.0035, 0.0004)
        );
        m.status = status::NO_WEIGHT;
        assert_eq!(weighed(&m), None);
        m.status = 0;
        m.repeat_sigma_n = f32::NAN;
        assert_eq!(weighed(&m), None);
    }
}
