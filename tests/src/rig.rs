//! The firmware pipeline on simulated sensors, as a board runs it: the
//! quadrature lines polled through the firmware's decoder (its
//! `InputPin`s driven by the simulator), the angle codes as the encoder
//! drivers deliver them, one pipeline update per simulator row.

use crate::rods::Counter;
use elastica_firmware::drivers::quadrature::Quadrature;
use elastica_firmware::pipeline::{AngleSample, Measurement, Pipeline, RawSample};
use elastica_firmware::sim_source::{config_for, now_ms, raw_sample};
use elastica_sim::sensors::AngleReading;
use elastica_sim::{Sample, SimParams, Simulator, Timeline};
use std::cell::Cell;
use std::convert::Infallible;
use std::rc::Rc;

/// A digital line driven by the simulator.
#[derive(Clone)]
pub struct Line(Rc<Cell<bool>>);

impl embedded_hal::digital::ErrorType for Line {
    type Error = Infallible;
}

impl embedded_hal::digital::InputPin for Line {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.0.get())
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(!self.0.get())
    }
}

/// The simulator, the decoder and the pipeline.
pub struct Rig {
    sim: Simulator,
    polls_per_tick: u32,
    a: Rc<Cell<bool>>,
    b: Rc<Cell<bool>>,
    quad: Quadrature<Line, Line>,
    counter: Counter,
    /// The pipeline, configured for the simulated instrument.
    pub pipe: Pipeline,
}

fn angle(r: AngleReading) -> Option<AngleSample> {
    r.fresh.then_some(AngleSample {
        code: r.code,
        valid: r.valid,
    })
}

impl Rig {
    /// A rig for this instrument and timeline, the decoder polled once
    /// per pipeline update. The count starts at the simulator's true count
    /// (the instrument referenced at power-up).
    pub fn new(params: SimParams, timeline: Timeline, seed: u64) -> Rig {
        Rig::with_polls(params, timeline, seed, 1)
    }

    /// A rig whose count is taken as `counter` says.
    pub fn with_counter(params: SimParams, timeline: Timeline, seed: u64, counter: Counter) -> Rig {
        let mut r = Rig::new(params, timeline, seed);
        r.counter = counter;
        r
    }

    /// The same with the lines polled `polls` times per pipeline update (a
    /// fast edge interrupt or a hardware counter).
    pub fn with_polls(params: SimParams, timeline: Timeline, seed: u64, polls: u32) -> Rig {
        let mut fast = params;
        fast.dt_s /= polls as f64;
        fast.sample_rate_hz *= polls as f64;
        let mut sim = Simulator::new(fast, timeline, seed).expect("a valid scenario");
        let first = sim.next_sample().expect("a first sample");
        let (a, b) = (
            Rc::new(Cell::new(first.quad_a)),
            Rc::new(Cell::new(first.quad_b)),
        );
        let mut quad = Quadrature::new(Line(a.clone()), Line(b.clone())).expect("infallible");
        // The board's counter: from 0 at power-up for an incremental encoder.
        quad.set_position(first.quad_counter as i32);
        let pipe = Pipeline::new(config_for(&params)).expect("a valid configuration");
        Rig {
            sim,
            polls_per_tick: polls.max(1),
            a,
            b,
            quad,
            counter: Counter::Polled,
            pipe,
        }
    }

    /// One pipeline update: the simulator row (its angle readings the
    /// fresh ones of the tick) and the measurement.
    pub fn tick(&mut self) -> (Sample, Measurement) {
        let mut s = self.sim.next_sample().expect("the simulator runs");
        let (mut psi0, mut psie) = (s.psi0, s.psie);
        // The index mark's latch: the hardware counter's count, or the
        // polled decoder's when the poll sees the mark.
        let (mut index, mut index_polled) = (None, None);
        for i in 0..self.polls_per_tick {
            if i > 0 {
                s = self.sim.next_sample().expect("the simulator runs");
                psi0 = if s.psi0.fresh { s.psi0 } else { psi0 };
                psie = if s.psie.fresh { s.psie } else { psie };
            }
            self.a.set(s.quad_a);
            self.b.set(s.quad_b);
            let _ = self.quad.poll();
            if s.quad_index.is_some() {
                index = s.quad_index;
                index_polled = Some(self.quad.position());
            }
        }
        let s = Sample {
            psi0,
            psie,
            quad_index: index,
            ..s
        };
        let raw = match self.counter {
            Counter::Polled => RawSample {
                psi0: angle(s.psi0),
                psie: angle(s.psie),
                quad_count: self.quad.position(),
                quad_invalid: self.quad.invalid_transitions(),
                home_switch: s.home_switch,
                quad_index: index_polled,
            },
            Counter::Hardware => raw_sample(&s),
        };
        let m = self.pipe.on_sample(now_ms(&s), raw);
        (s, m)
    }

    /// The invalid transitions the pipeline has been told of so far.
    pub fn invalid_transitions(&self) -> u32 {
        match self.counter {
            Counter::Polled => self.quad.invalid_transitions(),
            Counter::Hardware => 0,
        }
    }

    /// Updates until the simulator's time reaches `t_s`; the last one.
    pub fn run_until(&mut self, t_s: f64) -> (Sample, Measurement) {
        loop {
            let (s, m) = self.tick();
            if s.t_s >= t_s {
                return (s, m);
            }
        }
    }
}
