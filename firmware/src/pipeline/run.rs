//! The per-sample state machine.

use super::config::{AngleCal, Config};
use super::convert;
use super::stability::Stability;
use super::status::Status;
use super::zero::ZeroTare;
use core::borrow::BorrowMut;
use elastica_core::invert::{FrictionInverter, Observation, Readings, angles, length_p2};
use elastica_core::{Error, Result, Scale};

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
}

/// One output of the pipeline. A weight is never NaN: it is absent when it
/// cannot be computed, and the status says why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time (ms).
    pub t_ms: u32,
    /// Net weight (N): gross minus zero minus tare.
    pub p2_n: Option<f64>,
    /// Gross weight on the pan (N).
    pub gross_n: Option<f64>,
    /// Standard deviation of the weight (N).
    pub sigma_n: Option<f64>,
    /// Axial force the sleeve holds (N), when all three sensors work.
    pub friction_n: Option<f64>,
    /// Status bits.
    pub status: Status,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandError {
    /// Zero and tare need a stable weight.
    NotStable,
}

/// Per-encoder checks and filter.
#[derive(Debug, Clone, Copy, PartialEq)]
struct AngleTrack {
    filtered: Option<f64>,
    last_code: Option<u16>,
    same: u16,
    spikes: u16,
    fault: bool,
    /// The latest sample lay below / above the angle's physical range.
    below: bool,
    above: bool,
}

impl AngleTrack {
    const fn new() -> Self {
        AngleTrack {
            filtered: None,
            last_code: None,
            same: 0,
            spikes: 0,
            fault: false,
            below: false,
            above: false,
        }
    }

    /// Takes a sample within `[lo, hi]` (rad); `k` is the filter gain.
    fn update(
        &mut self,
        s: AngleSample,
        cal: &AngleCal,
        lo: f64,
        hi: f64,
        k: f64,
        stuck_after: u16,
    ) {
        if !s.valid {
            self.fault = true;
            self.filtered = None;
            return;
        }
        self.same = if self.last_code == Some(s.code) {
            self.same.saturating_add(1)
        } else {
            0
        };
        self.last_code = Some(s.code);
        let x = convert::angle(s.code, cal);
        // Out of the physical range is a state of the scale (an end stop),
        // not of the sensor: reported, kept out of the filter.
        self.below = x < lo;
        self.above = x > hi;
        if self.below || self.above {
            self.filtered = None;
            self.fault = self.same >= stuck_after;
            return;
        }
        // A single wild code is a glitch: skip it; many in a row are a fault.
        let spike = self
            .filtered
            .is_some_and(|f| (x - f).abs() > 50.0 * cal.sigma_rad + 0.02);
        if spike {
            self.spikes = self.spikes.saturating_add(1);
            self.fault = self.spikes > 5;
            if self.fault {
                self.filtered = None;
            }
            return;
        }
        self.spikes = 0;
        self.fault = self.same >= stuck_after;
        self.filtered = Some(match self.filtered {
            Some(f) => f + k * (x - f),
            None => x,
        });
    }

    fn reading(&self, sigma: f64) -> Option<Observation> {
        if self.fault {
            None
        } else {
            self.filtered.map(|value| Observation { value, sigma })
        }
    }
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
    /// Whether `fit` holds this configuration's tables (else the next
    /// sample builds them in place).
    tables_ready: bool,
    /// Everything else, as a configuration starts it.
    st: State,
}

/// The pipeline's state apart from its tables: what a configuration
/// change starts over.
#[derive(Debug, Clone)]
struct State {
    cfg: Config,
    scale: Scale,
    /// The last fitted sliding length (m): the next fit starts there.
    last_a_fit: Option<f64>,
    /// Gain of the angle filters, `2 / (filter_samples + 1)`.
    gain: f64,
    /// sigma of a filtered angle over sigma of one sample.
    shrink: f64,
    psi0: AngleTrack,
    psie: AngleTrack,
    invalid_rate: f64,
    last_invalid: u32,
    last_t_ms: Option<u32>,
    zero_n: f64,
    tare_n: f64,
    tared: bool,
    zeroed: bool,
    stability: Stability,
    last_gross: Option<f64>,
}

impl State {
    fn new(cfg: Config, scale: Scale) -> Self {
        let gain = 2.0 / (cfg.filter_samples.max(1) as f64 + 1.0);
        State {
            cfg,
            scale,
            last_a_fit: None,
            gain,
            shrink: libm::sqrt(gain / (2.0 - gain)),
            psi0: AngleTrack::new(),
            psie: AngleTrack::new(),
            invalid_rate: 0.0,
            last_invalid: 0,
            last_t_ms: None,
            zero_n: 0.0,
            tare_n: 0.0,
            tared: false,
            zeroed: false,
            stability: Stability::new(cfg.stable_window),
            last_gross: None,
        }
    }
}

/// The validated scale of a configuration (what [`Pipeline::new`] checks).
pub fn scale_of(cfg: &Config) -> Result<Scale> {
    Scale::new(cfg.alpha_rad, cfg.p1_n, cfg.b_nm2, cfg.lbar_m, cfg.l_star_m)
}

impl Pipeline {
    /// A pipeline for this configuration (validated through core's
    /// `Scale`), its tables built and held by value.
    pub fn new(cfg: Config) -> Result<Self> {
        let scale = scale_of(&cfg)?;
        let mut p = Pipeline::with_tables(cfg, scale, FrictionInverter::EMPTY);
        p.build_tables();
        Ok(p)
    }
}

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// A pipeline for a configuration already validated as `scale`, with
    /// `tables` as the storage of its per-scale tables (their content does
    /// not matter): the first sample builds them in place (0.7 s on a
    /// 100 MHz Cortex-M4F).
    pub fn with_tables(cfg: Config, scale: Scale, tables: T) -> Self {
        Pipeline {
            fit: tables,
            tables_ready: false,
            st: State::new(cfg, scale),
        }
    }

    /// Takes a new configuration in place: the same as a new pipeline
    /// (filters, zero and tare start over) but with the per-scale tables
    /// rebuilt where they are, so that no 16 KiB pipeline is a temporary on
    /// the instrument's stack. An invalid configuration changes nothing.
    pub fn reconfigure(&mut self, cfg: Config) -> Result<()> {
        self.st = State::new(cfg, scale_of(&cfg)?);
        self.build_tables();
        Ok(())
    }

    /// Builds the per-scale tables in place for the configuration in force.
    fn build_tables(&mut self) {
        self.fit.borrow_mut().rebuild(&self.st.scale);
        self.tables_ready = true;
    }

    /// The configuration in force.
    pub fn config(&self) -> &Config {
        &self.st.cfg
    }

    /// Processes one tick.
    pub fn on_sample(&mut self, t_ms: u32, raw: RawSample) -> Measurement {
        if !self.tables_ready {
            self.build_tables();
        }
        let c = self.st.cfg;
        let k = self.st.gain;
        let tol = 0.1;
        if let Some(s) = raw.psi0 {
            self.st
                .psi0
                .update(s, &c.psi0, -tol, c.alpha_rad + tol, k, c.stuck_samples);
        }
        if let Some(s) = raw.psie {
            let lo = core::f64::consts::FRAC_PI_2.max(c.alpha_rad) - tol;
            self.st.psie.update(
                s,
                &c.psie,
                lo,
                core::f64::consts::PI + tol,
                k,
                c.stuck_samples,
            );
        }
        // Invalid quadrature transitions per second, smoothed over ~1 s.
        let dt = self
            .st
            .last_t_ms
            .map_or(0.0, |t| t_ms.wrapping_sub(t) as f64 * 1e-3);
        self.st.last_t_ms = Some(t_ms);
        let new_invalid = raw.quad_invalid.wrapping_sub(self.st.last_invalid) as f64;
        self.st.last_invalid = raw.quad_invalid;
        if dt > 0.0 {
            let w = dt.min(1.0);
            self.st.invalid_rate += w * (new_invalid / dt - self.st.invalid_rate);
        }
        let a = convert::length(raw.quad_count, &c.quad);
        let a_fault = self.st.invalid_rate > c.max_invalid_per_s
            || !(-c.end_margin_m..=c.lbar_m + c.end_margin_m).contains(&a);

        let mut status = Status::default();
        if self.st.psi0.fault {
            status.set(Status::FAULT_PSI0);
        }
        if self.st.psie.fault {
            status.set(Status::FAULT_PSIE);
        }
        if a_fault {
            status.set(Status::FAULT_A_EQ);
        }
        // End stops: the weight has pulled the rod out (a -> 0, the left arm
        // gone) or the counterweight has (a -> lbar, the right tip at the
        // sleeve angle, below any balancing psie).
        if (!a_fault && a <= c.end_margin_m) || self.st.psie.above {
            status.set(Status::OVER_RANGE);
        }
        if (!a_fault && a >= c.lbar_m - c.end_margin_m) || self.st.psie.below {
            status.set(Status::UNDER_RANGE);
        }
        if self.st.psi0.below || self.st.psi0.above {
            status.set(Status::FAULT_PSI0);
        }
        // Effective sigma of an exponentially filtered angle.
        let shrink = self.st.shrink;
        let r0 = self.st.psi0.reading(c.psi0.sigma_rad * shrink);
        let re = self.st.psie.reading(c.psie.sigma_rad * shrink);
        let ra = (!a_fault).then_some(Observation {
            value: a.clamp(0.0, c.lbar_m),
            sigma: c.quad.sigma_m,
        });
        let result = self.weigh(r0, re, ra, &mut status);
        let (gross, sigma, friction) = match result {
            Ok(v) => v,
            Err(e) => {
                match e {
                    Error::BelowRange => status.set(Status::UNDER_RANGE),
                    Error::OverRange => status.set(Status::OVER_RANGE),
                    _ => {}
                }
                (None, None, None)
            }
        };
        let range = status.has(Status::UNDER_RANGE) || status.has(Status::OVER_RANGE);
        let (gross, sigma) = if range { (None, None) } else { (gross, sigma) };
        self.st.last_gross = gross;
        let net = gross.map(|g| g - self.st.zero_n - self.st.tare_n);
        match net {
            Some(n) => self.st.stability.push(n),
            None => self.st.stability.clear(),
        }
        let band = c.stable_band_e * c.scale_interval_n;
        if net.is_some() && self.st.stability.is_stable(band) {
            status.set(Status::STABLE);
            if let Some(g) = gross {
                if (g - self.st.zero_n).abs() <= c.zero_tracking_band_e * c.scale_interval_n
                    && !self.st.tared
                {
                    self.st.zero_n += c.zero_tracking_gain * (g - self.st.zero_n);
                }
            }
        }
        if self.st.zeroed {
            status.set(Status::ZEROED);
        }
        if self.st.tared {
            status.set(Status::TARED);
        }
        Measurement {
            t_ms,
            p2_n: net,
            gross_n: gross,
            sigma_n: sigma,
            friction_n: friction,
            status,
        }
    }

    /// The weight from whatever works: the friction-aware fit with psie and
    /// a_eq; otherwise the frictionless modes, which friction biases.
    fn weigh(
        &mut self,
        r0: Option<Observation>,
        re: Option<Observation>,
        ra: Option<Observation>,
        status: &mut Status,
    ) -> Result<(Option<f64>, Option<f64>, Option<f64>)> {
        let c = &self.st.cfg;
        match (r0, re, ra) {
            (_, Some(_), Some(_)) => {
                let readings = Readings {
                    psi0_rad: r0,
                    psie_rad: re,
                    a_eq_m: ra,
                };
                let f = self
                    .fit
                    .borrow()
                    .fit_near(&readings, self.st.last_a_fit.take());
                self.st.last_a_fit = f.as_ref().ok().map(|f| f.a_eq_m);
                let f = f?;
                if (f.dof > 0 && f.chi2 / f.dof as f64 > c.max_chi2)
                    || f.friction_n.abs() > c.max_friction_n
                {
                    status.set(Status::INCONSISTENT);
                }
                let friction = (f.dof > 0).then_some(f.friction_n);
                Ok((Some(f.p2_n), Some(f.sigma_n), friction))
            }
            (Some(a0), Some(ae), None) => {
                let e = angles(c.p1_n, a0.value.max(0.0), ae.value)?;
                let sd = elastica_core::invert::Sigmas {
                    psi0_rad: a0.sigma,
                    psie_rad: ae.sigma,
                    a_eq_m: 0.0,
                };
                Ok((Some(e.value), Some(e.sigma(&sd)), None))
            }
            (_, None, Some(a)) => {
                let p = length_p2(&self.st.scale, a.value)?;
                Ok((Some(p), None, None))
            }
            _ => Ok((None, None, None)),
        }
    }

    /// Sets zero at the present gross weight (needs a stable reading).
    pub fn zero(&mut self) -> core::result::Result<(), CommandError> {
        let g = self.stable_gross()?;
        self.st.zero_n = g;
        self.st.tare_n = 0.0;
        self.st.tared = false;
        self.st.zeroed = true;
        self.st.stability.clear();
        Ok(())
    }

    /// Tares the present load (needs a stable reading).
    pub fn tare(&mut self) -> core::result::Result<(), CommandError> {
        let g = self.stable_gross()?;
        self.st.tare_n = g - self.st.zero_n;
        // Tared even when the load is the zero itself (tare_n 0).
        self.st.tared = true;
        self.st.stability.clear();
        Ok(())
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
            self.st.stability.clear();
        }
    }

    /// Removes the tare.
    pub fn clear_tare(&mut self) {
        self.st.tare_n = 0.0;
        self.st.tared = false;
        self.st.stability.clear();
    }

    /// Whether the weight is stable now (a zero or tare restarts the
    /// window, so this can differ from the last measurement's status).
    pub fn is_stable(&self) -> bool {
        self.stable_gross().is_ok()
    }

    fn stable_gross(&self) -> core::result::Result<f64, CommandError> {
        let band = self.st.cfg.stable_band_e * self.st.cfg.scale_interval_n;
        match self.st.last_gross {
            Some(g) if self.st.stability.is_stable(band) => Ok(g),
            _ => Err(CommandError::NotStable),
        }
    }
}
