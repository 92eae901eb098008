//! One tip-angle encoder: its fault checks, its filter and the honest
//! standard deviation of what the filter gives.
//!
//! * **Faults**: an invalid reading (dropout) at once; a frozen encoder
//!   when one code repeats longer than its noise allows
//!   ([`AngleModel::stuck_run`]); a glitch when a reading lies beyond the
//!   gate and the next one is back (the encoder is then faulty for a
//!   [`GlitchHold`]). A faulty encoder gives no reading.
//! * **Filter**: the mean of every reading since the last restart, until
//!   that is longer than the time constant `filter_s`, then exponential.
//!   It restarts on every reading while the rod slides (it follows the
//!   rod), at a step (three readings in a row beyond the gate and
//!   together), and when the mean of the last [`BLOCK`] readings disagrees
//!   with the filter by more than 4 sigma (a step too small for the gate).
//!   So the value after a change is an average of readings taken after
//!   it, never a lagging mix.
//! * **Sigma**: the filter's own variance, from the per-reading noise and
//!   quantisation, plus the systematic part no averaging removes: the
//!   offset's calibration and the quantisation that the noise is too small
//!   to dither.

use super::config::{AngleCal, code_rad};
use super::convert;
use super::hold::GlitchHold;
use elastica_core::invert::Observation;
/// Readings per block of the small-step test.
pub const BLOCK: u16 = 8;
/// Readings beyond the gate, together, that make a step.
const STEP_READINGS: u8 = 3;
/// The gate, in standard deviations of the innovation.
const GATE_SIGMA: f32 = 5.0;
/// Probability of a false frozen-encoder alarm for one run.
const STUCK_FALSE_ALARM: f64 = 1e-9;

/// What the configuration fixes about one encoder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleModel {
    cal: AngleCal,
    /// The physical range of the angle (rad): outside it the scale, not
    /// the encoder, is out of range.
    lo: f64,
    hi: f64,
    /// Variance of one reading: noise and quantisation (rad^2).
    var_reading: f32,
    /// Variance no averaging removes (rad^2): the offset's calibration
    /// and the undithered quantisation.
    var_systematic: f64,
    /// The share of a reading's variance that changes from reading to
    /// reading: the noise, and the part of the quantisation it dithers
    /// (all of it with a code of noise; a third with 0.1 code).
    random_share: f32,

    /// Identical codes in a row that mean a frozen encoder.
    stuck_run: u32,
    /// 1 / filter time constant (1/ms).
    per_ms: f32,
}

impl AngleModel {
    /// The model of an encoder calibrated as `cal` whose angle lives in
    /// `[lo, hi]` (rad), with a filter time constant `filter_s` (s).
    pub fn new(cal: AngleCal, lo: f64, hi: f64, filter_s: f64) -> Self {
        let q = code_rad(cal.bits);
        let n = cal.noise_rad;
        // A code's quantisation error is uniform (q^2/12) and random while
        // the noise dithers it; what averaging leaves is its first
        // harmonic, damped by exp(-2 pi^2 n^2 / q^2).
        let dither =
            libm::exp(-2.0 * core::f64::consts::PI * core::f64::consts::PI * n * n / (q * q));
        let residual = q * q / 12.0 * dither * dither;
        // The most likely run of one code is at a code's centre: each
        // reading stays with probability erf(q / (2 sqrt 2 n)).
        let stay = if n > 0.0 {
            libm::erf(q / (2.0 * core::f64::consts::SQRT_2 * n))
        } else {
            1.0
        };
        let stuck_run = if stay < 1.0 {
            let r = libm::ceil(libm::log(STUCK_FALSE_ALARM) / libm::log(stay)) + 1.0;
            elastica_core::clamp(r, 8.0, u32::MAX as f64) as u32
        } else {
            u32::MAX
        };
        AngleModel {
            cal,
            lo,
            hi,
            var_reading: (n * n + q * q / 12.0) as f32,
            random_share: if n > 0.0 {
                ((n * n + q * q / 12.0 * (1.0 - dither * dither)) / (n * n + q * q / 12.0)) as f32
            } else {
                0.0
            },
            var_systematic: cal.offset_sigma_rad * cal.offset_sigma_rad + residual,
            stuck_run,
            per_ms: (1e-3 / filter_s) as f32,
        }
    }

    /// Identical codes in a row that mean a frozen encoder (`u32::MAX`
    /// when the declared noise is too small to tell).
    pub fn stuck_run(&self) -> u32 {
        self.stuck_run
    }

    /// Identical codes in a row after which the reading is no longer
    /// stable (half [`AngleModel::stuck_run`], at least 4): a frozen
    /// encoder's weight is held off after this many readings, whatever the
    /// load does meanwhile.
    pub fn hold_off_run(&self) -> u32 {
        (self.stuck_run / 2).max(4)
    }
}

/// A candidate step: readings beyond the gate that agree.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pending {
    first: f64,
    sum: f64,
    count: u8,
}

/// The filter's state since its last restart.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Filter {
    mean: f64,
    /// Readings since the restart (saturating).
    n: u32,
    /// Variance of `mean` from the readings' noise (rad^2).
    var: f32,
    /// Block test: the sum and count of the current block, and the
    /// filter's mean and variance when it began.
    block_sum: f64,
    block_n: u16,
    block_start: f64,
    block_var: f32,
}

impl Filter {
    fn start(x: f64, n: u32, var: f32) -> Self {
        Filter {
            mean: x,
            n,
            var,
            block_sum: 0.0,
            block_n: 0,
            block_start: x,
            block_var: var,
        }
    }
}

/// The state of one encoder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleTrack {
    filter: Option<Filter>,
    pending: Option<Pending>,
    last_code: Option<u16>,
    run: u32,
    dropout: bool,
    hold: GlitchHold,
    last_ms: Option<u32>,
    /// When the filter last restarted or the encoder last became healthy.
    since_ms: u32,
    /// The latest reading lay below / above the angle's range.
    below: bool,
    above: bool,
}

impl Default for AngleTrack {
    fn default() -> Self {
        Self::new()
    }
}

impl AngleTrack {
    /// No reading yet.
    pub const fn new() -> Self {
        AngleTrack {
            filter: None,
            pending: None,
            last_code: None,
            run: 0,
            dropout: false,
            hold: GlitchHold::new(),
            last_ms: None,
            since_ms: 0,
            below: false,
            above: false,
        }
    }

    /// Takes a new reading at `t_ms`; `moving` when the rod slides (the
    /// filter then follows each reading).
    pub fn update(&mut self, code: u16, valid: bool, t_ms: u32, moving: bool, m: &AngleModel) {
        let dt_ms = self.last_ms.map_or(0, |t| t_ms.wrapping_sub(t));
        self.last_ms = Some(t_ms);
        if self.hold.ends(t_ms) {
            self.since_ms = t_ms;
        }
        if !valid {
            self.dropout = true;
            self.restart_none();
            return;
        }
        if self.dropout {
            self.dropout = false;
            self.restart_none();
        }
        self.run = if self.last_code == Some(code) {
            self.run.saturating_add(1)
        } else {
            1
        };
        self.last_code = Some(code);
        if self.run >= m.stuck_run {
            self.restart_none();
            return;
        }
        let x = convert::angle(code, &m.cal);
        let out = x < m.lo || x > m.hi;
        let Some(f) = self.filter.as_mut().filter(|_| !moving) else {
            // No settled angle to compare with: take the reading as it is.
            self.take_level(x, 1, x, m, t_ms);
            return;
        };
        let d = (x - f.mean) as f32;
        if out || d * d > GATE_SIGMA * GATE_SIGMA * (m.var_reading + f.var) {
            // Beyond the gate (or the angle's range): a glitch, or the
            // first readings of a step.
            let together = |p: &Pending| {
                let e = (x - p.first) as f32;
                e * e <= 2.0 * GATE_SIGMA * GATE_SIGMA * m.var_reading
            };
            match self.pending.as_mut() {
                Some(p) if together(p) => {
                    p.sum += x;
                    p.count += 1;
                    if p.count >= STEP_READINGS {
                        let (n, sum) = (p.count as u32, p.sum);
                        self.take_level(sum / n as f64, n, x, m, t_ms);
                    }
                }
                _ => {
                    self.pending = Some(Pending {
                        first: x,
                        sum: x,
                        count: 1,
                    })
                }
            }
            return;
        }
        if self.pending.take().is_some() {
            // Out and back: the reading(s) beyond the gate were glitches.
            self.hold.glitch(t_ms);
        }
        f.n = f.n.saturating_add(1);
        let k = (1.0 / f.n as f32).max(dt_ms as f32 * m.per_ms).min(1.0);
        f.mean += k as f64 * (x - f.mean);
        f.var = (1.0 - k) * (1.0 - k) * f.var + k * k * m.var_reading;
        f.block_sum += x;
        f.block_n += 1;
        if f.block_n >= BLOCK {
            let b = f.block_sum / BLOCK as f64;
            let e = (b - f.block_start) as f32;
            let var_b = m.var_reading / BLOCK as f32;
            if e * e > 16.0 * (var_b + f.block_var) {
                self.restart(b, BLOCK as u32, var_b, t_ms);
                return;
            }
            f.block_sum = 0.0;
            f.block_n = 0;
            f.block_start = f.mean;
            f.block_var = f.var;
        }
    }

    /// A new level `mean` of `n` readings, the latest `x`: outside the
    /// angle's range it is a state of the scale (an end stop, an
    /// overload), reported and kept out of the filter; inside, the filter
    /// restarts there.
    fn take_level(&mut self, mean: f64, n: u32, x: f64, m: &AngleModel, t_ms: u32) {
        self.below = x < m.lo;
        self.above = x > m.hi;
        if self.below || self.above {
            self.restart_none();
        } else {
            self.restart(mean, n, m.var_reading / n as f32, t_ms);
        }
    }

    fn restart(&mut self, x: f64, n: u32, var: f32, t_ms: u32) {
        self.filter = Some(Filter::start(x, n, var));
        self.pending = None;
        self.since_ms = t_ms;
    }

    fn restart_none(&mut self) {
        self.filter = None;
        self.pending = None;
    }

    /// Whether the encoder is faulty now (invalid, frozen, or glitching).
    pub fn fault(&self, m: &AngleModel) -> bool {
        self.dropout || self.run >= m.stuck_run || self.hold.active()
    }

    /// The latest reading lay below its range.
    pub fn below(&self) -> bool {
        self.below
    }

    /// The latest reading lay above its range.
    pub fn above(&self) -> bool {
        self.above
    }

    /// The filter's value is in doubt: readings beyond the gate wait to be
    /// told a glitch from a step, or one code has repeated for half the
    /// run that means a frozen encoder (a healthy one does that once in
    /// 30,000 runs; a frozen one would pull the filter to its one code).
    pub fn pending(&self, m: &AngleModel) -> bool {
        self.pending.is_some() || self.run >= m.hold_off_run()
    }

    /// Since when (ms) the filter has averaged readings of an unchanged
    /// angle on a healthy encoder.
    pub fn since_ms(&self) -> u32 {
        self.since_ms
    }

    /// The part of [`AngleTrack::reading`]'s sigma that repeated
    /// weighings of one load scatter by (rad): the filter's own, from the
    /// readings' noise and the quantisation it dithers. What no averaging
    /// removes (the offset's calibration, the quantisation the noise is
    /// too small to dither) is the same at each weighing while the angle
    /// is.
    pub fn repeat_sigma(&self, m: &AngleModel) -> Option<f64> {
        if self.fault(m) {
            return None;
        }
        self.filter
            .map(|f| libm::sqrt(f64::from(f.var * m.random_share)))
    }

    /// The filtered angle and its honest standard deviation, unless the
    /// encoder is faulty or has no reading in range.
    pub fn reading(&self, m: &AngleModel) -> Option<Observation> {
        if self.fault(m) {
            return None;
        }
        self.filter.map(|f| Observation {
            value: f.mean,
            sigma: libm::sqrt(f.var as f64 + m.var_systematic),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(bits: u8, noise: f64) -> AngleModel {
        let cal = AngleCal {
            bits,
            offset_rad: 0.0,
            direction: 1,
            noise_rad: noise,
            offset_sigma_rad: 0.0,
        };
        AngleModel::new(cal, 0.0, 3.2, 0.5)
    }

    fn code(x: f64, bits: u8) -> u16 {
        libm::round(x / code_rad(bits)) as u16
    }

    #[test]
    fn a_frozen_encoder_is_told_by_its_noise() {
        // 14 bits with 0.52 codes of noise: a code stays with p = 0.66.
        assert!(
            (40..=60).contains(&model(14, 2e-4).stuck_run()),
            "{}",
            model(14, 2e-4).stuck_run()
        );
        // Noise well above a code: a few readings suffice (the floor of 8).
        assert_eq!(model(16, 1e-3).stuck_run(), 8);
        // No noise: a frozen encoder cannot be told from a still one.
        assert_eq!(model(14, 0.0).stuck_run(), u32::MAX);
        let m = model(14, 2e-4);
        let mut t = AngleTrack::new();
        for i in 0..m.stuck_run() {
            assert!(!t.fault(&m), "reading {i}");
            t.update(4000, true, 10 * i, false, &m);
        }
        assert!(t.fault(&m) && t.reading(&m).is_none());
        t.update(4001, true, 100_000, false, &m);
        assert!(!t.fault(&m));
    }

    #[test]
    fn a_glitch_is_skipped_and_faults_a_step_restarts() {
        let m = model(16, 1e-4);
        let mut t = AngleTrack::new();
        let x0 = 2.5;
        let noisy = |i: u32| x0 + 1e-4 * (((i * 7919) % 13) as f64 / 6.0 - 1.0);
        for i in 0..40 {
            t.update(code(noisy(i), 16), true, 10 * i, false, &m);
        }
        let before = t.reading(&m).unwrap();
        assert!((before.value - x0).abs() < 1e-4);
        // A garbage code, then back: skipped, and the encoder is faulty.
        t.update(code(1.0, 16), true, 400, false, &m);
        assert!(t.pending(&m));
        assert_eq!(t.reading(&m).map(|r| r.value), Some(before.value));
        t.update(code(noisy(41), 16), true, 410, false, &m);
        assert!(t.fault(&m) && t.reading(&m).is_none());
        t.update(
            code(noisy(42), 16),
            true,
            410 + super::super::hold::GLITCH_HOLD_MS,
            false,
            &m,
        );
        assert!(!t.fault(&m));
        // A step of 0.01 rad: three readings, then the filter restarts there.
        let since = t.since_ms();
        for i in 0..3 {
            t.update(code(x0 + 0.01, 16), true, 3000 + 10 * i, false, &m);
        }
        let r = t.reading(&m).unwrap();
        assert!((r.value - (x0 + 0.01)).abs() < 1e-4, "{}", r.value);
        assert!(t.since_ms() > since && !t.fault(&m));
    }

    #[test]
    fn a_small_step_restarts_the_filter_by_the_block_test() {
        let m = model(16, 3e-4);
        let mut t = AngleTrack::new();
        let mut rng = 12345u64;
        let mut gauss = || {
            // Sum of uniforms: close enough to a Gaussian for this test.
            let mut s = 0.0;
            for _ in 0..12 {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                s += (rng >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        };
        for i in 0..200 {
            t.update(code(2.0 + 3e-4 * gauss(), 16), true, 10 * i, false, &m);
        }
        // A step of 2 sigma: inside the gate, caught by the block test.
        let since = t.since_ms();
        for i in 200..260 {
            t.update(
                code(2.0 + 6e-4 + 3e-4 * gauss(), 16),
                true,
                10 * i,
                false,
                &m,
            );
        }
        assert!(t.since_ms() > since, "the filter restarted");
        let r = t.reading(&m).unwrap();
        assert!((r.value - 2.0006).abs() < 3.0 * r.sigma + 1e-5, "{r:?}");
    }

    #[test]
    fn the_repeatability_is_the_share_of_the_variance_that_scatters() {
        // A code of noise dithers the whole quantisation: all of the
        // filter's variance scatters. A tenth of a code dithers a third of
        // it (q^2/12 (1 - exp(-4 pi^2 0.01)), with the noise's 0.01 q^2).
        for (noise_codes, share) in [(1.0, 1.0), (0.1, 0.40)] {
            let m = model(14, noise_codes * code_rad(14));
            let mut t = AngleTrack::new();
            for i in 0..50 {
                t.update(4000 + (i % 2) as u16, true, 10 * i, false, &m);
            }
            let f = t.filter.unwrap();
            let r = t.repeat_sigma(&m).unwrap();
            let got = r * r / f64::from(f.var);
            assert!((got - share).abs() < 0.02, "{noise_codes} code: {got}");
            assert!(r <= t.reading(&m).unwrap().sigma);
        }
    }

    #[test]
    fn sigma_of_the_mean_shrinks_and_keeps_the_undithered_quantisation() {
        // 12 bits with little noise: quantisation stays.
        let coarse = model(12, 1e-5);
        let q = code_rad(12);
        let mut t = AngleTrack::new();
        for i in 0..300 {
            t.update(1000 + (i % 2) as u16, true, 10 * i, false, &coarse);
        }
        let r = t.reading(&coarse).unwrap();
        assert!(
            r.sigma > 0.9 * q / 12f64.sqrt(),
            "{} vs {}",
            r.sigma,
            q / 12f64.sqrt()
        );
        // 16 bits with a code of noise: sigma falls as 1/sqrt(n) to the
        // exponential filter's floor.
        let fine = model(16, code_rad(16));
        let mut t = AngleTrack::new();
        t.update(20000, true, 0, false, &fine);
        let one = t.reading(&fine).unwrap().sigma;
        for i in 1..16 {
            t.update(20000 + (i % 3) as u16, true, 10 * i, false, &fine);
        }
        let sixteen = t.reading(&fine).unwrap().sigma;
        assert!((sixteen / one - 0.25).abs() < 0.02, "{one} {sixteen}");
    }
}
