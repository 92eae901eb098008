//! The per-sample state machine.

use super::angle::{AngleModel, AngleTrack};
use super::config::{Config, ConfigError};
use super::length::{LengthTrack, Stop, later};
use super::stability::Stability;
use super::status::{Range, Status};
use super::zero::ZeroTare;
use core::borrow::BorrowMut;
use core::f64::consts::{FRAC_PI_2, PI};
use elastica_core::invert::{FrictionFit, FrictionInverter, Observation, Readings};
use elastica_core::{Error, Scale};
use elastica_proto::status::NOT_STABLE;

/// One new angle sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AngleSample {
    /// The code.
    pub code: u16,
    /// False when the encoder reports no valid reading.
    pub valid: bool,
}

/// What the sensors gave at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawSample {
    /// A new left-tip sample, if one was taken this tick.
    pub psi0: Option<AngleSample>,
    /// A new right-tip sample, if one was taken this tick.
    pub psie: Option<AngleSample>,
    /// The quadrature position (counts).
    pub quad_count: i32,
    /// Invalid quadrature transitions since start.
    pub quad_invalid: u32,
    /// The board's end-stop switch at the home stop is closed: with the rod
    /// at rest against the stop, the count is referenced there (with
    /// `homing` 1 or 2).
    pub home_switch: bool,
    /// The count the hardware latched at the length encoder's index mark
    /// since the last sample, if the rod passed it: with the mark's length
    /// known (`index_a_m`) it references the count there; homed and not
    /// yet known, it is learned there ([`Pipeline::take_learned_index`]).
    pub quad_index: Option<i32>,
}

/// One output of the pipeline. A weight is never NaN: it is absent when it
/// cannot be given, and the status says why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time (ms).
    pub t_ms: u32,
    /// Net weight (N): gross minus zero minus tare.
    pub p2_n: Option<f64>,
    /// Gross weight on the pan (N).
    pub gross_n: Option<f64>,
    /// Standard deviation of the net weight (N): the readings' noise and
    /// quantisation, the calibration, the zero's and tare's own.
    pub sigma_n: Option<f64>,
    /// Axial force the sleeve holds (N), when the left tip is read too.
    pub friction_n: Option<f64>,
    /// The sliding length the weight was read at (m).
    pub a_eq_m: Option<f64>,
    /// Status bits.
    pub status: Status,
}

/// Guidance back to balance from the latest weighing: what holds the rod
/// where it is and where it would balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guidance {
    /// Axial force the sleeve holds, positive toward a longer left arm (N).
    pub held_n: f64,
    /// Its standard deviation (N).
    pub held_sigma_n: f64,
    /// The configured breakaway friction (N).
    pub limit_n: f64,
    /// From the rod's sliding length now to the frictionless balance of
    /// the weight read (m), positive toward a longer left arm; `None` when
    /// the weight has no balance on the travel.
    pub to_balance_m: Option<f64>,
    /// dF/da at the balance (N/m).
    pub stiffness_n_per_m: Option<f64>,
}

/// The fraction of the breakaway friction above which a held rod is
/// flagged `near_breakaway`.
pub const NEAR_BREAKAWAY_FRACTION: f64 = 0.8;

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandError {
    /// Zero and tare need a stable weight.
    NotStable,
    /// There is no weight to zero or tare (out of range, a fault, starting).
    NoWeight,
    /// A tare that is negative, not finite or above the capacity (a
    /// preset one, or the net weight on the pan below zero).
    BadTare,
    /// Home: the left tip says the rod is not against the home stop.
    NotAtStop,
}

/// The measurement pipeline.
///
/// `T` holds the per-scale tables of the friction fit (16 KiB): by value
/// by default, or a `&'static mut FrictionInverter` that a board keeps in
/// a zero-initialised static, so that the tables are never a temporary on
/// its stack.
#[derive(Debug, Clone)]
pub struct Pipeline<T = FrictionInverter> {
    /// The friction-aware fit from per-scale tables (built with the
    /// configuration; the same weights as core's exact fit).
    fit: T,
    /// Whether the build of this configuration's tables has been started
    /// (the first sample starts it; each sample then does one step).
    build_started: bool,
    /// The stored record lacks a calibration key: no weight
    /// ([`Pipeline::set_uncalibrated`]).
    uncalibrated: bool,
    /// Everything else, as a configuration starts it.
    st: State,
}

/// What the configuration fixes, derived once.
#[derive(Debug, Clone, Copy)]
struct Derived {
    psi0: AngleModel,
    psie: AngleModel,
    window_ms: u32,
    band_n: f64,
    /// Max + 9 e (N).
    over_n: f64,
    /// Standard deviation of a count's quantisation and the encoder's
    /// noise (m).
    sigma_a_m: f64,
}

/// The last weighing, kept while no reading changes.
#[derive(Debug, Clone, Copy)]
struct Weighing {
    fit: Result<FrictionFit, Error>,
    uses_psi0: bool,
}

/// The pipeline's state apart from its tables: what a configuration
/// change starts over.
#[derive(Debug, Clone)]
struct State {
    cfg: Config,
    scale: Scale,
    d: Derived,
    psi0: AngleTrack,
    psie: AngleTrack,
    length: LengthTrack,
    /// The last fitted sliding length (m): the next fit starts there.
    last_a_fit: Option<f64>,
    weighing: Option<Weighing>,
    /// Whether the left tip entered the last weighing, and since when.
    uses_psi0: bool,
    uses_psi0_ms: u32,
    zero_n: f64,
    tare_n: f64,
    tared: bool,
    zeroed: bool,
    stability: Stability,
    last_gross: Option<f64>,
    last_stable: bool,
    /// The sliding length the last weighing used (m).
    last_a: Option<f64>,
    /// An index mark's length learned and not yet taken for storing.
    index_learned: bool,
}

impl State {
    fn new(cfg: Config, scale: Scale) -> Self {
        let tol = 0.1;
        let d = Derived {
            psi0: AngleModel::new(cfg.psi0, -tol, cfg.alpha_rad + tol, cfg.filter_s),
            psie: AngleModel::new(
                cfg.psie,
                FRAC_PI_2.max(cfg.alpha_rad) - tol,
                PI + tol,
                cfg.filter_s,
            ),
            window_ms: libm::ceil(cfg.stable_window_s * 1e3) as u32,
            band_n: cfg.stable_band_e * cfg.scale_interval_n,
            over_n: cfg.capacity_n + 9.0 * cfg.scale_interval_n,
            sigma_a_m: libm::sqrt(
                1.0 / (12.0 * cfg.quad.counts_per_m * cfg.quad.counts_per_m)
                    + cfg.quad.noise_m * cfg.quad.noise_m,
            ),
        };
        State {
            cfg,
            scale,
            d,
            psi0: AngleTrack::new(),
            psie: AngleTrack::new(),
            // Homing after each start: no length until it is done.
            length: if cfg.homing == 0 {
                LengthTrack::new(cfg.quad)
            } else {
                LengthTrack::unreferenced()
            },
            last_a_fit: None,
            weighing: None,
            uses_psi0: false,
            uses_psi0_ms: 0,
            zero_n: 0.0,
            tare_n: 0.0,
            tared: false,
            zeroed: false,
            stability: Stability::new(),
            last_gross: None,
            last_stable: false,
            last_a: None,
            index_learned: false,
        }
    }

    /// A command changed the weight's reference: stability starts over.
    fn restart_stability(&mut self) {
        self.stability.clear();
        self.last_stable = false;
    }
}

/// The validated scale of a configuration (what [`Pipeline::new`] checks).
pub fn scale_of(cfg: &Config) -> Result<Scale, ConfigError> {
    cfg.validate()
}

impl Pipeline {
    /// A pipeline for this configuration ([`Config::validate`]d), its
    /// tables built and held by value.
    pub fn new(cfg: Config) -> Result<Self, ConfigError> {
        let scale = cfg.validate()?;
        let mut p = Pipeline::with_tables(cfg, scale, FrictionInverter::EMPTY);
        p.fit.rebuild(&scale);
        p.build_started = true;
        Ok(p)
    }
}

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// A pipeline for a configuration already validated as `scale`, with
    /// `tables` as the storage of its per-scale tables (their content does
    /// not matter): the samples build them in place, one step each (about
    /// 70 steps of a million instructions on a 100 MHz Cortex-M4F, 10 ms
    /// each), and there is no weight until they stand.
    pub fn with_tables(cfg: Config, scale: Scale, tables: T) -> Self {
        Pipeline {
            fit: tables,
            build_started: false,
            uncalibrated: false,
            st: State::new(cfg, scale),
        }
    }

    /// Takes a new configuration in place: the same as a new pipeline
    /// (filters, zero and tare start over) but with the per-scale tables
    /// rebuilt where they are, so that no 16 KiB pipeline is a temporary on
    /// the instrument's stack. An invalid configuration changes nothing.
    pub fn reconfigure(&mut self, cfg: Config) -> Result<(), ConfigError> {
        let scale = cfg.validate()?;
        let old = self.st.cfg;
        let mut st = State::new(cfg, scale);
        // A homing stays valid under a configuration that counts the same
        // way (the same encoder scale and sense, still homing at that stop).
        let same_count = old.quad.counts_per_m == cfg.quad.counts_per_m
            && old.quad.direction == cfg.quad.direction
            && old.homing == cfg.homing;
        if cfg.homing != 0 && same_count {
            st.length = st.length.with_reference_of(&self.st.length);
        }
        self.st = st;
        self.fit.borrow_mut().start_build(&scale);
        self.build_started = true;
        Ok(())
    }

    /// Whether the weighing tables are being built (no weight meanwhile).
    pub fn building(&self) -> bool {
        !self.build_started || self.fit.borrow().building()
    }

    /// One step of a table build under way (an exact arm solution, at
    /// most 350,000 instructions on a Cortex-M4F): what a board calls
    /// while it has nothing else to do, so that the tables stand sooner
    /// than one step per sample allows. Whether steps remain.
    pub fn build_step(&mut self) -> bool {
        if !self.build_started {
            self.fit.borrow_mut().start_build(&self.st.scale);
            self.build_started = true;
        }
        self.fit.borrow_mut().build_step()
    }

    /// The configuration in force.
    pub fn config(&self) -> &Config {
        &self.st.cfg
    }

    /// Whether the configuration lacks calibration keys (the stored
    /// record's, said by the application): then there is no weight and
    /// the status says `uncalibrated`, whatever the sensors read.
    pub fn set_uncalibrated(&mut self, uncalibrated: bool) {
        if self.uncalibrated != uncalibrated {
            self.uncalibrated = uncalibrated;
            self.st.restart_stability();
        }
    }

    /// Whether the configuration lacks calibration keys.
    pub fn uncalibrated(&self) -> bool {
        self.uncalibrated
    }

    /// Processes one tick.
    pub fn on_sample(&mut self, t_ms: u32, raw: RawSample) -> Measurement {
        // One step of a table build per sample: the link is served between
        // steps, and the sensors' tracks keep running meanwhile.
        let building = self.build_step();
        let uncalibrated = self.uncalibrated;
        let st = &mut self.st;
        st.length.update(
            raw.quad_count,
            raw.quad_invalid,
            t_ms,
            (st.cfg.lbar_m, st.cfg.end_margin_m),
        );
        if let Some(c) = raw.quad_index {
            index_mark(st, c);
        }
        if raw.home_switch && st.cfg.homing != 0 && !st.length.moving(t_ms) {
            // At rest against the home stop, its switch closed: referenced
            // there, this count (not while the rod passes the switch's
            // travel on its way in or out).
            st.length
                .reference_at(home_stop(st.cfg.homing), st.cfg.lbar_m, &st.cfg.quad);
        }
        let moving = st.length.moving(t_ms);
        let mut dirty = st.weighing.is_none();
        if let Some(s) = raw.psi0 {
            st.psi0.update(s.code, s.valid, t_ms, moving, &st.d.psi0);
            dirty = true;
        }
        if let Some(s) = raw.psie {
            st.psie.update(s.code, s.valid, t_ms, moving, &st.d.psie);
            dirty = true;
        }
        let r0 = st.psi0.reading(&st.d.psi0);
        let re = st.psie.reading(&st.d.psie);
        if dirty && !building && !st.length.referenced() {
            self.try_reference_at_stop(t_ms, r0, re);
        }
        let st = &mut self.st;
        let a = st.length.length().filter(|_| !st.length.fault());
        dirty |= a != st.last_a;
        st.last_a = a;
        if building {
            // No weight from half-built tables (every fit would fall back
            // to the exact one, 3.5 M instructions).
            st.weighing = None;
        } else if dirty {
            st.weighing = Some(Weighing {
                fit: weigh(self.fit.borrow(), st, r0, re, a),
                uses_psi0: r0.is_some(),
            });
        }
        let w = st.weighing.unwrap_or(Weighing {
            fit: Err(Error::NoReadings),
            uses_psi0: false,
        });
        if w.uses_psi0 != st.uses_psi0 {
            st.uses_psi0 = w.uses_psi0;
            st.uses_psi0_ms = t_ms;
        }

        let mut status = Status::default();
        // A left tip outside its range is a sensor or calibration fault.
        let psi0_off = st.psi0.below() || st.psi0.above();
        status.set_if(Status::FAULT_PSI0, st.psi0.fault(&st.d.psi0) || psi0_off);
        status.set_if(Status::FAULT_PSIE, st.psie.fault(&st.d.psie));
        status.set_if(Status::FAULT_A_EQ, st.length.fault());
        status.set_if(Status::UNREFERENCED, !st.length.referenced());
        status.set_if(Status::SLIDING, moving);
        let at_stop = a.and_then(|a| {
            if a <= st.cfg.end_margin_m {
                Some(Stop::Weight)
            } else if a >= st.cfg.lbar_m - st.cfg.end_margin_m {
                Some(Stop::Counterweight)
            } else {
                None
            }
        });
        status.set_if(Status::END_STOP, at_stop.is_some());
        let fit = w.fit.as_ref().ok();
        let gross = fit.map(|f| f.p2_n);
        // The range state: exactly one (none is known without a
        // calibration: in range, no weight).
        let range = if uncalibrated {
            Range::In
        } else if st.psie.above() || gross.is_some_and(|g| g > st.d.over_n) {
            Range::Over
        } else if st.psie.below() || at_stop == Some(Stop::Counterweight) {
            Range::Under
        } else {
            match w.fit {
                Err(Error::OverRange) => Range::Over,
                Err(Error::BelowRange) => Range::Under,
                _ => Range::In,
            }
        };
        status.set(range.bits());
        if let Some(f) = fit.filter(|_| !uncalibrated) {
            let chi2_bad = f.dof > 0 && f.chi2 / f.dof as f64 > st.cfg.max_chi2;
            // Friction holds a rod at rest, not a sliding one.
            let held = held_force(&st.cfg, f);
            let held_bad = at_stop.is_none()
                && !moving
                && f.dof > 0
                && held.abs() - 3.0 * f.friction_sigma_n > st.cfg.max_friction_n;
            status.set_if(Status::INCONSISTENT, chi2_bad || held_bad);
            // Held, but close to breaking away: a knock sets it running.
            let near = at_stop.is_none()
                && !moving
                && !held_bad
                && held.abs() > NEAR_BREAKAWAY_FRACTION * st.cfg.max_friction_n;
            status.set_if(Status::NEAR_BREAKAWAY, near);
        }
        let gross = gross.filter(|_| range == Range::In && !uncalibrated);
        status.set_if(Status::UNCALIBRATED, uncalibrated);
        let readable = a.is_some() && re.is_some();
        if gross.is_none() && range == Range::In && readable && !building && !uncalibrated {
            // The readings fit no state of the scale.
            status.set(Status::INCONSISTENT);
        }
        st.last_gross = gross;
        let net = gross.map(|g| g - st.zero_n - st.tare_n);
        let sigma = fit.filter(|_| gross.is_some()).map(|f| {
            let own = 1.0 + st.zeroed as u8 as f64 + st.tared as u8 as f64;
            let b = st.cfg.b_rel_sigma * f.p2_n;
            libm::sqrt(f.sigma_n * f.sigma_n * own + b * b)
        });
        if net.is_none() {
            status.set(Status::NO_WEIGHT);
        }
        match net {
            Some(n) => st.stability.push(n, t_ms, st.d.band_n),
            None => st.stability.clear(),
        }
        // Settled: every reading the weight uses unchanged, on healthy
        // sensors, for the window.
        let mut since = later(st.length.since_ms(), st.psie.since_ms());
        if st.uses_psi0 {
            since = later(later(since, st.psi0.since_ms()), st.uses_psi0_ms);
        }
        let pending = st.psie.pending(&st.d.psie) || (st.uses_psi0 && st.psi0.pending(&st.d.psi0));
        let window = st.d.window_ms;
        let stable = net.is_some()
            && status.0 & NOT_STABLE == 0
            && !pending
            && t_ms.wrapping_sub(since) >= window
            && st.stability.held(t_ms, window);
        st.last_stable = stable;
        if stable {
            status.set(Status::STABLE);
            if let Some(g) = gross {
                if (g - st.zero_n).abs() <= st.cfg.zero_tracking_band_e * st.cfg.scale_interval_n
                    && !st.tared
                {
                    st.zero_n += st.cfg.zero_tracking_gain * (g - st.zero_n);
                }
            }
        }
        status.set_if(Status::ZEROED, st.zeroed);
        status.set_if(Status::TARED, st.tared);
        Measurement {
            t_ms,
            p2_n: net,
            gross_n: gross,
            sigma_n: sigma,
            friction_n: fit
                .filter(|f| f.dof > 0 && at_stop.is_none())
                .map(|f| f.friction_n),
            a_eq_m: fit.map(|f| f.a_eq_m).filter(|_| gross.is_some()),
            status,
        }
    }

    /// With the length unreferenced and the rod at rest, whether it rests
    /// against the weight's end stop (a = 0), and if so references the
    /// count there. Two conditions, each ruling out what the other cannot:
    /// the left tip reads closer to the sleeve angle than it would at a
    /// probe length `a_p` (so a < a_p), and the axial force at `a_p` pulls
    /// toward the stop harder than the sleeve's friction can hold (the
    /// force grows with a, so no length below `a_p` can hold the rod
    /// either). The counterweight's end needs no reference: no weight is
    /// read there.
    fn try_reference_at_stop(
        &mut self,
        t_ms: u32,
        r0: Option<Observation>,
        re: Option<Observation>,
    ) {
        let st = &mut self.st;
        let (Some(l), Some(e)) = (r0, re) else {
            return;
        };
        let w = st.d.window_ms;
        let settled = |since: u32| t_ms.wrapping_sub(since) >= w;
        if !(settled(st.length.since_ms())
            && settled(st.psi0.since_ms())
            && settled(st.psie.since_ms()))
            || st.length.fault()
        {
            return;
        }
        let inv = self.fit.borrow();
        let c = &st.cfg;
        let q = 1.0 / c.quad.counts_per_m;
        let mut a_p = q;
        while a_p < 0.25 * c.lbar_m {
            let Some(p) = inv.psi0_at(a_p) else {
                return;
            };
            if l.value - p > 4.0 * l.sigma {
                break;
            }
            a_p *= 2.0;
        }
        if a_p >= 0.25 * c.lbar_m || c.alpha_rad - l.value > 4.0 * l.sigma {
            return;
        }
        let r = Readings {
            psi0_rad: None,
            psie_rad: Some(e),
            a_eq_m: Some(Observation {
                value: a_p,
                sigma: st.d.sigma_a_m,
            }),
        };
        // The fit without the left tip: mode 3 at a_p, and the axial force
        // of both arms there.
        let Ok(f) = inv.fit(&r) else {
            return;
        };
        if f.friction_n < -c.max_friction_n {
            st.length.reference_at(Stop::Weight, c.lbar_m, &c.quad);
            st.last_a_fit = None;
        }
    }

    /// Guidance back to balance from the latest weighing (`None` without
    /// a weight in range): the held force and its limit, and the distance
    /// to the balance of the weight read, found on the weighing tables
    /// (about as costly as a weighing: ask for it at the stream's rate,
    /// not every sample).
    pub fn guidance(&self) -> Option<Guidance> {
        let st = &self.st;
        st.last_gross?;
        let f = st.weighing.as_ref()?.fit.as_ref().ok()?;
        let spring = (st.cfg.spring_n_per_m, st.cfg.spring_rest_m);
        let psie = st.psie.reading(&st.d.psie).map(|o| o.value);
        let balance = self
            .fit
            .borrow()
            .balance_from(f.p2_n, f.a_eq_m, spring, psie);
        Some(Guidance {
            held_n: held_force(&st.cfg, f),
            held_sigma_n: f.friction_sigma_n,
            limit_n: st.cfg.max_friction_n,
            to_balance_m: balance.map(|(a, _)| a - f.a_eq_m),
            stiffness_n_per_m: balance.map(|(_, k)| k),
        })
    }

    /// Homes the sliding length (the `Home` request): the rod rests
    /// against the configured home stop now, so its count is referenced
    /// there. Needs a configuration that homes (`homing` 1 or 2), a count
    /// that has stood still for the stability window on a quiet encoder;
    /// `NotStable` otherwise.
    pub fn home(&mut self, t_ms: u32) -> core::result::Result<(), CommandError> {
        // The check below needs the weighing tables.
        if self.building() {
            return Err(CommandError::NotStable);
        }
        let st = &mut self.st;
        let settled = t_ms.wrapping_sub(st.length.since_ms()) >= st.d.window_ms;
        if st.cfg.homing == 0 {
            return Err(CommandError::NotAtStop);
        }
        if !settled || st.length.fault() || !st.length.has_count() {
            return Err(CommandError::NotStable);
        }
        // At the weight's end stop the left arm is gone and its tip reads
        // alpha: a healthy left encoder that reads clearly less (more than
        // at 2 mm of arm, with 4 sigma to spare) says the rod is elsewhere.
        if home_stop(st.cfg.homing) == Stop::Weight {
            let reading = st.psi0.reading(&st.d.psi0);
            let at_2mm = self.fit.borrow().psi0_at(2e-3);
            if let (Some(r), Some(p)) = (reading, at_2mm) {
                if st.cfg.alpha_rad - r.value > (st.cfg.alpha_rad - p) + 4.0 * r.sigma {
                    return Err(CommandError::NotAtStop);
                }
            }
        }
        st.length
            .reference_at(home_stop(st.cfg.homing), st.cfg.lbar_m, &st.cfg.quad);
        st.last_a_fit = None;
        st.restart_stability();
        Ok(())
    }

    /// The index mark's length (m) once it has been learned (homed, then
    /// over the mark) and the rod rests again: the application stores the
    /// configuration, which holds it as `index_a_m`. Once per learning.
    pub fn take_learned_index(&mut self, t_ms: u32) -> Option<f64> {
        let st = &mut self.st;
        if st.index_learned && !st.length.moving(t_ms) {
            st.index_learned = false;
            Some(st.cfg.index_a_m)
        } else {
            None
        }
    }

    /// The sliding length (m) a count stands for under the reference in
    /// force; `None` while not homed.
    pub fn length_of(&self, count: i32) -> Option<f64> {
        self.st.length.length_of(count)
    }

    /// Whether the sliding length is referenced (homed, or counting right
    /// from start).
    pub fn homed(&self) -> bool {
        self.st.length.referenced()
    }

    /// Sets zero at the present gross weight (needs a stable reading).
    pub fn zero(&mut self) -> core::result::Result<(), CommandError> {
        let g = self.stable_gross()?;
        self.st.zero_n = g;
        self.st.tare_n = 0.0;
        self.st.tared = false;
        self.st.zeroed = true;
        self.st.restart_stability();
        Ok(())
    }

    /// Tares the present load (needs a stable reading); a negative net
    /// weight (below half an interval under zero) is refused
    /// ([`CommandError::BadTare`]: zero instead), as a preset tare is.
    pub fn tare(&mut self) -> core::result::Result<(), CommandError> {
        let g = self.stable_gross()?;
        self.take_tare(g)
    }

    /// Tares the gross weight `g` (N): the tare is its part above the
    /// zero, from 0 (a net within half an interval under zero shows as
    /// zero and tares as 0) to the capacity.
    fn take_tare(&mut self, g: f64) -> core::result::Result<(), CommandError> {
        let t = g - self.st.zero_n;
        if !(t >= -0.5 * self.st.cfg.scale_interval_n && t <= self.st.cfg.capacity_n) {
            return Err(CommandError::BadTare);
        }
        self.st.tare_n = t.max(0.0);
        // Tared even when the load is the zero itself (tare_n 0).
        self.st.tared = true;
        self.st.restart_stability();
        Ok(())
    }

    /// Sets zero at the present gross weight, stable or not (MT-SICS
    /// `ZI`); whether the weight was stable.
    pub fn zero_now(&mut self) -> core::result::Result<bool, CommandError> {
        let stable = self.is_stable();
        let g = self.st.last_gross.ok_or(CommandError::NoWeight)?;
        self.st.zero_n = g;
        self.st.tare_n = 0.0;
        self.st.tared = false;
        self.st.zeroed = true;
        self.st.restart_stability();
        Ok(stable)
    }

    /// Tares the present load, stable or not (MT-SICS `TI`); whether the
    /// weight was stable. A negative net weight is refused as by
    /// [`Pipeline::tare`].
    pub fn tare_now(&mut self) -> core::result::Result<bool, CommandError> {
        let stable = self.is_stable();
        let g = self.st.last_gross.ok_or(CommandError::NoWeight)?;
        self.take_tare(g)?;
        Ok(stable)
    }

    /// Presets a known tare (N), from 0 to the capacity (MT-SICS `TA`).
    pub fn preset_tare(&mut self, tare_n: f64) -> core::result::Result<(), CommandError> {
        if !(tare_n >= 0.0 && tare_n <= self.st.cfg.capacity_n) {
            return Err(CommandError::BadTare);
        }
        self.st.tare_n = tare_n;
        self.st.tared = true;
        self.st.restart_stability();
        Ok(())
    }

    /// The net weight of the latest sample with the zero and tare in force
    /// now (N): a reading right after a tare is net of it. `None` when the
    /// latest sample gave no weight.
    pub fn net_now(&self) -> Option<f64> {
        self.st
            .last_gross
            .map(|g| g - self.st.zero_n - self.st.tare_n)
    }

    /// The zero and tare in force (zero tracking included).
    pub fn zero_tare(&self) -> ZeroTare {
        ZeroTare {
            zero_n: self.st.zero_n,
            tare_n: self.st.tare_n,
            zeroed: self.st.zeroed,
            tared: self.st.tared,
        }
    }

    /// Puts back a zero and tare saved earlier (a non-finite value is
    /// ignored, leaving the scale unzeroed).
    pub fn restore_zero_tare(&mut self, z: ZeroTare) {
        if z.zero_n.is_finite() && z.tare_n.is_finite() {
            self.st.zero_n = z.zero_n;
            self.st.tare_n = z.tare_n;
            self.st.zeroed = z.zeroed;
            self.st.tared = z.tared;
            self.st.restart_stability();
        }
    }

    /// Removes the tare.
    pub fn clear_tare(&mut self) {
        self.st.tare_n = 0.0;
        self.st.tared = false;
        self.st.restart_stability();
    }

    /// Whether the weight is stable now (a zero or tare restarts the
    /// window, so this can differ from the last measurement's status).
    pub fn is_stable(&self) -> bool {
        self.stable_gross().is_ok()
    }

    fn stable_gross(&self) -> core::result::Result<f64, CommandError> {
        match self.st.last_gross {
            Some(g) if self.st.last_stable => Ok(g),
            _ => Err(CommandError::NotStable),
        }
    }
}

/// The axial force the sleeve holds (N): the arms' net force less the
/// centring spring's, `F(a) - k (a - a_rest)`.
fn held_force(c: &Config, f: &FrictionFit) -> f64 {
    f.friction_n - c.spring_n_per_m * (f.a_eq_m - c.spring_rest_m)
}

/// The rod passed the length encoder's index mark, the hardware latching
/// `count` there. With the mark's length known the count is referenced
/// there (a reference lost to missed counts comes back; one that has
/// drifted by more than half a count is put right); homed and not known,
/// the mark's length is learned, for the application to store.
fn index_mark(st: &mut State, count: i32) {
    if st.length.fault() {
        return;
    }
    let known = st.cfg.index_a_m;
    if known >= 0.0 {
        let half = 0.5 / st.cfg.quad.counts_per_m;
        let off = st
            .length
            .length_of(count)
            .is_none_or(|a| (a - known).abs() > half);
        if off {
            st.length.reference_count(count, known, &st.cfg.quad);
            st.last_a_fit = None;
            st.restart_stability();
        }
    } else if let Some(a) = st.length.length_of(count) {
        if (0.0..=st.cfg.lbar_m).contains(&a) {
            st.cfg.index_a_m = a;
            st.index_learned = true;
        }
    }
}

/// The end stop a `homing` key value homes at.
fn home_stop(homing: u8) -> Stop {
    if homing == 2 {
        Stop::Counterweight
    } else {
        Stop::Weight
    }
}

/// The weight from the right tip and the sliding length (and the left tip
/// when it works): core's friction-aware fit, started at the last fitted
/// length. Without the right tip or a referenced length no weight is
/// given: the modes that do without one of them rest on the axial
/// balance, which the sleeve's friction breaks by up to its breakaway
/// force (hundreds of sigma).
fn weigh(
    inv: &FrictionInverter,
    st: &mut State,
    r0: Option<Observation>,
    re: Option<Observation>,
    a: Option<f64>,
) -> Result<FrictionFit, Error> {
    let (Some(e), Some(a)) = (re, a) else {
        st.last_a_fit = None;
        return Err(Error::NoReadings);
    };
    // B's uncertainty is the left-arm model's: the bend alpha - psi0
    // scales with 1/B (exactly for a small bend, less for a large one), so
    // the model's psi0 carries (alpha - psi0) b_rel_sigma beside the
    // reading's own sigma, and chi-square does not call a drifted B an
    // inconsistency the sigma already allows for.
    let r0 = r0.map(|o| {
        let m = (st.cfg.alpha_rad - o.value) * st.cfg.b_rel_sigma;
        Observation {
            value: o.value,
            sigma: libm::sqrt(o.sigma * o.sigma + m * m),
        }
    });
    let readings = Readings {
        psi0_rad: r0,
        psie_rad: Some(e),
        a_eq_m: Some(Observation {
            value: elastica_core::clamp(a, 0.0, st.cfg.lbar_m),
            sigma: st.d.sigma_a_m,
        }),
    };
    let f = inv.fit_near(&readings, st.last_a_fit.take());
    st.last_a_fit = f.as_ref().ok().map(|f| f.a_eq_m);
    f
}
