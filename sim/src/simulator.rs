//! The simulated instrument: mechanics, loads, temperature and sensors
//! advanced together, one trace row at a time (sans-IO: the caller pulls
//! samples and decides where they go).

use crate::events::{EventKind, Fault, SensorId, Timeline};
use crate::mechanics::{Loads, Motion, Rod, balance_near, moving_mass, scale_for, step};
use crate::params::SimParams;
use crate::rng::Rng;
use crate::sensors::{AngleEncoder, AngleReading, QuadEncoder};
use elastica_core::{AxialState, Error, Result, equilibrium};

/// What really happened at a row, recorded beside the readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Weight on the pan (N).
    pub p2_n: f64,
    /// Counterweight (N).
    pub p1_n: f64,
    /// Sliding length a (m).
    pub a_m: f64,
    /// da/dt (m/s).
    pub v_m_per_s: f64,
    /// Left-tip angle (rad).
    pub psi0_rad: f64,
    /// Right-tip angle (rad).
    pub psie_rad: f64,
    /// Net axial force of the arms, positive toward a longer left arm (N):
    /// what friction holds while stuck.
    pub axial_force_n: f64,
    /// Bending stiffness (N m^2).
    pub b_nm2: f64,
    /// Temperature (deg C).
    pub temp_c: f64,
    /// Friction state.
    pub motion: Motion,
    /// The quadrature count of the true a.
    pub quad_count: i64,
}

/// One row: the readings and the truth at time `t_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// Left-tip encoder.
    pub psi0: AngleReading,
    /// Right-tip encoder.
    pub psie: AngleReading,
    /// Quadrature A line.
    pub quad_a: bool,
    /// Quadrature B line.
    pub quad_b: bool,
    /// What a hardware counter in encoder mode reads: the true count, less
    /// the count at power-up for an incremental encoder (`quad.incremental`).
    pub quad_counter: i64,
    /// The end-stop switch at the weight's end (a within 0.2 mm of 0) is
    /// closed.
    pub home_switch: bool,
    /// The counter's value a capture on the index pulse's rising edge
    /// latched since the last row (`quad.index_at_m`): the first count of
    /// the pulse when counting up into it, its last when counting down (a
    /// pulse `quad.index_width_counts` wide puts the two that far apart,
    /// less one).
    pub quad_index: Option<i64>,
    /// The counter's value a capture on the pulse's falling edge latched
    /// since the last row: the first count past the pulse, either way.
    pub quad_index_fall: Option<i64>,
    /// The counter at the row before (the direction of counting between
    /// the two rows).
    pub quad_counter_last: i64,
    /// What really happened.
    pub truth: Truth,
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Simulator {
    params: SimParams,
    timeline: Timeline,
    next_event: usize,
    rng: Rng,
    rod: Rod,
    loads: Loads,
    temp_c: f64,
    temp_rate: f64,
    state: AxialState,
    psi0: AngleEncoder,
    psie: AngleEncoder,
    quad: QuadEncoder,
    step_index: u64,
    steps_per_row: u64,
    /// A hand moving the rod: the target length (m) and speed (m/s).
    hand: Option<(f64, f64)>,
    /// The counter's value at power-up (incremental encoders), taken off.
    counter_zero: i64,
    /// The true count of the last row (for the index mark's latch).
    last_count: Option<i64>,
}

impl Simulator {
    /// Starts at rest, at the frictionless equilibrium of the starting
    /// weight (or mid-rod if it has none), held by static friction.
    pub fn new(params: SimParams, timeline: Timeline, seed: u64) -> Result<Self> {
        let r = params.rod;
        if !(params.dt_s > 0.0 && params.sample_rate_hz > 0.0) {
            return Err(Error::invalid(
                elastica_core::Quantity::Sigma,
                elastica_core::Problem::NotPositive,
            ));
        }
        let loads = Loads {
            p1_n: r.p1_n,
            p2_n: params.p2_start_n,
            b_nm2: b_at(&params, params.temp_start_c),
        };
        let s = scale_for(&r, &loads)?;
        let mut a0 = equilibrium(&s, loads.p2_n).map_or(0.5 * r.lbar_m, |e| e.a_eq_m);
        // With a centring spring the rod starts at its spring balance.
        if r.spring_n_per_m > 0.0 {
            for _ in 0..50 {
                let x = crate::mechanics::force_at(&r, &s, loads.p2_n, a0)?;
                let step = x.force_n / x.stiffness_n_per_m;
                if !step.is_finite() {
                    break;
                }
                a0 = (a0 - step).clamp(0.0, r.lbar_m);
                if step.abs() < 1e-15 {
                    break;
                }
            }
        }
        let state = crate::mechanics::force_at(&r, &s, loads.p2_n, a0)?;
        let steps = libm::round(1.0 / (params.sample_rate_hz * params.dt_s)).max(1.0) as u64;
        Ok(Simulator {
            params,
            timeline,
            next_event: 0,
            rng: Rng::new(seed),
            rod: Rod {
                a_m: a0,
                v_m_per_s: 0.0,
                motion: Motion::Stuck,
            },
            loads,
            temp_c: params.temp_start_c,
            temp_rate: 0.0,
            state,
            psi0: AngleEncoder::new(params.psi0),
            psie: AngleEncoder::new(params.psie),
            quad: QuadEncoder::new(params.quad),
            step_index: 0,
            steps_per_row: steps,
            hand: None,
            counter_zero: if params.quad.incremental {
                QuadEncoder::new(params.quad).count(a0)
            } else {
                0
            },
            last_count: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Current time (s).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.params.dt_s
    }

    /// Direct access to the rod, for tests that start it elsewhere.
    pub fn rod_mut(&mut self) -> &mut Rod {
        &mut self.rod
    }

    /// The row at the current time, then advance to the next row.
    pub fn next_sample(&mut self) -> Result<Sample> {
        let t = self.time_s();
        self.apply_events(t)?;
        let s = scale_for(&self.params.rod, &self.loads)?;
        self.state =
            crate::mechanics::force_at(&self.params.rod, &s, self.loads.p2_n, self.rod.a_m)?;
        // The bench's vibration, as the sensors see it (the rod's mean
        // position and the arms' mean bend are the mechanics').
        let p = &self.params;
        let shake = if p.vibration_hz > 0.0 {
            libm::sin(core::f64::consts::TAU * p.vibration_hz * t)
        } else {
            0.0
        };
        let tip = p.vibration_tip_rad * shake;
        let psi0 = self.psi0.read(t, self.state.psi0_rad + tip, &mut self.rng);
        let psie = self.psie.read(t, self.state.psie_rad - tip, &mut self.rng);
        let sensed_a = self.rod.a_m + p.vibration_a_m * shake;
        let (quad_a, quad_b) = self.quad.read(sensed_a, &mut self.rng);
        let truth = Truth {
            p2_n: self.loads.p2_n,
            p1_n: self.loads.p1_n,
            a_m: self.rod.a_m,
            v_m_per_s: self.rod.v_m_per_s,
            psi0_rad: self.state.psi0_rad,
            psie_rad: self.state.psie_rad,
            axial_force_n: self.state.force_n,
            b_nm2: self.loads.b_nm2,
            temp_c: self.temp_c,
            motion: self.rod.motion,
            quad_count: self.quad.count(self.rod.a_m),
        };
        // What the counter reads: the count of the sensed length.
        let c = self.quad.count(sensed_a);
        let w = i64::from(self.params.quad.index_width_counts.max(1));
        let p = self.last_count.unwrap_or(c);
        // The pulse is high over the counts i to i + w - 1: the edge met
        // entering it (rising) and leaving it (falling), each as the count
        // just entered.
        let (quad_index, quad_index_fall) = match self.quad.index_count() {
            Some(i) if c > p => {
                let top = i + w - 1;
                (
                    (p < i && c >= i).then_some(i),
                    (p <= top && c > top).then_some(i + w),
                )
            }
            Some(i) if c < p => {
                let top = i + w - 1;
                (
                    (p > top && c <= top).then_some(top),
                    (p >= i && c < i).then_some(i - 1),
                )
            }
            _ => (None, None),
        };
        self.last_count = Some(c);
        let sample = Sample {
            t_s: t,
            psi0,
            psie,
            quad_a,
            quad_b,
            quad_counter: c - self.counter_zero,
            home_switch: self.rod.a_m <= 2e-4,
            quad_index: quad_index.map(|i| i - self.counter_zero),
            quad_index_fall: quad_index_fall.map(|i| i - self.counter_zero),
            quad_counter_last: p - self.counter_zero,
            truth,
        };
        for _ in 0..self.steps_per_row {
            if let Some((to, speed)) = self.hand {
                // The hand moves the rod; at the target it lets go.
                let d = to - self.rod.a_m;
                let stride = speed * self.params.dt_s;
                if d.abs() <= stride {
                    self.rod.a_m = to;
                    self.rod.v_m_per_s = 0.0;
                    self.rod.motion = Motion::Stuck;
                    self.hand = None;
                } else {
                    self.rod.a_m += stride.copysign(d);
                    self.rod.v_m_per_s = speed.copysign(d);
                    self.rod.motion = Motion::Sliding;
                }
            } else {
                step(
                    &mut self.rod,
                    &self.params.rod,
                    &self.loads,
                    self.params.dt_s,
                )?;
            }
            self.step_index += 1;
            self.temp_c += self.temp_rate * self.params.dt_s;
            self.loads.b_nm2 = b_at(&self.params, self.temp_c);
        }
        Ok(sample)
    }

    fn apply_events(&mut self, t: f64) -> Result<()> {
        loop {
            let Some(e) = self.timeline.iter().nth(self.next_event).copied() else {
                break;
            };
            if e.t_s > t + 1e-12 {
                break;
            }
            self.next_event += 1;
            match e.kind {
                EventKind::SetWeight(w) => self.loads.p2_n = w,
                EventKind::SetCounterweight(w) => self.loads.p1_n = w,
                EventKind::Bump(j) => {
                    self.rod.v_m_per_s += j / moving_mass(&self.params.rod, &self.loads);
                    if self.rod.v_m_per_s != 0.0 {
                        self.rod.motion = Motion::Sliding;
                    }
                }
                EventKind::TempRate(r) => self.temp_rate = r,
                EventKind::Fault(id, f) => self.set_fault(id, f),
                EventKind::MoveRod {
                    to_m,
                    speed_m_per_s,
                } => {
                    if to_m.is_finite() && speed_m_per_s.is_finite() && speed_m_per_s > 0.0 {
                        self.hand = Some((to_m.clamp(0.0, self.params.rod.lbar_m), speed_m_per_s));
                    }
                }
                EventKind::Recentre { speed_m_per_s } => {
                    let to = balance_near(&self.params.rod, &self.loads, self.rod.a_m);
                    if let Some(to_m) =
                        to.filter(|_| speed_m_per_s.is_finite() && speed_m_per_s > 0.0)
                    {
                        self.hand = Some((to_m, speed_m_per_s));
                    }
                }
            }
        }
        Ok(())
    }

    fn set_fault(&mut self, id: SensorId, f: Fault) {
        match id {
            SensorId::Psi0 => self.psi0.set_fault(f),
            SensorId::Psie => self.psie.set_fault(f),
            SensorId::Quad => self.quad.set_fault(f),
        }
    }
}

/// B at temperature `t` (deg C).
fn b_at(p: &SimParams, t: f64) -> f64 {
    p.rod.b_nm2 * (1.0 + p.rod.b_temp_coeff_per_k * (t - p.rod.t_ref_c))
}
