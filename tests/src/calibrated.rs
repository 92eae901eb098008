//! The whole chain a user runs: calibrate on the clamped rod (known
//! weights, core's calibration fit on plateaus summarised as `elastica
//! calibrate` does), then weigh with that calibration on the same rod.

use crate::rig::Rig;
use crate::rods::RodSet;
use elastica_core::calibrate::{CalFit, Free, Plateau, Start, fit};
use elastica_firmware::pipeline::Config;
use elastica_firmware::pipeline::config::LengthCal;
use elastica_firmware::pipeline::convert::length_of_mean;
use elastica_firmware::sim_source::config_for;
use elastica_sim::{EventKind, SimParams, scenario};

/// How far the nominal B a builder starts from is off the rod's (a
/// datasheet's modulus and a caliper's thickness).
pub const NOMINAL_B_FACTOR: f64 = 1.03;

/// The spread across calibrations of each run's mean error in units of
/// the calibration's declared sigma that an honest one gives (1, and a
/// little more where readings share a count's quantisation too).
pub const RUN_MEAN_Z_SD: (f64, f64) = (0.5, 1.5);

/// The rows `elastica calibrate` reads: the stream's raw readings (20 Hz).
const ROW_MS: u32 = 50;

/// A calibration on the `calibration` scenario's clamped rod with this
/// set's sensors: the plateau of each known load (its last second of
/// rows), fitted for B and the offsets from the nominal instrument (B
/// [`NOMINAL_B_FACTOR`] off, offsets 0). Returns the fit and the rod.
pub fn calibrate(rod: &RodSet, seed: u64) -> (CalFit, SimParams) {
    let sc = scenario("calibration").expect("the calibration scenario");
    let params = rod.apply(&sc.params);
    let mut rig = Rig::with_counter(params, sc.timeline, seed, rod.counter);
    let mut ends: Vec<f64> = sc
        .timeline
        .iter()
        .filter(|e| matches!(e.kind, EventKind::SetWeight(_)))
        .map(|e| e.t_s)
        .collect();
    ends.push(sc.duration_s);
    let q = |bits: u8| core::f64::consts::TAU / f64::from(1u32 << bits);
    let (q0, qe) = (q(params.psi0.bits), q(params.psie.bits));
    let nominal = config_for(&params);
    let len = LengthCal {
        counts_per_m: nominal.quad.counts_per_m,
        zero_count: nominal.quad.zero_count,
        a_at_zero_m: 0.0,
        direction: 1,
        noise_m: 0.0,
    };
    let mut plateaus = Vec::new();
    let mut rows = Vec::new();
    let mut load = f64::NAN;
    loop {
        let (s, _) = rig.tick();
        let end = ends[plateaus.len()];
        let ms = (s.t_s * 1e3).round() as u32;
        if s.t_s >= end - 1.0 && s.t_s < end && ms.is_multiple_of(ROW_MS) {
            load = s.truth.p2_n;
            rows.push((
                f64::from(s.psi0.code) * q0,
                f64::from(s.psie.code) * qe,
                length_of_mean(s.quad_counter as f64, &len),
            ));
        }
        if s.t_s >= end - 1e-9 {
            let p = Plateau::from_rows(load, rows.drain(..), qe).expect("finite rows");
            plateaus.push(p);
            if plateaus.len() == ends.len() {
                break;
            }
        }
    }
    let r = &params.rod;
    let start = Start {
        alpha_rad: r.alpha_rad,
        p1_n: r.p1_n,
        b_nm2: r.b_nm2 * NOMINAL_B_FACTOR,
        lbar_m: r.lbar_m,
        psi0_offset_rad: 0.0,
        psie_offset_rad: 0.0,
    };
    let free = Free {
        b: true,
        offsets: true,
        alpha: false,
    };
    (fit(&start, &plateaus, free).expect("a calibration"), params)
}

/// The instrument of scenario `name` on the calibrated rod (its B and
/// offsets), and the pipeline's configuration from the calibration: B,
/// the offsets and their sigmas, `b_rel_sigma` and the correlations, all
/// the fit's.
pub fn weighing(
    name: &str,
    rod: &RodSet,
    cal: &CalFit,
    calibrated: &SimParams,
) -> (SimParams, Config) {
    let sc = scenario(name).expect("a named scenario");
    let mut p = rod.apply(&sc.params);
    p.rod.b_nm2 = calibrated.rod.b_nm2;
    p.psi0.offset_rad = calibrated.psi0.offset_rad;
    p.psie.offset_rad = calibrated.psie.offset_rad;
    let mut c = config_for(&p);
    use elastica_core::calibrate::{B, PSI0_OFFSET, PSIE_OFFSET};
    c.b_nm2 = cal.theta[B];
    c.b_rel_sigma = cal.b_rel_sigma();
    c.psi0.offset_rad = cal.theta[PSI0_OFFSET];
    c.psie.offset_rad = cal.theta[PSIE_OFFSET];
    c.psi0.offset_sigma_rad = cal.sigma[PSI0_OFFSET];
    c.psie.offset_sigma_rad = cal.sigma[PSIE_OFFSET];
    c.cal_corr = [
        cal.corr[B][PSI0_OFFSET],
        cal.corr[B][PSIE_OFFSET],
        cal.corr[PSI0_OFFSET][PSIE_OFFSET],
    ];
    (p, c)
}

/// What the chain scored on one rod over many calibrations.
#[derive(Debug, Clone, Default)]
pub struct Chain {
    /// Every weighing's readings, scored as the suite scores them.
    pub score: crate::score::Score,
    /// The calibrations' `b_rel_sigma`, smallest and largest.
    pub b_rel_sigma: (f64, f64),
    /// The fitted B's error relative to the true B, over the
    /// calibrations: its standard deviation.
    pub b_error_sd: f64,
}

/// Calibrate, then weigh the weight sequence, on `rod` for each seed.
pub fn chain(rod: &RodSet, seeds: impl IntoIterator<Item = u64>) -> Chain {
    let mut c = Chain {
        b_rel_sigma: (f64::INFINITY, 0.0),
        ..Chain::default()
    };
    let mut errors = Vec::new();
    for seed in seeds {
        let (cal, calibrated) = calibrate(rod, seed);
        let b = cal.b_rel_sigma();
        c.b_rel_sigma = (c.b_rel_sigma.0.min(b), c.b_rel_sigma.1.max(b));
        errors.push(cal.theta[elastica_core::calibrate::B] / calibrated.rod.b_nm2 - 1.0);
        let (p, cfg) = weighing("weight-sequence", rod, &cal, &calibrated);
        c.score.merge(&crate::score::run_instrument(
            "weight-sequence",
            rod,
            &p,
            Some(cfg),
            seed,
            None,
        ));
    }
    let n = errors.len() as f64;
    let m = errors.iter().sum::<f64>() / n;
    c.b_error_sd =
        (errors.iter().map(|e| (e - m) * (e - m)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    c
}

/// Whether a set's encoders dither (0.3 code of noise or more): below,
/// every calibration on one simulated rod shares its undithered
/// quantisation, so runs cannot show the calibration's spread.
pub fn dithers(rod: &RodSet) -> bool {
    rod.angle_noise_rad >= 0.3 * core::f64::consts::TAU / f64::from(1u32 << rod.angle_bits)
}
