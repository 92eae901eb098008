//! The per-sample state machine: [`Pipeline::on_sample`] orchestrates
//! the stages (the sensors' tracks, the reference of the sliding length in
//! `reference.rs`, the weighing in `weigh.rs`, the status in
//! `classify.rs`, zero and tare by `ZeroTare`'s rules in `commands.rs`).

mod classify;
mod commands;
mod reference;
mod weigh;

pub use reference::{HOME_SWITCH_SAMPLES, INDEX_WINDOW_COUNTS};
pub use weigh::GuidanceSearch;

use reference::{Probe, home_switch, index_mark};
use weigh::weigh;

use super::angle::{AngleModel, AngleTrack};
use super::config::{Config, ConfigError};
use super::length::{LengthTrack, later};
use super::stability::Stability;
use super::status::Status;
use super::zero::{MAX_TRACKING_E_PER_S, ZeroTare};
use core::borrow::BorrowMut;
use core::f64::consts::{FRAC_PI_2, PI};
use elastica_core::invert::{FrictionFit, FrictionInverter, Observation, Start};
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
    /// Repeatability of the net weight (N), a type A standard
    /// uncertainty: what repeated weighings of this load scatter by, from
    /// the tip encoders' noise as the filter averaged it. `sigma_n` adds
    /// the calibration (B, the encoders' offsets), the quantisation no
    /// averaging removes (of the angles and of the count) and the zero's
    /// and tare's.
    pub repeat_sigma_n: Option<f64>,
    /// The calibration's part of `sigma_n` (N): B's, the offsets' and
    /// their correlations, which every weighing with this calibration
    /// shares (not on the wire; the conformance suite judges it).
    pub cal_sigma_n: Option<f64>,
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
    /// Zero: the gross weight is beyond the zero-setting range (4 % of
    /// Max) of the adjusted zero.
    OutOfZeroRange {
        /// Above the range (else below it).
        above: bool,
    },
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
    /// A build step was taken since the last sample (a board's
    /// [`Pipeline::build_step`] between samples): the sample takes none,
    /// so that a tick holds one step.
    stepped: bool,
    /// The next sample leaves its table work to the one after
    /// ([`Pipeline::defer_weighing`]).
    defer: bool,
    /// The last sample did table work: a weighing, the end stop's
    /// reference search, or a build step ([`Pipeline::worked`]).
    worked: bool,
    /// The stored record lacks a calibration key: no weight
    /// ([`Pipeline::set_uncalibrated`]).
    uncalibrated: bool,
    /// The initial zero at power-up: what became of it.
    initial: InitialZero,
    /// A zero the pipeline set by itself (the initial zero) and the
    /// application has not yet stored.
    zero_to_store: bool,
    /// Everything else, as a configuration starts it.
    st: State,
}

/// The initial zero at power-up (`initial_zero`, OIML R76 4.5.1): set
/// once, at the first stable reading after a start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialZero {
    /// Not configured at this start.
    Off,
    /// Configured, waiting for the first stable reading.
    Pending,
    /// Set at the first stable reading.
    Set,
    /// The first stable reading was beyond 20 % of Max of the adjusted
    /// zero: the stored zero stays in force.
    Refused {
        /// Above the range (else below it).
        above: bool,
    },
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

/// What the sensors' stage found at one tick.
#[derive(Debug, Clone, Copy)]
struct Sensed {
    r0: Option<Observation>,
    re: Option<Observation>,
    /// The sliding length, referenced and on a quiet encoder (m).
    a: Option<f64>,
    moving: bool,
    /// A reading changed: weigh again.
    dirty: bool,
    /// Table work was done or is due: the end stop's reference search,
    /// or the weighing (`dirty` while no table is being built).
    worked: bool,
}

/// The last weighing, kept while no reading changes.
#[derive(Debug, Clone, Copy)]
struct Weighing {
    fit: Result<FrictionFit, Error>,
    /// The fit ran out of its table evaluations for the tick: no weight
    /// yet, none wrong either (it goes on at the next sample).
    unfinished: bool,
    uses_psi0: bool,
    /// Its sigma's parts, worked out once per weighing.
    sig: Option<Sigmas>,
}

/// A weighing's standard deviations, in parts (N^2, N).
#[derive(Debug, Clone, Copy)]
struct Sigmas {
    /// The readings' own variance, once (the zero and tare take it again).
    own_var: f64,
    /// The calibration's variance, with its correlations.
    cal_var: f64,
    /// The repeatability (N).
    repeat_n: Option<f64>,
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
    /// Where the next fit starts: near the last fitted sliding length
    /// (`Near` holds its offset from its length reading, m), or where an
    /// unfinished one stopped ([`weigh`]).
    fit_start: Start,
    /// The end stop's probe search, sample to sample.
    probe: Probe,
    weighing: Option<Weighing>,
    /// Whether the left tip entered the last weighing, and since when.
    uses_psi0: bool,
    uses_psi0_ms: u32,
    zt: ZeroTare,
    stability: Stability,
    last_gross: Option<f64>,
    last_stable: bool,
    /// The time of the last sample (ms): zero tracking's rate.
    last_t_ms: Option<u32>,
    /// The sliding length the last weighing used (m).
    last_a: Option<f64>,
    /// The readings changed in a tick that left its weighing to the next.
    weigh_next: bool,
    /// An index mark's length learned and not yet taken for storing.
    index_learned: bool,
    /// Samples in a row the end-stop switch has read closed.
    switch_run: u16,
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
            fit_start: Start::Cold,
            probe: Probe::Search(0),
            weighing: None,
            uses_psi0: false,
            uses_psi0_ms: 0,
            zt: ZeroTare::default(),
            stability: Stability::new(),
            last_gross: None,
            last_stable: false,
            last_t_ms: None,
            last_a: None,
            weigh_next: false,
            index_learned: false,
            switch_run: 0,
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
            stepped: false,
            defer: false,
            worked: false,
            uncalibrated: false,
            initial: if cfg.initial_zero == 1 {
                InitialZero::Pending
            } else {
                InitialZero::Off
            },
            zero_to_store: false,
            st: State::new(cfg, scale),
        }
    }

    /// Takes a new configuration in place: the same as a new pipeline
    /// (filters, zero and tare start over) but with the per-scale tables
    /// kept when the scale is the same, else rebuilt where they are, so that no 16 KiB pipeline is a temporary on
    /// the instrument's stack. An invalid configuration changes nothing.
    pub fn reconfigure(&mut self, cfg: Config) -> Result<(), ConfigError> {
        let scale = cfg.validate()?;
        self.reconfigure_validated(cfg, scale);
        Ok(())
    }

    /// [`Pipeline::reconfigure`] with a configuration already validated:
    /// `scale` is its [`Config::validate`]'s (the application validates a
    /// change before it stores it, and applies it after).
    pub(crate) fn reconfigure_validated(&mut self, cfg: Config, scale: Scale) {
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
        // The tables depend on the scale alone: a change that keeps it (a
        // display unit, the gravity, a filter) keeps them, or the build of
        // them under way.
        if !(self.build_started && self.fit.borrow().scale() == &scale) {
            self.fit.borrow_mut().start_build(&scale);
            self.build_started = true;
        }
    }

    /// As at power-up for the configuration in force: the initial zero
    /// armed again when it asks for one (an application's start reads its
    /// configuration after making the pipeline).
    pub(crate) fn power_up(&mut self) {
        self.initial = if self.st.cfg.initial_zero == 1 {
            InitialZero::Pending
        } else {
            InitialZero::Off
        };
        self.zero_to_store = false;
    }

    /// Leaves the next sample's table work (its weighing, the end stop's
    /// reference search, a build step of its own) to the sample after,
    /// which does it whether or not a reading moved; the last weighing
    /// stands meanwhile. For a tick whose other work (a request, a
    /// background step) would not leave room for a weighing's 40,000
    /// instructions on a Cortex-M4F. A board should not defer two samples
    /// in a row: the weight would lag.
    pub fn defer_weighing(&mut self) {
        self.defer = true;
    }

    /// Whether the last sample did table work (a weighing, the end stop's
    /// reference search, a build step): the tick is then full, and a board
    /// leaves its background step to the next.
    pub fn worked(&self) -> bool {
        self.worked
    }

    /// Whether the weighing tables are being built (no weight meanwhile).
    pub fn building(&self) -> bool {
        !self.build_started || self.fit.borrow().building()
    }

    /// One step of a table build under way (one arm evaluation or a few
    /// rows of coefficients, at most about 45,000 instructions on a
    /// Cortex-M4F): what a board calls while it has nothing else to do, so
    /// that the tables stand sooner than one step per sample allows. A
    /// sample after such a step takes none of its own. Whether steps
    /// remain.
    pub fn build_step(&mut self) -> bool {
        self.stepped = true;
        self.step_build()
    }

    /// One step of the build, started if need be.
    fn step_build(&mut self) -> bool {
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

    /// Processes one tick: the sensors' tracks and the length's
    /// reference, the weighing, the status, then the net weight, its
    /// sigma, stability and zero tracking.
    pub fn on_sample(&mut self, t_ms: u32, raw: RawSample) -> Measurement {
        // One step of a table build per sample, unless the board took one
        // since the last: the link is served between steps, and the
        // sensors' tracks keep running meanwhile.
        let defer = core::mem::take(&mut self.defer);
        let stepped = core::mem::take(&mut self.stepped);
        let building = if stepped || defer {
            self.building()
        } else {
            self.step_build()
        };
        let s = self.sense(t_ms, raw, building, defer);
        let w = self.weighing(t_ms, &s, building);
        self.worked = s.worked || (building && !stepped && !defer);
        let st = &self.st;
        let c = classify::classify(
            &classify::Found {
                psi0_fault: st.psi0.fault(&st.d.psi0) || st.psi0.below() || st.psi0.above(),
                psie_fault: st.psie.fault(&st.d.psie),
                a_fault: st.length.fault(),
                referenced: st.length.referenced(),
                moving: s.moving,
                a: s.a,
                psie_above: st.psie.above(),
                psie_below: st.psie.below(),
                fit: &w.fit,
                readable: s.a.is_some() && s.re.is_some(),
                building,
                unfinished: w.unfinished,
                uncalibrated: self.uncalibrated,
            },
            &st.cfg,
            st.d.over_n,
        );
        self.settle(t_ms, c, &w)
    }

    /// The sensors' tracks at one tick, and the sliding length's reference
    /// (the index mark, the end-stop switch, the weight's end stop told by
    /// the readings). A deferred sample (`defer`) leaves the search at the
    /// end stop and the weighing to the next.
    #[inline(never)]
    fn sense(&mut self, t_ms: u32, raw: RawSample, building: bool, defer: bool) -> Sensed {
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
        // At rest against the home stop, its switch held closed:
        // referenced there (not while the rod passes the switch's travel on
        // its way in or out, nor on a noisy sample).
        let moving = st.length.moving(t_ms);
        home_switch(st, raw.home_switch, moving, t_ms);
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
        let tried = dirty && !building && !defer && !st.length.referenced();
        let fitted = tried && self.try_reference_at_stop(t_ms, r0, re);
        let st = &mut self.st;
        dirty |= core::mem::take(&mut st.weigh_next);
        let a = st.length.length().filter(|_| !st.length.fault());
        // Weigh again when the length has moved by a twentieth of a count
        // since the last weighing (the mean count at rest glides after a
        // one-count step or a dither: not a weighing every sample).
        let q = 0.05 / st.cfg.quad.counts_per_m;
        dirty |= match (a, st.last_a) {
            (Some(x), Some(y)) => (x - y).abs() > q,
            (None, None) => false,
            _ => true,
        };
        if fitted || defer {
            // A tick that fitted for the reference (or that its board's
            // other work filled) leaves its weighing to the next (each is
            // about a weighing's work on the M4F).
            st.weigh_next |= dirty;
            dirty = false;
        }
        if dirty {
            st.last_a = a;
        }
        Sensed {
            r0,
            re,
            a,
            moving,
            dirty,
            worked: fitted || (dirty && !building),
        }
    }

    /// The weighing of the readings, kept while none changes.
    #[inline(never)]
    fn weighing(&mut self, t_ms: u32, s: &Sensed, building: bool) -> Weighing {
        let st = &mut self.st;
        if building {
            // No weight from half-built tables (every fit would fall back
            // to the exact one, 3.5 M instructions).
            st.weighing = None;
        } else if s.dirty {
            let (fit, unfinished) = match weigh(self.fit.borrow(), st, s.r0, s.re, s.a) {
                Some(fit) => (fit, false),
                None => (Err(Error::NoConvergence), true),
            };
            let sig = fit.as_ref().ok().map(|f| sigmas(st, f));
            st.weighing = Some(Weighing {
                fit,
                unfinished,
                uses_psi0: s.r0.is_some(),
                sig,
            });
        }
        let w = st.weighing.unwrap_or(Weighing {
            fit: Err(Error::NoReadings),
            unfinished: false,
            uses_psi0: false,
            sig: None,
        });
        if w.uses_psi0 != st.uses_psi0 {
            st.uses_psi0 = w.uses_psi0;
            st.uses_psi0_ms = t_ms;
        }
        w
    }

    /// The measurement from the classified weighing: the net weight and
    /// its sigma, stability over the window, zero tracking while stable.
    #[inline(never)]
    fn settle(&mut self, t_ms: u32, c: classify::Classified, w: &Weighing) -> Measurement {
        let st = &mut self.st;
        let (mut status, gross) = (c.status, c.gross);
        let fit = w.fit.as_ref().ok();
        st.last_gross = gross;
        let net = gross.map(|g| st.zt.net(g));
        let sig = w.sig.filter(|_| gross.is_some());
        let sigma = sig.map(|p| libm::sqrt(p.own_var * st.zt.sigmas() + p.cal_var));
        let cal_sigma = sig.map(|p| libm::sqrt(p.cal_var));
        let repeat = sig.and_then(|p| p.repeat_n);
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
        // Zero tracking's step is at most 0.5 e per second of samples (a
        // gap of more than a second counts as one).
        let dt_s = st
            .last_t_ms
            .map_or(0.0, |t0| f64::from(t_ms.wrapping_sub(t0).min(1000)) / 1e3);
        st.last_t_ms = Some(t_ms);
        if stable {
            status.set(Status::STABLE);
            if let Some(g) = gross {
                let (e, max) = (st.cfg.scale_interval_n, st.cfg.capacity_n);
                if self.initial == InitialZero::Pending {
                    self.initial = match st.zt.initial_zero(g, max) {
                        Ok(()) => {
                            self.zero_to_store = true;
                            InitialZero::Set
                        }
                        Err(r) => InitialZero::Refused { above: r.above },
                    };
                } else {
                    let band = st.cfg.zero_tracking_band_e * e;
                    let step = MAX_TRACKING_E_PER_S * e * dt_s;
                    st.zt.track(g, band, st.cfg.zero_tracking_gain, step, max);
                }
            }
        }
        status.set_if(Status::ZEROED, self.st.zt.zeroed);
        let st = &self.st;
        status.set_if(Status::TARED, st.zt.tared);
        Measurement {
            t_ms,
            p2_n: net,
            gross_n: gross,
            sigma_n: sigma,
            repeat_sigma_n: repeat,
            cal_sigma_n: cal_sigma,
            friction_n: fit
                .filter(|f| f.dof > 0 && c.at_stop.is_none())
                .map(|f| f.friction_n),
            a_eq_m: fit.map(|f| f.a_eq_m).filter(|_| gross.is_some()),
            status,
        }
    }
}

/// The parts of a weighing's sigma: [`combined_sigma`]'s, and the
/// repeatability (the readings' noise the filters averaged, through the
/// fit's slopes; the count's quantisation is the same at each weighing
/// while the rod rests at one length, as it does under one load).
fn sigmas(st: &State, f: &FrictionFit) -> Sigmas {
    let (own_var, cal_var) = combined_sigma(&st.cfg, f);
    let repeat_n = st.psie.repeat_sigma(&st.d.psie).and_then(|e| {
        let l = if f.slopes.psi0_n_per_rad != 0.0 {
            st.psi0.repeat_sigma(&st.d.psi0)?
        } else {
            0.0
        };
        Some(f.slopes.sigma_n(e, 0.0, l))
    });
    Sigmas {
        own_var,
        cal_var,
        repeat_n,
    }
}

/// The combined standard uncertainty of a weighing, in parts: the
/// readings' own (noise, quantisation), which the net weight counts once
/// per reading it takes (the gross weight, the zero's and the tare's), and
/// the calibration's once, with its
/// correlations: B's relative error moves P2 by `P2 b_rel`, an offset's
/// error moves it against the reading's slope, and the calibrate fit's
/// correlations between them (an error of B and one of the right-tip
/// offset that cancel at the calibration's loads) enter with their sign.
/// Returns the readings' own variance (once) and the calibration's (N^2).
fn combined_sigma(c: &Config, f: &FrictionFit) -> (f64, f64) {
    let sl = &f.slopes;
    // The fit's sigma carries the offsets' calibration inside each
    // reading's: taken out here, and put back with the correlations.
    let (e, l) = (
        sl.psie_n_per_rad * c.psie.offset_sigma_rad,
        sl.psi0_n_per_rad * c.psi0.offset_sigma_rad,
    );
    let own = (f.sigma_n * f.sigma_n - e * e - l * l).max(0.0);
    let b = c.b_rel_sigma * f.p2_n;
    let [r_b0, r_be, r_0e] = c.cal_corr;
    // dP2 = b eps_B - e eps_e - l eps_0 for unit errors eps.
    let cal = b * b + e * e + l * l - 2.0 * b * e * r_be - 2.0 * b * l * r_b0 + 2.0 * e * l * r_0e;
    (own, cal.max(0.0))
}
