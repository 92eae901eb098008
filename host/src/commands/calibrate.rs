//! `elastica calibrate`: B and the encoder zero offsets by least squares
//! over stable plateaus of known weights, with the rod held still.
//!
//! Model (each arm's own equation, so sleeve friction or a clamp does not
//! matter): for plateau i with weight `P2_i = pan + w_i` at sliding length
//! `a_i`, the raw angles are `psi0_raw = psi0(a_i; B) + off0` and
//! `psie_raw = psie(a_i, P2_i; B) + offe` (core's `axial_state`). The left
//! tip fixes `off0` once B is known; how psie moves with P2 fixes B. The
//! sleeve inclination alpha turns both arms, almost as the offsets do, and
//! is told apart from them only by how the bending changes with it: fit it
//! only with several weights spread over the range, and read its standard
//! deviation.

use crate::cli::{CalibrateArgs, FitParam};
use crate::error::{CliError, EXIT_OTHER};
use crate::link::Link;
use crate::link::TIMEOUT;
use crate::output::Report;
use crate::units::Load;
use elastica_firmware::pipeline::config::LengthCal;
use elastica_firmware::pipeline::convert::length_of_mean;
use elastica_proto::{Message, config_key, status};
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// One plateau: the whole load (N), mean raw angles (rad), their sigma of
/// the mean, and a (m): core's.
pub use elastica_core::calibrate::Plateau;

/// The loads of a calibration: as given, and in newtons at the gravity.
pub struct Loads {
    /// The loads added, as given.
    pub added: Vec<Load>,
    /// The empty pan, as given.
    pub pan: Load,
    /// The local gravity masses are weighed at (m/s^2).
    pub g_mps2: f64,
    /// How the instrument shows weights (its display unit and interval).
    pub shown: crate::units::Shown,
}

impl Loads {
    /// Load `i` added (N).
    pub fn added_n(&self, i: usize) -> f64 {
        self.added[i].newtons(self.g_mps2)
    }
    /// The empty pan (N).
    pub fn pan_n(&self) -> f64 {
        self.pan.newtons(self.g_mps2)
    }
    /// Every load added (N).
    pub fn all_n(&self) -> Vec<f64> {
        (0..self.added.len()).map(|i| self.added_n(i)).collect()
    }
    /// Whether any load is a mass (the calibration then depends on g).
    pub fn uses_mass(&self) -> bool {
        self.pan.is_mass() || self.added.iter().any(Load::is_mass)
    }
}

fn fail(m: impl Into<String>) -> CliError {
    CliError {
        kind: "calibration",
        message: m.into(),
        code: EXIT_OTHER,
    }
}

/// The device's encoders, from its configuration keys.
struct Encoders {
    /// One code of the left-tip encoder (rad).
    q0: f64,
    /// One code of the right-tip encoder (rad).
    qe: f64,
    counts_per_m: f64,
    /// The count at a = 0.
    zero_count: i32,
}

/// Reads the encoders' resolution and the length reference from the
/// device (keys psi0_bits, psie_bits, quad_counts_per_m, quad_zero_count).
/// A device that homes counts from power-up, so its raw counts do not say
/// where the clamped rod is: refused, with what to do.
fn encoders(link: &mut Link) -> Result<Encoders, CliError> {
    use elastica_proto::config_key as key;
    let mut get = |k: u8, name: &str| -> Result<f64, CliError> {
        match link.request(Message::GetConfig { key: k }, TIMEOUT)? {
            Message::ConfigValue { value, .. } => Ok(value),
            m => Err(fail(format!(
                "the device does not give {name} ({m:?}): firmware 0.3 or later is needed"
            ))),
        }
    };
    let code = |bits: f64| elastica_firmware::pipeline::config::code_rad(bits as u8);
    let q0 = code(get(key::PSI0_BITS, "psi0_bits")?);
    let qe = code(get(key::PSIE_BITS, "psie_bits")?);
    let counts_per_m = get(key::QUAD_COUNTS_PER_M, "quad_counts_per_m")?;
    let zero_count = get(key::QUAD_ZERO_COUNT, "quad_zero_count")? as i32;
    if get(key::HOMING, "homing")? != 0.0 {
        return Err(CliError::invalid(
            "the instrument homes (homing 1 or 2), so its raw counts start at power-up: for the calibration clamp the rod at a known length, set quad_zero_count to the count at a = 0 and homing 0 (elastica config set), calibrate, then set homing back",
        ));
    }
    Ok(Encoders {
        q0,
        qe,
        counts_per_m,
        zero_count,
    })
}

/// Collects `n` stable plateaus (at least `min_s` of stable readings each)
/// from the raw stream.
fn plateaus(
    link: &mut Link,
    a: &CalibrateArgs,
    loads: &Loads,
    enc: &Encoders,
) -> Result<Vec<Plateau>, CliError> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64, f64, f64)> = Vec::new(); // (t, code0, codee, count)
    let mut t0 = Instant::now();
    let mut last_note = Instant::now();
    let mut asked = false;
    let mut taken = false;
    let tty = std::io::stderr().is_terminal();
    let n = loads.added.len();
    eprintln!(
        "{n} plateaus of {HOLD_S} s of steady readings each; at most {} s for each (--timeout-s)",
        a.timeout_s
    );
    while out.len() < n {
        if !a.auto && !asked {
            eprintln!(
                "place {} on the pan (with the pan {:.6} N) and leave it; waiting for a stable reading ...",
                loads.added[out.len()],
                loads.pan_n() + loads.added_n(out.len())
            );
            asked = true;
        }
        let waited = t0.elapsed().as_secs_f64();
        if waited > a.timeout_s {
            return Err(fail(format!(
                "no plateau {} of {n} within {} s (--timeout-s): is the load still, the rod clamped, the sensors healthy (elastica status)?",
                out.len() + 1,
                a.timeout_s
            )));
        }
        // Off a terminal, a line every 10 s says where it is.
        if !tty && last_note.elapsed() >= Duration::from_secs(10) {
            last_note = Instant::now();
            eprintln!(
                "plateau {} of {n}: waiting for a stable reading ({waited:.0} s of at most {} s)",
                out.len() + 1,
                a.timeout_s
            );
        }
        let f = link.next_frame(Duration::from_secs(2))?;
        let Message::MeasurementRaw(m, raw) = f.msg else {
            continue;
        };
        let t = m.t_ms as f64 / 1000.0;
        let row = (
            t,
            raw.psi0_code as f64,
            raw.psie_code as f64,
            raw.quad_count as f64,
        );
        // Steady raw codes, not the device's stable flag: an uncalibrated
        // device finds its own readings inconsistent and is never stable.
        let stable = m.status & UNSTEADY == 0 && steady(&run, row);
        if tty && !taken {
            let held = if stable {
                run.first().map_or(0.0, |r: &(f64, f64, f64, f64)| t - r.0)
            } else {
                0.0
            };
            progress(&loads.shown, m.p2_n, stable, held / HOLD_S);
        }
        if !stable {
            // The breaking reading starts the next run.
            run.clear();
            if m.status & UNSTEADY == 0 {
                run.push(row);
            }
            taken = false;
            continue;
        }
        run.push(row);
        // A plateau is taken once it has been stable for 2 s; the rest of
        // the run is ignored until the reading moves again.
        if !taken && run[run.len() - 1].0 - run[0].0 >= HOLD_S {
            if tty {
                eprintln!();
            }
            let p2_n = loads.pan_n() + loads.added_n(out.len());
            out.push(summarise(&run, enc, p2_n)?);
            eprintln!(
                "plateau {} of {n}: {} added, taken after {:.1} s",
                out.len(),
                loads.added[out.len() - 1],
                t0.elapsed().as_secs_f64()
            );
            asked = false;
            taken = true;
            t0 = Instant::now();
        }
    }
    Ok(out)
}

/// Seconds of stable readings that make a plateau.
const HOLD_S: f64 = 2.0;

/// Status bits under which the raw codes do not make a plateau: a sensor
/// fault, the rod sliding or unreferenced, out of range.
const UNSTEADY: u16 = status::FAULT_PSI0
    | status::FAULT_PSIE
    | status::FAULT_A_EQ
    | status::UNREFERENCED
    | status::SLIDING
    | status::UNDER_RANGE
    | status::OVER_RANGE;

/// A reading moves the run on (codes within this many of the run's mean,
/// the count unchanged) or breaks it.
const STEADY_CODES: f64 = 8.0;

/// Whether `row` continues the run of steady raw readings.
fn steady(run: &[(f64, f64, f64, f64)], row: (f64, f64, f64, f64)) -> bool {
    if run.is_empty() {
        return true;
    }
    let n = run.len() as f64;
    let (m0, me) = (
        run.iter().map(|r| r.1).sum::<f64>() / n,
        run.iter().map(|r| r.2).sum::<f64>() / n,
    );
    run[0].3 == row.3 && (row.1 - m0).abs() <= STEADY_CODES && (row.2 - me).abs() <= STEADY_CODES
}

/// One line, redrawn in place: the reading (rounded to d, as the
/// instrument shows it) and how far the plateau is.
fn progress(shown: &crate::units::Shown, p2_n: f32, stable: bool, done: f64) {
    let filled = (done.clamp(0.0, 1.0) * 20.0).round() as usize;
    eprint!(
        "\r  {:>12}  {}  [{}{}]",
        shown.with_unit(p2_n as f64),
        if stable { "stable " } else { "moving " },
        "#".repeat(filled),
        ".".repeat(20 - filled)
    );
    std::io::stderr().flush().ok();
}

/// The plateau of the last second of a run of rows `(t, code0, codee,
/// count)`: core's summary of the raw angles, the length by the firmware's
/// conversion with the reference at a = 0.
fn summarise(run: &[(f64, f64, f64, f64)], enc: &Encoders, p2_n: f64) -> Result<Plateau, CliError> {
    let end = run[run.len() - 1].0;
    let cal = LengthCal {
        counts_per_m: enc.counts_per_m,
        zero_count: enc.zero_count,
        a_at_zero_m: 0.0,
        direction: 1,
        noise_m: 0.0,
    };
    let rows = run
        .iter()
        .filter(|r| r.0 >= end - 1.0)
        .map(|r| (r.1 * enc.q0, r.2 * enc.qe, length_of_mean(r.3, &cal)));
    Plateau::from_rows(p2_n, rows, enc.qe)
        .ok_or_else(|| fail("a plateau's readings are not finite"))
}

/// Runs the calibration.
pub fn run(a: &CalibrateArgs) -> Result<Report, CliError> {
    let fit_b = a.fit.contains(&FitParam::B);
    let fit_off = a.fit.contains(&FitParam::Offsets);
    let fit_alpha = a.fit.contains(&FitParam::Alpha);
    if fit_alpha && a.weights.len() < 4 {
        return Err(CliError::invalid(
            "fitting alpha needs at least four weights spread over the range",
        ));
    }
    if a.weights.len() < 3 {
        return Err(CliError::invalid("give at least three weights"));
    }
    if !(a.timeout_s.is_finite() && a.timeout_s > 0.0) {
        return Err(CliError::invalid(
            "--timeout-s must be a positive number of seconds",
        ));
    }
    let bare = Some(elastica_proto::unit::Unit::Newton);
    let added = a
        .weights
        .iter()
        .map(|w| Load::parse(w, bare))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::invalid(format!("--weights: {e}")))?;
    let pan = Load::parse(&a.pan, bare).map_err(|e| CliError::invalid(format!("--pan: {e}")))?;
    let mut link = Link::for_args(&a.port)?;
    let shown = crate::units::device_shown(&mut link, None)?;
    let loads = Loads {
        added,
        pan,
        g_mps2: shown.g_mps2,
        shown,
    };
    let (pan_n, w_n) = (loads.pan_n(), loads.all_n());
    let before = super::config::read_config(&mut link)?;
    let cal = match link.request(Message::ReadCalibration, TIMEOUT)? {
        Message::CalibrationReply(c) => c,
        m => return Err(fail(format!("unexpected reply {m:?}"))),
    };
    link.request(
        Message::StreamStart {
            rate_hz: 20,
            raw: true,
            guidance: false,
        },
        TIMEOUT,
    )?;
    let enc = encoders(&mut link)?;
    let p = plateaus(&mut link, a, &loads, &enc)?;
    let _ = link.request(Message::StreamStop, TIMEOUT);

    // Gauss-Newton over the chosen parameters (core's calibration fit);
    // the others stay at the device's values.
    use elastica_core::calibrate::{Free, Start};
    let start = Start {
        alpha_rad: cal.alpha_rad,
        p1_n: cal.p1_n,
        b_nm2: cal.b_nm2,
        lbar_m: cal.lbar_m,
        psi0_offset_rad: f64::from(cal.psi0_offset_rad),
        psie_offset_rad: f64::from(cal.psie_offset_rad),
    };
    let free = Free {
        b: fit_b,
        offsets: fit_off,
        alpha: fit_alpha,
    };
    let fitted = elastica_core::calibrate::fit(&start, &p, free).map_err(|e| match e {
        elastica_core::Error::Indeterminate => {
            fail("the plateaus do not determine the parameters (are the weights different?)")
        }
        _ => fail(
            "the fit does not converge for these weights; check the weights, their order and the pan weight",
        ),
    })?;
    let (th, chi2, dof) = (fitted.theta, fitted.chi2, fitted.dof);
    let r = fitted.residuals();
    let sig: Vec<f64> = p
        .iter()
        .flat_map(|pl| [pl.sigma_rad, pl.sigma_rad])
        .collect();
    let rms = (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt();
    let expected = (sig.iter().map(|s| s * s).sum::<f64>() / sig.len() as f64).sqrt();
    eprintln!(
        "{:>12}  {:>10}  {:>14}  {:>14}",
        "added", "P2 (N)", "psi0 resid", "psie resid"
    );
    for (i, w) in loads.added.iter().enumerate() {
        eprintln!(
            "{:>12}  {:>10.4}  {:>12.2e} rad  {:>12.2e} rad",
            w.to_string(),
            pan_n + w_n[i],
            r[2 * i],
            r[2 * i + 1]
        );
    }
    if rms > 5.0 * expected + 2e-4 {
        return Err(fail(format!(
            "residuals implausible: rms {rms:.2e} rad against an expected {expected:.2e} rad; check the weights, their order and the pan weight"
        )));
    }
    let sd = |k: usize| fitted.sigma[k];
    // B, the offsets (in full precision) and what was fitted of alpha, with
    // the offsets' uncertainties: one change, validated by the device
    // whole and stored at once, or refused with nothing applied.
    use elastica_proto::config_key as key;
    // B's uncertainty is the fit's: every weighing shares this
    // calibration's error of B (METROLOGY.md).
    let mut values = vec![(key::B_NM2, th[0])];
    if fit_b {
        values.push((key::B_REL_SIGMA, fitted.b_rel_sigma()));
    }
    if fit_off {
        values.extend([
            (key::PSI0_OFFSET_RAD, th[1]),
            (key::PSIE_OFFSET_RAD, th[2]),
            (key::PSI0_OFFSET_SIGMA_RAD, sd(1)),
            (key::PSIE_OFFSET_SIGMA_RAD, sd(2)),
        ]);
    }
    if fit_alpha {
        values.push((key::ALPHA_RAD, th[3]));
    }
    // The correlations of the errors of what was fitted (0 for what was
    // not): with them each weight carries the calibration's covariance.
    {
        use elastica_core::calibrate::{B, PSI0_OFFSET, PSIE_OFFSET};
        let c = &fitted.corr;
        values.extend([
            (key::B_PSI0_OFFSET_CORR, c[B][PSI0_OFFSET]),
            (key::B_PSIE_OFFSET_CORR, c[B][PSIE_OFFSET]),
            (key::OFFSETS_CORR, c[PSI0_OFFSET][PSIE_OFFSET]),
        ]);
    }
    // The gravity the masses were weighed at (0: forces only).
    values.push((
        key::CALIBRATION_GRAVITY_MPS2,
        if loads.uses_mass() { loads.g_mps2 } else { 0.0 },
    ));
    super::config::with_values(&before, &values).map_err(|e| {
        fail(format!(
            "the calibration is out of the instrument's domain: {}",
            e.message
        ))
    })?;
    // A new B and offsets change the weighing: the device clears its
    // zero and tare with them.
    let had_zero_tare = super::config::zero_or_tare_in_force(&mut link);
    super::config::commit(&mut link, &values)
        .map_err(|e| fail(format!("the device refused the calibration: {}", e.message)))?;
    eprintln!(
        "stored on the instrument (in force now; {} keeps a copy):",
        a.out.display()
    );
    for (k, v) in &values {
        let key = config_key::by_id(*k).map_or("?", |k| k.name);
        let old = before.get_key(*k);
        eprintln!(
            "  {key:<24} {} -> {v:e}",
            old.map_or("none".to_string(), |o| format!("{o:e}"))
        );
    }
    if had_zero_tare {
        eprintln!("{}", super::config::cleared_note("the calibration"));
    }
    // alpha is nearly degenerate with the offsets: say so when the data
    // leave it loose (0.2 deg is what a good inclinometer gives).
    if fit_alpha && sd(3) > 0.2f64.to_radians() {
        eprintln!(
            "note: alpha is poorly determined ({:.2} +- {:.2} deg, correlated with the offsets); measure it with an inclinometer and fit b,offsets, or add weights spread over the range",
            th[3].to_degrees(),
            sd(3).to_degrees()
        );
    }
    // The values through the toml serializer; their uncertainties in the
    // comment above them.
    let mut table = toml::Table::new();
    let mut header = format!(
        "# elastica calibration ({} plateaus, chi2 {chi2:.2} for {dof} dof); already stored on the instrument that was calibrated; `elastica config push` stores it on another (or again)\n",
        p.len()
    );
    for (i, (name, unit)) in [
        ("b_nm2", "N m^2"),
        ("psi0_offset_rad", "rad"),
        ("psie_offset_rad", "rad"),
        ("alpha_rad", "rad"),
    ]
    .iter()
    .enumerate()
    {
        header.push_str(&format!("# {name}: +- {:.2e} {unit}\n", sd(i)));
        table.insert((*name).into(), toml::Value::Float(th[i]));
    }
    if fit_off {
        table.insert("psi0_offset_sigma_rad".into(), toml::Value::Float(sd(1)));
        table.insert("psie_offset_sigma_rad".into(), toml::Value::Float(sd(2)));
    }
    let body = toml::to_string(&table)
        .map_err(|e| CliError::invalid(format!("cannot write TOML: {e}")))?;
    let toml = format!("{header}\n{body}");
    std::fs::write(&a.out, toml)
        .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", a.out.display())))?;
    let sigmas = [sd(0), sd(1), sd(2), sd(3)];
    let filed = super::calibration_report::file(&super::calibration_report::Record {
        instrument: super::calibration_report::identify(&mut link),
        loads: &loads,
        plateaus: &p,
        residuals_rad: r,
        before: &before,
        after: &values,
        theta: th,
        sigma: sigmas,
        chi2,
        dof,
        toml: &a.out,
    })?;
    eprintln!(
        "calibration report {} (history appended to {})",
        filed.report.display(),
        filed.history.display()
    );
    let mut rep = Report::default();
    rep.num("b_nm2", th[0], "N m^2")
        .num("b_sigma_nm2", sd(0), "N m^2");
    rep.num("psi0_offset_rad", th[1], "rad")
        .num("psi0_offset_sigma_rad", sd(1), "rad");
    rep.num("psie_offset_rad", th[2], "rad")
        .num("psie_offset_sigma_rad", sd(2), "rad");
    rep.num("alpha_rad", th[3], "rad")
        .num("alpha_sigma_rad", sd(3), "rad");
    rep.num("chi2", chi2, "")
        .num("residual_rms_rad", rms, "rad")
        .text("out", &a.out.display().to_string())
        .text("report", &filed.report.display().to_string())
        .text("history", &filed.history.display().to_string())
        .num("gravity_mps2", loads.g_mps2, "m/s^2");
    Ok(rep)
}
