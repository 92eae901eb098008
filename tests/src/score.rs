//! Scoring every reading of a run against the simulator's truth, by the
//! criteria of the conformance suite (METROLOGY.md).

use crate::rig::Rig;
use crate::rods::RodSet;
use elastica_firmware::pipeline::{Measurement, Status};
use elastica_sim::mechanics::Motion;
use elastica_sim::sensors::{AngleReading, code_angle};
use elastica_sim::{EventKind, Fault, Sample, SensorId, scenario};
use std::collections::BTreeSet;

/// The truth is judged once it has been unchanged this long (s).
pub const SETTLE_S: f64 = 0.05;
/// A plateau of a steady load must be stable within this (s).
pub const TIME_TO_STABLE_S: f64 = 1.0;
/// No stable reading may lie further than this many sigma from the truth.
pub const MAX_Z: f64 = 5.0;
/// The share of stable readings within 3 sigma, at least.
pub const WITHIN_3_SIGMA: f64 = 0.99;
/// The observed scatter of repeated weighings over the declared
/// repeatability must lie in this range (a declared one neither too
/// narrow nor too wide); judged where a load is weighed three times or
/// more in a run.
pub const REPEAT_RATIO: (f64, f64) = (0.6, 1.5);
/// Scenarios of steady loads: every plateau must become stable.
pub const STEADY: [&str; 6] = [
    "step-load",
    "weight-sequence",
    "bump",
    "temperature-drift",
    "spring",
    "vibration",
];

/// The plateaus (0 from t = 0, then one per load change, knock or hand)
/// that are right never to become stable, and why. Every other plateau of
/// every scenario must become stable before it ends.
pub const NEVER_STABLE_BY_DESIGN: [(&str, usize, &str); 6] = [
    (
        "stuck-sensor",
        1,
        "the weight arrives on a frozen right-tip encoder: no weight without it",
    ),
    (
        "stuck-flagged",
        1,
        "the weight arrives on a right-tip encoder that flags itself frozen: no weight without it",
    ),
    ("below-range", 1, "under range"),
    ("overload", 1, "over range"),
    ("homing", 0, "not homed yet: no sliding length"),
    (
        "index-mark",
        0,
        "not homed until the rod passes the mark: no sliding length",
    ),
];

/// What a run (or several) scored.
#[derive(Debug, Clone, Default)]
pub struct Score {
    /// Pipeline outputs.
    pub readings: u64,
    /// Outputs flagged stable.
    pub stable: u64,
    /// Stable outputs judged (the truth unchanged for [`SETTLE_S`]).
    pub judged: u64,
    /// Judged outputs within 3 sigma of the truth.
    pub within_3: u64,
    /// Largest |z| of a judged output.
    pub worst_z: f64,
    /// Time to stable of each plateau that became stable (s).
    pub time_to_stable_s: Vec<f64>,
    /// Plateaus that never became stable.
    pub never_stable: u32,
    /// Which plateaus (0 from t = 0, then one per load change, knock or
    /// hand) never became stable, in any run.
    pub never_stable_at: BTreeSet<usize>,
    /// Plateaus of a steady load stable later than [`TIME_TO_STABLE_S`] or never.
    pub late: u32,
    /// Plateaus never stable that [`NEVER_STABLE_BY_DESIGN`] does not name.
    pub missing: u32,
    /// Broken rules, counted.
    pub violations: u64,
    /// The first few broken rules, described.
    pub examples: Vec<String>,
    /// Every status the pipeline emitted (zeroed and tared masked out).
    pub statuses: BTreeSet<u16>,
    /// Runs merged into this score.
    pub runs: u32,
    /// The judged readings' z (signed): its sum and sum of squares.
    pub z_sum: f64,
    /// See [`Score::z_sum`].
    pub z_sq: f64,
    /// Repeatability: over the plateaus of one load within a run (the
    /// last stable reading of each), the sum of squared deviations from
    /// their mean (N^2) and its degrees of freedom.
    pub repeat_ss_n2: f64,
    /// Degrees of freedom of [`Score::repeat_ss_n2`].
    pub repeat_dof: u32,
    /// The declared repeatability's variance of those readings, summed
    /// (N^2), and how many.
    pub repeat_declared_n2: f64,
    /// How many readings [`Score::repeat_declared_n2`] sums.
    pub repeat_readings: u32,
    /// Combined uncertainty: each run's mean z of its judged stable
    /// readings (the calibration error every reading of a run shares).
    pub run_mean_z: Vec<f64>,
    /// The calibration's part: each run's mean error over the rms of the
    /// calibration's declared sigma (`cal_sigma_n`), for the same
    /// readings.
    pub run_cal_z: Vec<f64>,
}

impl Score {
    /// Adds another run's score.
    pub fn merge(&mut self, o: &Score) {
        self.readings += o.readings;
        self.stable += o.stable;
        self.judged += o.judged;
        self.within_3 += o.within_3;
        self.worst_z = self.worst_z.max(o.worst_z);
        self.time_to_stable_s.extend(&o.time_to_stable_s);
        self.never_stable += o.never_stable;
        self.never_stable_at.extend(&o.never_stable_at);
        self.late += o.late;
        self.missing += o.missing;
        self.violations += o.violations;
        for e in &o.examples {
            if self.examples.len() < 8 {
                self.examples.push(e.clone());
            }
        }
        self.statuses.extend(&o.statuses);
        self.runs += o.runs;
        self.z_sum += o.z_sum;
        self.z_sq += o.z_sq;
        self.repeat_ss_n2 += o.repeat_ss_n2;
        self.repeat_dof += o.repeat_dof;
        self.repeat_declared_n2 += o.repeat_declared_n2;
        self.repeat_readings += o.repeat_readings;
        self.run_mean_z.extend(&o.run_mean_z);
        self.run_cal_z.extend(&o.run_cal_z);
    }

    /// The observed scatter of repeated weighings over the declared
    /// repeatability (1 for an honest one), if any load was repeated.
    pub fn repeat_ratio(&self) -> Option<f64> {
        (self.repeat_dof > 0 && self.repeat_readings > 0).then(|| {
            let observed = self.repeat_ss_n2 / f64::from(self.repeat_dof);
            let declared = self.repeat_declared_n2 / f64::from(self.repeat_readings);
            (observed / declared).sqrt()
        })
    }

    /// The standard deviation of the judged readings' z (1 for an honest
    /// sigma whose readings scatter as independent ones; below 1 where
    /// the sigma holds errors each run shares, which a run does not show).
    pub fn z_sd(&self) -> Option<f64> {
        (self.judged >= 2).then(|| {
            let n = self.judged as f64;
            let m = self.z_sum / n;
            (self.z_sq / n - m * m).max(0.0).sqrt()
        })
    }

    /// The standard deviation across runs of each run's mean z, if two
    /// runs or more judged a reading.
    pub fn run_mean_z_sd(&self) -> Option<f64> {
        sd(&self.run_mean_z)
    }

    /// The standard deviation across runs of each run's mean error in
    /// units of the calibration's declared sigma (1 for an honest one, a
    /// little more where the readings share a count's quantisation too).
    pub fn run_cal_z_sd(&self) -> Option<f64> {
        sd(&self.run_cal_z)
    }

    /// Judged stable readings within 3 sigma, as a fraction (1 when none
    /// was judged).
    pub fn within_3_fraction(&self) -> f64 {
        if self.judged == 0 {
            1.0
        } else {
            self.within_3 as f64 / self.judged as f64
        }
    }

    /// The `q`-quantile of the times to stable (s), if any.
    pub fn time_to_stable_quantile(&self, q: f64) -> Option<f64> {
        let mut v = self.time_to_stable_s.clone();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let i = ((v.len() - 1) as f64 * q).round() as usize;
        Some(v[i])
    }

    /// Whether every criterion holds.
    pub fn passes(&self) -> bool {
        self.violations == 0
            && self.late == 0
            && self.missing == 0
            && self.within_3_fraction() >= WITHIN_3_SIGMA
            && self
                .repeat_ratio()
                .is_none_or(|r| (REPEAT_RATIO.0..=REPEAT_RATIO.1).contains(&r))
    }

    fn violate(&mut self, what: String) {
        self.violations += 1;
        if self.examples.len() < 8 {
            self.examples.push(what);
        }
    }
}

/// A sensor fault of the timeline, and whether it has shown in the
/// sensor's output yet (a frozen encoder is harmless until its angle
/// moves; a glitching one until its first glitch).
#[derive(Debug, Clone, Copy, Default)]
struct Watch {
    active: bool,
    manifest: bool,
    invalid_at_start: u32,
}

/// A stretch of constant load from `from_s` to `to_s`.
#[derive(Debug, Clone, Copy)]
struct Plateau {
    from_s: f64,
    to_s: f64,
    first_stable_s: Option<f64>,
    /// The last stable reading on it: the weight (N), its declared
    /// repeatability (N), and the true load (N).
    last_stable: Option<(f64, f64, f64)>,
}

/// A run's trace (in the format of `elastica simulate`) and every
/// measurement the pipeline gave, in order.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// The trace: the instrument in its header, one row per update.
    pub trace: String,
    /// The live run's measurements, one per row.
    pub measurements: Vec<Measurement>,
}

/// Runs one scenario on one rod and seed and scores every reading.
pub fn run_case(name: &str, rod: &RodSet, seed: u64) -> Score {
    run_case_recorded(name, rod, seed, None)
}

/// The same, recording the trace and the measurements into `rec` if given.
pub fn run_case_recorded(
    name: &str,
    rod: &RodSet,
    seed: u64,
    rec: Option<&mut Recording>,
) -> Score {
    let sc = scenario(name).expect("a named scenario");
    let params = rod.apply(&sc.params);
    run_instrument(name, rod, &params, None, seed, rec)
}

/// Runs scenario `name` on the simulated instrument `params` (the rod's
/// counter), the pipeline configured as `cfg` (by default calibrated
/// exactly, `config_for`), and scores every reading.
pub fn run_instrument(
    name: &str,
    rod: &RodSet,
    params: &elastica_sim::SimParams,
    cfg: Option<elastica_firmware::pipeline::Config>,
    seed: u64,
    mut rec: Option<&mut Recording>,
) -> Score {
    let sc = scenario(name).expect("a named scenario");
    let params = *params;
    if let Some(r) = rec.as_deref_mut() {
        elastica_sim::trace::write_header(&mut r.trace, name, seed, sc.duration_s, &params)
            .expect("a String takes any text");
    }
    let mut rig = Rig::with_counter(params, sc.timeline, seed, rod.counter);
    if let Some(c) = cfg {
        rig.pipe = elastica_firmware::pipeline::Pipeline::new(c).expect("a valid configuration");
    }
    let (mut z_sum, mut z_n, mut err_sum, mut cal_var_sum) = (0.0, 0u32, 0.0, 0.0);
    let events: Vec<_> = sc.timeline.iter().copied().collect();
    // Plateaus start at t = 0 and at every change of load or knock.
    let mut starts = vec![0.0];
    starts.extend(events.iter().filter_map(|e| match e.kind {
        EventKind::SetWeight(_)
        | EventKind::SetCounterweight(_)
        | EventKind::Bump(_)
        | EventKind::MoveRod { .. }
        | EventKind::Recentre { .. } => Some(e.t_s),
        _ => None,
    }));
    starts.dedup();
    let mut plateaus: Vec<Plateau> = starts
        .iter()
        .enumerate()
        .map(|(i, &t)| Plateau {
            from_s: t,
            to_s: starts.get(i + 1).copied().unwrap_or(sc.duration_s),
            first_stable_s: None,
            last_stable: None,
        })
        .collect();
    let mut next_event = 0;
    let mut watch = [Watch::default(); 3];
    let mut score = Score {
        runs: 1,
        ..Score::default()
    };
    let (mut last_truth, mut truth_since) = (f64::NAN, 0.0);
    let mut rest_a: Option<f64> = None;
    let count_m = 1.0 / params.quad.counts_per_m;
    let tag = format!("{name}/{}/seed {seed}", rod.name);
    loop {
        let (s, m) = rig.tick();
        if s.t_s >= sc.duration_s {
            break;
        }
        if let Some(r) = rec.as_deref_mut() {
            elastica_sim::trace::write_row(&mut r.trace, &s).expect("a String takes any text");
            r.measurements.push(m);
        }
        while let Some(e) = events.get(next_event).filter(|e| e.t_s <= s.t_s + 1e-9) {
            if let EventKind::Fault(id, f) = e.kind {
                let w = &mut watch[sensor_index(id)];
                let active = f != Fault::Clear;
                if active && !w.active {
                    w.invalid_at_start = rig.invalid_transitions();
                }
                w.active = active;
                w.manifest &= active;
            }
            next_event += 1;
        }
        let angle_params = [&params.psi0, &params.psie];
        for (i, (r, truth)) in [(s.psi0, s.truth.psi0_rad), (s.psie, s.truth.psie_rad)]
            .into_iter()
            .enumerate()
        {
            let p = angle_params[i];
            if watch[i].active && r.fresh && angle_is_off(r, truth, p) {
                watch[i].manifest = true;
            }
        }
        if watch[2].active && rig.invalid_transitions() > watch[2].invalid_at_start {
            watch[2].manifest = true;
        }
        if s.truth.p2_n != last_truth {
            (last_truth, truth_since) = (s.truth.p2_n, s.t_s);
        }
        // The rod slides, as a sensor can see it: it has moved as many
        // counts as make motion (one is a dither) from where it last
        // rested.
        if s.truth.motion != Motion::Sliding {
            rest_a = Some(s.truth.a_m);
        }
        let motion_m = f64::from(elastica_firmware::pipeline::length::MOTION_COUNTS) * count_m;
        let slid = s.truth.motion == Motion::Sliding
            && rest_a.is_none_or(|a| (s.truth.a_m - a).abs() >= motion_m);
        let judged = s.t_s - truth_since >= SETTLE_S - 1e-9;
        judge(&mut score, &tag, (&s, &m), &watch, (judged, slid, count_m));
        if let (true, true, Some(p), Some(sd)) =
            (judged, m.status.has(Status::STABLE), m.p2_n, m.sigma_n)
        {
            z_sum += (p - s.truth.p2_n) / sd;
            z_n += 1;
            err_sum += p - s.truth.p2_n;
            let c = m.cal_sigma_n.unwrap_or(0.0);
            cal_var_sum += c * c;
        }
        if m.status.has(Status::STABLE) {
            if let Some(p) = plateaus
                .iter_mut()
                .find(|p| s.t_s >= p.from_s + SETTLE_S - 1e-9 && s.t_s < p.to_s)
            {
                p.first_stable_s.get_or_insert(s.t_s - p.from_s);
                let settled = s.t_s - truth_since >= SETTLE_S - 1e-9;
                if let (true, Some(w), Some(r)) = (settled, m.gross_n, m.repeat_sigma_n) {
                    p.last_stable = Some((w, r, s.truth.p2_n));
                }
            }
        }
    }
    repeatability(&mut score, &plateaus);
    if z_n > 0 {
        let n = f64::from(z_n);
        score.run_mean_z.push(z_sum / n);
        if cal_var_sum > 0.0 {
            score.run_cal_z.push(err_sum / n / (cal_var_sum / n).sqrt());
        }
    }
    let steady = STEADY.contains(&name);
    for (i, p) in plateaus.iter().enumerate() {
        match p.first_stable_s {
            Some(t) => {
                score.time_to_stable_s.push(t);
                if steady && t > TIME_TO_STABLE_S {
                    score.late += 1;
                }
            }
            None => {
                score.never_stable += 1;
                score.never_stable_at.insert(i);
                if !NEVER_STABLE_BY_DESIGN
                    .iter()
                    .any(|(n, at, _)| *n == name && *at == i)
                {
                    score.missing += 1;
                }
                if steady {
                    score.late += 1;
                }
            }
        }
    }
    score
}

/// The sample standard deviation of two values or more.
fn sd(v: &[f64]) -> Option<f64> {
    let n = v.len();
    (n >= 2).then(|| {
        let m = v.iter().sum::<f64>() / n as f64;
        let ss: f64 = v.iter().map(|z| (z - m) * (z - m)).sum();
        (ss / (n - 1) as f64).sqrt()
    })
}

/// Scores the repeatability over the plateaus of one true load, three or
/// more (the gross weight: a zero or tare between them does not move it).
fn repeatability(score: &mut Score, plateaus: &[Plateau]) {
    let read: Vec<(f64, f64, f64)> = plateaus.iter().filter_map(|p| p.last_stable).collect();
    let mut loads: Vec<f64> = read.iter().map(|r| r.2).collect();
    loads.sort_by(f64::total_cmp);
    loads.dedup();
    for load in loads {
        let same: Vec<&(f64, f64, f64)> = read.iter().filter(|r| r.2 == load).collect();
        if same.len() < 3 {
            continue;
        }
        let n = same.len() as f64;
        let mean = same.iter().map(|r| r.0).sum::<f64>() / n;
        score.repeat_ss_n2 += same
            .iter()
            .map(|r| (r.0 - mean) * (r.0 - mean))
            .sum::<f64>();
        score.repeat_dof += same.len() as u32 - 1;
        score.repeat_declared_n2 += same.iter().map(|r| r.1 * r.1).sum::<f64>();
        score.repeat_readings += same.len() as u32;
    }
}

fn sensor_index(id: SensorId) -> usize {
    match id {
        SensorId::Psi0 => 0,
        SensorId::Psie => 1,
        SensorId::Quad => 2,
    }
}

/// Whether a fresh angle reading is invalid or further from the true
/// angle than a healthy encoder goes (6 sigma of noise, 1.5 codes).
fn angle_is_off(r: AngleReading, truth_rad: f64, p: &elastica_sim::AngleParams) -> bool {
    if !r.valid {
        return true;
    }
    let q = core::f64::consts::TAU / (1u32 << p.bits) as f64;
    let d = code_angle(r.code, p.bits) - (truth_rad + p.offset_rad);
    let d = d - core::f64::consts::TAU * (d / core::f64::consts::TAU).round();
    d.abs() > (6.0 * p.noise_rad).max(1.5 * q)
}

/// Scores one reading: `(judged, slid, count_m)` say whether its truth
/// has settled, whether the rod slides visibly, and one count (m).
fn judge(
    score: &mut Score,
    tag: &str,
    (s, m): (&Sample, &Measurement),
    watch: &[Watch; 3],
    (judged, slid, count_m): (bool, bool, f64),
) {
    score.readings += 1;
    let st = m.status;
    score
        .statuses
        .insert(st.0 & !(Status::ZEROED | Status::TARED));
    let t = s.t_s;
    if !st.is_consistent() {
        score.violate(format!(
            "{tag} t {t:.3}: status {:#06x} breaks the rules of elastica_proto::status",
            st.0
        ));
    }
    if m.p2_n.is_some() == st.has(Status::NO_WEIGHT) {
        score.violate(format!(
            "{tag} t {t:.3}: the weight and no_weight disagree ({m:?})"
        ));
    }
    if st.has(Status::UNDER_RANGE) && st.has(Status::OVER_RANGE) {
        score.violate(format!("{tag} t {t:.3}: under and over range at once"));
    }
    if !st.has(Status::STABLE) {
        return;
    }
    score.stable += 1;
    let (Some(p2), Some(sigma)) = (m.p2_n, m.sigma_n) else {
        score.violate(format!(
            "{tag} t {t:.3}: stable without a weight and a sigma ({m:?})"
        ));
        return;
    };
    if slid {
        score.violate(format!("{tag} t {t:.3}: stable while the rod slides"));
    }
    if let Some(a) = m.a_eq_m {
        if (a - s.truth.a_m).abs() > 3.0 * count_m {
            score.violate(format!(
                "{tag} t {t:.3}: stable at a sliding length of {a:.6} m, truly {:.6} m",
                s.truth.a_m
            ));
        }
    } else {
        score.violate(format!("{tag} t {t:.3}: stable without a sliding length"));
    }
    if s.truth.motion == Motion::EndStop && !st.has(Status::END_STOP) {
        score.violate(format!(
            "{tag} t {t:.3}: stable at an end stop the pipeline does not know of"
        ));
    }
    for (i, (bit, name)) in [
        (Status::FAULT_PSI0, "psi0"),
        (Status::FAULT_PSIE, "psie"),
        (Status::FAULT_A_EQ, "a_eq"),
    ]
    .into_iter()
    .enumerate()
    {
        if watch[i].manifest && !st.has(bit) {
            score.violate(format!(
                "{tag} t {t:.3}: stable on a faulty {name} encoder the pipeline does not flag"
            ));
        }
        if i > 0 && st.has(bit) {
            score.violate(format!(
                "{tag} t {t:.3}: stable with a {name} fault (the weight needs that sensor)"
            ));
        }
    }
    if judged {
        score.judged += 1;
        let z = (p2 - s.truth.p2_n) / sigma;
        if z.is_finite() {
            score.z_sum += z;
            score.z_sq += z * z;
        }
        let z = if z.is_finite() {
            z.abs()
        } else {
            f64::INFINITY
        };
        score.worst_z = score.worst_z.max(z);
        if z <= 3.0 {
            score.within_3 += 1;
        }
        if z > MAX_Z {
            score.violate(format!(
                "{tag} t {t:.3}: stable {p2:.5} N +- {sigma:.2e} for a true {:.5} N ({z:.1} sigma)",
                s.truth.p2_n
            ));
        }
    }
}
