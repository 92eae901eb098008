//! The routine test as a state machine, sans IO: readings in (device
//! time, net weight, sigma, stable), what to do next out (zero the empty
//! pan; a reading taken). The prompts, the link and the clock are the
//! caller's, so that the same routine runs for a person at the bench and
//! unattended on the virtual instrument's test-driven clock.
//!
//! The sequence: zero on the empty pan; the repeatability weight placed
//! and removed n times; each accuracy weight placed and removed once. A
//! placed load is read at its first stable reading within the acceptance
//! band of what was asked (so a reading of the pan before the weight
//! arrives is never taken), an empty pan at its first stable reading near
//! zero.

/// What the routine waits for now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// A stable empty pan, to be zeroed.
    Zero,
    /// Load `load_n` (N) on the pan: the repeatability weight (`Some(i)`,
    /// its i-th placing) or accuracy weight `w` (`None`, `w`).
    Place {
        /// The load asked for (N).
        load_n: f64,
        /// Its purpose.
        purpose: Purpose,
    },
    /// The pan emptied after the load `after_n` (N).
    Remove {
        /// The load just removed (N).
        after_n: f64,
        /// The purpose of that load.
        purpose: Purpose,
    },
}

/// Why a load is on the pan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Placing `i` (from 0) of the repeatability weight.
    Repeat(usize),
    /// Accuracy weight `w` (from 0).
    Accuracy(usize),
}

/// A reading the routine took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Taken {
    /// Device time (s).
    pub t_s: f64,
    /// The step it completes.
    pub step: Step,
    /// The net weight read (N).
    pub net_n: f64,
    /// Its standard uncertainty (N).
    pub sigma_n: f64,
}

/// What the caller is to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Zero the instrument now (then call [`Routine::zeroed`]).
    Zero,
    /// A reading was taken; the next step is [`Routine::step`].
    Took(Taken),
}

/// The routine test.
#[derive(Debug, Clone)]
pub struct Routine {
    steps: Vec<Step>,
    at: usize,
    /// The display interval (N): the acceptance bands are at least 10 d.
    d_n: f64,
    /// Every reading taken, in order.
    pub taken: Vec<Taken>,
    /// The device time of the last reading before the zero (s).
    pub zeroed_at_s: Option<f64>,
    last_t_s: f64,
}

impl Routine {
    /// The routine for the repeatability load `repeat_n` (N) placed
    /// `repeats` times and the accuracy loads `accuracy_n` (N), on an
    /// instrument of display interval `d_n` (N).
    pub fn new(repeat_n: f64, repeats: usize, accuracy_n: &[f64], d_n: f64) -> Routine {
        let mut steps = vec![Step::Zero];
        let loads = (0..repeats).map(|i| (repeat_n, Purpose::Repeat(i))).chain(
            accuracy_n
                .iter()
                .enumerate()
                .map(|(w, &l)| (l, Purpose::Accuracy(w))),
        );
        for (load_n, purpose) in loads {
            steps.push(Step::Place { load_n, purpose });
            steps.push(Step::Remove {
                after_n: load_n,
                purpose,
            });
        }
        Routine {
            steps,
            at: 0,
            d_n,
            taken: Vec::new(),
            zeroed_at_s: None,
            last_t_s: f64::NAN,
        }
    }

    /// The step waited for (`None` once done).
    pub fn step(&self) -> Option<Step> {
        self.steps.get(self.at).copied()
    }

    /// Steps done and in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.at, self.steps.len())
    }

    /// The band a reading is accepted in around `load_n` (N): a tenth of
    /// the load, at least 10 d.
    fn band(&self, load_n: f64) -> f64 {
        (0.1 * load_n.abs()).max(10.0 * self.d_n)
    }

    /// One reading: device time `t_s` (s), the net weight (N, `None` when
    /// the instrument gives none) with its sigma, and whether it is
    /// stable. What to do, if anything.
    pub fn on_reading(
        &mut self,
        t_s: f64,
        net: Option<(f64, f64)>,
        stable: bool,
    ) -> Option<Action> {
        self.last_t_s = t_s;
        let step = self.step()?;
        let (net_n, sigma_n) = net.filter(|(p, s)| p.is_finite() && s.is_finite())?;
        if !stable {
            return None;
        }
        let want = match step {
            Step::Zero => return Some(Action::Zero),
            Step::Place { load_n, .. } => (load_n, self.band(load_n)),
            Step::Remove { after_n, .. } => (0.0, self.band(after_n)),
        };
        if (net_n - want.0).abs() > want.1 {
            return None;
        }
        let t = Taken {
            t_s,
            step,
            net_n,
            sigma_n,
        };
        self.taken.push(t);
        self.at += 1;
        Some(Action::Took(t))
    }

    /// The instrument was zeroed (the answer to [`Action::Zero`]).
    pub fn zeroed(&mut self) {
        if self.step() == Some(Step::Zero) {
            self.at += 1;
            self.zeroed_at_s = Some(self.last_t_s);
        }
    }

    /// The repeatability readings (N).
    pub fn repeat_readings(&self) -> Vec<f64> {
        self.taken
            .iter()
            .filter(|t| {
                matches!(
                    t.step,
                    Step::Place {
                        purpose: Purpose::Repeat(_),
                        ..
                    }
                )
            })
            .map(|t| t.net_n)
            .collect()
    }

    /// The reading of accuracy weight `w` (N), once taken.
    pub fn accuracy_reading(&self, w: usize) -> Option<Taken> {
        self.taken
            .iter()
            .copied()
            .find(|t| matches!(t.step, Step::Place { purpose: Purpose::Accuracy(i), .. } if i == w))
    }

    /// The readings of the emptied pan (N).
    pub fn zero_returns(&self) -> Vec<f64> {
        self.taken
            .iter()
            .filter(|t| matches!(t.step, Step::Remove { .. }))
            .map(|t| t.net_n)
            .collect()
    }
}

/// The sample standard deviation of `v` (n - 1 in the denominator); NaN
/// for fewer than two values.
pub fn std_dev(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    if v.len() < 2 {
        return f64::NAN;
    }
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// USP <41>'s minimum weight for the repeatability `s` and the display
/// interval `d` (both in one unit): 2000 s, with s taken as at least
/// 0.41 d (2 s / m <= 0.10 %).
pub fn usp_minimum_weight(s: f64, d: f64) -> f64 {
    2000.0 * s.max(0.41 * d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_routine_takes_only_stable_readings_of_what_was_asked() {
        let d = 0.01;
        let mut r = Routine::new(0.5, 2, &[1.0], d);
        assert_eq!(r.progress(), (0, 7));
        assert_eq!(r.on_reading(0.1, Some((0.0, 0.003)), false), None);
        assert_eq!(
            r.on_reading(0.2, Some((0.0, 0.003)), true),
            Some(Action::Zero)
        );
        r.zeroed();
        // The empty pan, or the weight arriving, is not the weight.
        assert_eq!(r.on_reading(0.3, Some((0.0, 0.003)), true), None);
        assert_eq!(r.on_reading(0.4, Some((0.5, 0.003)), false), None);
        assert_eq!(r.on_reading(0.5, None, true), None);
        assert_eq!(r.on_reading(0.5, Some((f64::NAN, 0.003)), true), None);
        let Some(Action::Took(t)) = r.on_reading(0.6, Some((0.501, 0.003)), true) else {
            panic!()
        };
        assert_eq!((t.net_n, t.t_s), (0.501, 0.6));
        // Removed: the loaded pan is not the empty one.
        assert_eq!(r.on_reading(0.7, Some((0.5, 0.003)), true), None);
        assert!(r.on_reading(0.8, Some((0.002, 0.003)), true).is_some());
        assert!(r.on_reading(0.9, Some((0.498, 0.003)), true).is_some());
        assert!(r.on_reading(1.0, Some((-0.001, 0.003)), true).is_some());
        // 10 d = 0.1 N is wider than a tenth of 1 N: 0.89 N is not 1 N.
        assert_eq!(r.on_reading(1.1, Some((0.89, 0.003)), true), None);
        assert!(r.on_reading(1.2, Some((0.999, 0.003)), true).is_some());
        assert!(r.on_reading(1.3, Some((0.0, 0.003)), true).is_some());
        assert_eq!(r.step(), None);
        assert_eq!(r.repeat_readings(), vec![0.501, 0.498]);
        assert_eq!(r.accuracy_reading(0).map(|t| t.net_n), Some(0.999));
        assert_eq!(r.zero_returns(), vec![0.002, -0.001, 0.0]);
    }

    #[test]
    fn statistics() {
        // 2, 4, 4, 4, 5, 5, 7, 9: sample variance 32/7.
        let v = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!((std_dev(&v) - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        assert!(std_dev(&[1.0]).is_nan());
        // s below 0.41 d: 0.41 d it is.
        assert_eq!(usp_minimum_weight(0.1, 1.0), 820.0);
        assert_eq!(usp_minimum_weight(0.5, 1.0), 1000.0);
    }
}
