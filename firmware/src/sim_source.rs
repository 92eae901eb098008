//! The simulator as the sensor source (feature `sim`): what a board without
//! encoders (the emulated one, the desktop's virtual instrument) feeds the
//! application in place of its drivers.
//!
//! The sliding length is taken as a hardware timer in encoder mode would
//! count the A/B lines without faults (from 0 at power-up for an
//! incremental encoder, the simulator's `quad_counter`), with the
//! end-stop switch at the weight's end and the counts latched at the index
//! pulse's two edges (if the simulated encoder has a mark), taken as the
//! board takes them (`drivers::index::mark_count`); angle readings keep
//! their own rate, noise and faults.

use crate::drivers::quadrature::Quadrature;
use crate::pipeline::{AngleSample, RawSample};
use elastica_sim::Sample;
use elastica_sim::sensors::AngleReading;

/// How the sliding-length count reaches the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Counter {
    /// The firmware's software decoder polls the A/B lines once per
    /// pipeline update (1 kHz): a rod faster than one count per poll
    /// loses counts, line glitches are seen as invalid transitions, and
    /// the index pulse latches the decoder's count on the row it is seen.
    Polled,
    /// A hardware counter (a timer in encoder mode, as on the STM32
    /// board) decodes every edge behind its input filter, its captures
    /// latching the index pulse's edges: [`raw_sample`].
    Hardware,
}

/// A digital input whose level the feeder sets: what the software decoder
/// reads in place of a pin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Level(pub bool);

impl embedded_hal::digital::ErrorType for Level {
    type Error = core::convert::Infallible;
}

impl embedded_hal::digital::InputPin for Level {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(self.0)
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.0)
    }
}

/// Turns simulator rows (live, or read back from a trace) into the raw
/// samples a board's drivers give, as the counter says: the one path of
/// the conformance rig and of `elastica replay`, so that a trace replays
/// to the live run's readings bit for bit.
#[derive(Debug)]
pub struct Feeder {
    counter: Counter,
    quad: Option<Quadrature<Level, Level>>,
    /// The polled decoder's count when the index pulse was last seen.
    latched: Option<i32>,
}

impl Feeder {
    /// A feeder taking the count as `counter` says.
    pub fn new(counter: Counter) -> Self {
        Feeder {
            counter,
            quad: None,
            latched: None,
        }
    }

    /// The counter it feeds by.
    pub fn counter(&self) -> Counter {
        self.counter
    }

    /// One poll of the software decoder on this row's lines (the first
    /// row starts it at the row's counter, as a board's counter starts at
    /// power-up); the index pulse seen on the row latches its count.
    pub fn poll(&mut self, s: &Sample) {
        let q = match self.quad.as_mut() {
            Some(q) => {
                let (a, b) = q.pins_mut();
                (a.0, b.0) = (s.quad_a, s.quad_b);
                let _ = q.poll();
                q
            }
            None => {
                let Ok(q) = Quadrature::new(Level(s.quad_a), Level(s.quad_b));
                let q = self.quad.insert(q);
                q.set_position(s.quad_counter as i32);
                q
            }
        };
        if s.quad_index.is_some() {
            self.latched = Some(q.position());
        }
    }

    /// The raw sample of this row, after the [`Feeder::poll`]s of its
    /// tick (the polled counter; the hardware counter needs none).
    pub fn take(&mut self, s: &Sample) -> RawSample {
        match (self.counter, self.quad.as_ref()) {
            (Counter::Polled, Some(q)) => RawSample {
                psi0: angle(s.psi0),
                psie: angle(s.psie),
                quad_count: q.position(),
                quad_invalid: q.invalid_transitions(),
                home_switch: s.home_switch,
                quad_index: self.latched.take(),
            },
            _ => raw_sample(s),
        }
    }

    /// One poll and the raw sample: a row per pipeline update.
    pub fn feed(&mut self, s: &Sample) -> RawSample {
        if self.counter == Counter::Polled {
            self.poll(s);
        }
        self.take(s)
    }

    /// Invalid transitions the software decoder has seen (0 for a
    /// hardware counter, whose input filter hides them).
    pub fn invalid_transitions(&self) -> u32 {
        match (self.counter, self.quad.as_ref()) {
            (Counter::Polled, Some(q)) => q.invalid_transitions(),
            _ => 0,
        }
    }
}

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
        quad_count: s.quad_counter as i32,
        quad_invalid: 0,
        home_switch: s.home_switch,
        // The board's two captures of the index pulse, to the mark's count.
        quad_index: crate::drivers::index::mark_count(
            s.quad_counter_last as i32,
            s.quad_counter as i32,
            s.quad_index.map(|c| c as i32),
            s.quad_index_fall.map(|c| c as i32),
        ),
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

/// The configuration of an instrument calibrated exactly to the simulated
/// one: its rod and sleeve (the breakaway friction), its encoders'
/// resolution, offsets and noise, and its quadrature reference; the rest
/// as [`Config::default`](crate::pipeline::Config).
pub fn config_for(p: &elastica_sim::SimParams) -> crate::pipeline::Config {
    let mut c = crate::pipeline::Config::default();
    let r = &p.rod;
    c.alpha_rad = r.alpha_rad;
    c.p1_n = r.p1_n;
    c.b_nm2 = r.b_nm2;
    c.lbar_m = r.lbar_m;
    c.l_star_m = r.l_star_m;
    c.max_friction_n = r.friction_static_n.max(1e-3);
    for (cal, enc) in [(&mut c.psi0, &p.psi0), (&mut c.psie, &p.psie)] {
        cal.bits = enc.bits;
        cal.offset_rad = enc.offset_rad;
        cal.noise_rad = enc.noise_rad;
    }
    c.quad.counts_per_m = p.quad.counts_per_m;
    c.quad.zero_count = p.quad.offset_counts as i32;
    c.quad.a_at_zero_m = 0.0;
    c.quad.noise_m = 0.0;
    // An incremental encoder: home at the weight's end stop (its switch).
    c.homing = if p.quad.incremental { 1 } else { 0 };
    c.spring_n_per_m = r.spring_n_per_m;
    c.spring_rest_m = r.spring_rest_m;
    // An index mark learned before (the simulated one's true length).
    if p.quad.index_at_m >= 0.0 {
        c.quad_index = 1;
        let q = &p.quad;
        c.index_a_m =
            ((libm::floor(q.index_at_m * q.counts_per_m) + 0.5) / q.counts_per_m).min(r.lbar_m);
    }
    c
}

/// A trace read back through the pipeline as the live run fed it: each
/// row through the [`Feeder`] into a pipeline configured for the
/// instrument the trace's header records ([`config_for`]).
#[derive(Debug)]
pub struct Replay {
    reader: elastica_sim::trace::Reader,
    feeder: Feeder,
    pipe: crate::pipeline::Pipeline,
}

/// Why a trace cannot be replayed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplayError {
    /// The trace's columns or a row.
    Trace(elastica_sim::trace::TraceError),
    /// A hardware counter was asked for and the trace has none (a
    /// version 1 trace: only the A/B lines).
    NoCounter,
    /// The header's instrument is not a valid configuration.
    Config(crate::pipeline::ConfigError),
}

impl Replay {
    /// A replay of the rows under `header` (the column names) on the
    /// instrument `params`, counting as `counter` says (`None`: the
    /// hardware counter when the trace records one, else the lines).
    pub fn new(
        header: &str,
        params: &elastica_sim::SimParams,
        counter: Option<Counter>,
    ) -> Result<Self, ReplayError> {
        let reader = elastica_sim::trace::Reader::new(header).map_err(ReplayError::Trace)?;
        let counter = match counter {
            Some(Counter::Hardware) if !reader.has_counter() => {
                return Err(ReplayError::NoCounter);
            }
            Some(c) => c,
            None if reader.has_counter() => Counter::Hardware,
            None => Counter::Polled,
        };
        let pipe =
            crate::pipeline::Pipeline::new(config_for(params)).map_err(ReplayError::Config)?;
        Ok(Replay {
            reader,
            feeder: Feeder::new(counter),
            pipe,
        })
    }

    /// The counter it feeds by.
    pub fn counter(&self) -> Counter {
        self.feeder.counter()
    }

    /// The configuration in force.
    pub fn config(&self) -> &crate::pipeline::Config {
        self.pipe.config()
    }

    /// The next row: what it read and the pipeline's measurement.
    pub fn row(
        &mut self,
        line: &str,
    ) -> Result<(Sample, crate::pipeline::Measurement), elastica_sim::trace::TraceError> {
        let s = self.reader.row(line)?;
        let raw = self.feeder.feed(&s);
        Ok((s, self.pipe.on_sample(now_ms(&s), raw)))
    }
}
