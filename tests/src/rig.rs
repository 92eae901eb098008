//! The firmware pipeline on simulated sensors, as a board runs it: the
//! simulator's rows through the firmware's [`Feeder`] (the quadrature lines
//! polled through the firmware's decoder, or a hardware counter's count and
//! captures), the angle codes as the encoder drivers deliver them, one
//! pipeline update per simulator row.

use crate::rods::Counter;
use elastica_firmware::pipeline::{Measurement, Pipeline, RawSample};
use elastica_firmware::sim_source::{Feeder, config_for, now_ms};
use elastica_sim::{Sample, SimParams, Simulator, Timeline};

/// The simulator, the feeder and the pipeline.
pub struct Rig {
    sim: Simulator,
    polls_per_tick: u32,
    feeder: Feeder,
    /// The pipeline, configured for the simulated instrument.
    pub pipe: Pipeline,
}

impl Rig {
    /// A rig for this instrument and timeline, the decoder polled once
    /// per pipeline update. The count starts at the simulator's counter
    /// at the first row (the board's counter at power-up).
    pub fn new(params: SimParams, timeline: Timeline, seed: u64) -> Rig {
        Rig::with_polls(params, timeline, seed, 1)
    }

    /// A rig whose count is taken as `counter` says.
    pub fn with_counter(params: SimParams, timeline: Timeline, seed: u64, counter: Counter) -> Rig {
        let mut r = Rig::new(params, timeline, seed);
        r.feeder = Feeder::new(counter);
        r
    }

    /// The same with the lines polled `polls` times per pipeline update (a
    /// fast edge interrupt or a hardware counter).
    pub fn with_polls(params: SimParams, timeline: Timeline, seed: u64, polls: u32) -> Rig {
        let mut fast = params;
        fast.dt_s /= polls as f64;
        fast.sample_rate_hz *= polls as f64;
        let sim = Simulator::new(fast, timeline, seed).expect("a valid scenario");
        let pipe = Pipeline::new(config_for(&params)).expect("a valid configuration");
        Rig {
            sim,
            polls_per_tick: polls.max(1),
            feeder: Feeder::new(Counter::Polled),
            pipe,
        }
    }

    /// One pipeline update: the simulator row (its angle readings the
    /// fresh ones of the tick, its index capture the last of the tick)
    /// and the measurement.
    pub fn tick(&mut self) -> (Sample, Measurement) {
        let (s, raw) = self.next_raw();
        let m = self.pipe.on_sample(now_ms(&s), raw);
        (s, m)
    }

    /// The next row and the raw sample a board's drivers give for it, as
    /// [`Rig::tick`] takes them, without the pipeline (what the lockstep
    /// feed of an emulated board records).
    pub fn next_raw(&mut self) -> (Sample, RawSample) {
        let polled = self.feeder.counter() == Counter::Polled;
        let mut s = self.sim.next_sample().expect("the simulator runs");
        let (mut psi0, mut psie, mut index) = (s.psi0, s.psie, s.quad_index);
        for i in 0..self.polls_per_tick {
            if i > 0 {
                s = self.sim.next_sample().expect("the simulator runs");
                psi0 = if s.psi0.fresh { s.psi0 } else { psi0 };
                psie = if s.psie.fresh { s.psie } else { psie };
                index = s.quad_index.or(index);
            }
            if polled {
                self.feeder.poll(&s);
            }
        }
        let s = Sample {
            psi0,
            psie,
            quad_index: index,
            ..s
        };
        let raw = self.feeder.take(&s);
        (s, raw)
    }

    /// The invalid transitions the pipeline has been told of so far.
    pub fn invalid_transitions(&self) -> u32 {
        self.feeder.invalid_transitions()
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
