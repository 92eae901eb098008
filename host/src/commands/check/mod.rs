//! `elastica check`: a routine test of the instrument, as a lab runs and
//! files it (USP <41> by default): repeatability from n weighings of one
//! test weight, the accuracy at each test weight against its conventional
//! mass, eccentricity (not applicable here, and why), and the minimum
//! weight. The person places and removes the weights when asked (a
//! scenario does it on the virtual instrument); the report (Markdown with
//! an SVG plot) and the raw readings (CSV) are written side by side.

pub mod report;
pub mod routine;

use crate::cli::CheckArgs;
use crate::error::{CliError, EXIT_OTHER, EXIT_RANGE};
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use crate::units::{Load, Shown, device_shown};
use elastica_proto::{Message, error_code, status};
use routine::{Action, Purpose, Routine, Step};
use std::io::IsTerminal;

/// A test weight: its conventional mass, and what its certificate says.
#[derive(Debug, Clone, PartialEq)]
pub struct TestWeight {
    /// The conventional mass (or a force, for a test in newtons).
    pub load: Load,
    /// Its OIML class (E2, F1, F2, M1, ...), if given.
    pub class: Option<String>,
    /// Its certificate's id, if given.
    pub certificate: Option<String>,
}

impl TestWeight {
    /// Parses `MASS[:CLASS[:CERTIFICATE]]`, e.g. `200g:F1:DKD-K-12345`.
    pub fn parse(text: &str) -> Result<TestWeight, String> {
        let mut parts = text.split(':');
        let load = Load::parse(parts.next().unwrap_or(""), None)?;
        if load.value <= 0.0 {
            return Err(format!("{text:?}: a test weight is more than 0"));
        }
        let mut next = || {
            parts
                .next()
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
        };
        let (class, certificate) = (next(), next());
        Ok(TestWeight {
            load,
            class,
            certificate,
        })
    }
}

/// The tolerance of an accuracy test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// A fraction of the test weight (USP <41>: 0.10 % is 0.001).
    Relative(f64),
    /// A fixed load.
    Absolute(Load),
}

impl Tolerance {
    /// Parses `0.1%` or a load (`0.5g`, `2mg`, `0.01N`).
    pub fn parse(text: &str) -> Result<Tolerance, String> {
        let t = text.trim();
        if let Some(p) = t.strip_suffix('%') {
            let v: f64 = p
                .trim()
                .parse()
                .map_err(|_| format!("{text:?} is not a percentage"))?;
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{text:?}: a tolerance is more than 0"));
            }
            return Ok(Tolerance::Relative(v / 100.0));
        }
        let l = Load::parse(t, None)?;
        if l.value <= 0.0 {
            return Err(format!("{text:?}: a tolerance is more than 0"));
        }
        Ok(Tolerance::Absolute(l))
    }

    /// The tolerance (N) for a test weight of `w_n` (N) at gravity `g`.
    pub fn newtons(&self, w_n: f64, g_mps2: f64) -> f64 {
        match self {
            Tolerance::Relative(f) => f * w_n,
            Tolerance::Absolute(l) => l.newtons(g_mps2),
        }
    }
}

/// One reading of the stream as logged: device time (s), net weight and
/// sigma (N, none without a weight), stable, status word.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Logged {
    /// Device time (s).
    pub t_s: f64,
    /// Net weight (N).
    pub net_n: Option<f64>,
    /// Its sigma (N).
    pub sigma_n: Option<f64>,
    /// Stable.
    pub stable: bool,
    /// Status word.
    pub status: u16,
}

/// The USP <41> repeatability limit: 2 s / m at most 0.10 %.
pub const USP_REPEATABILITY: f64 = 0.001;

/// What the routine found, in the display unit.
#[derive(Debug, Clone)]
pub struct Findings {
    /// The repeatability readings (unit).
    pub repeat: Vec<f64>,
    /// Their standard deviation s (unit).
    pub s: f64,
    /// s as USP takes it: at least 0.41 d (unit).
    pub s_used: f64,
    /// The minimum weight, 2000 s_used (unit).
    pub min_weight: f64,
    /// Whether repeatability passes: 2 s_used / m <= 0.10 % for the
    /// smallest net weight m the user gave, else for m at most Max.
    pub repeat_pass: bool,
    /// Per accuracy weight: reading, error, tolerance (unit), pass.
    pub accuracy: Vec<(f64, f64, f64, bool)>,
    /// The largest emptied-pan reading's magnitude (unit).
    pub worst_zero_return: f64,
    /// The repeatability the instrument declared for the repeatability
    /// readings, their root mean square (unit): what s is expected to be.
    pub declared_repeat: Option<f64>,
}

impl Findings {
    /// Whether every test passed.
    pub fn pass(&self) -> bool {
        self.repeat_pass && self.accuracy.iter().all(|a| a.3)
    }
}

/// The findings of a finished routine, in `shown`'s unit.
pub fn findings(r: &Routine, a: &Plan, shown: &Shown, capacity_n: f64) -> Findings {
    let u = |n: f64| shown.value(n);
    let repeat: Vec<f64> = r.repeat_readings().into_iter().map(u).collect();
    let s = routine::std_dev(&repeat);
    let d = shown.interval();
    let min_weight = routine::usp_minimum_weight(s, d);
    let s_used = min_weight / 2000.0;
    let smallest = a.smallest_net_n.map_or(u(capacity_n), u);
    let repeat_pass = s.is_finite() && 2.0 * s_used / smallest <= USP_REPEATABILITY;
    let accuracy = a
        .accuracy
        .iter()
        .enumerate()
        .map(|(w, tw)| {
            let m_n = tw.load.newtons(shown.g_mps2);
            let tol = u(a.tolerance.newtons(m_n, shown.g_mps2));
            match r.accuracy_reading(w) {
                Some(t) => {
                    let err = u(t.net_n) - u(m_n);
                    (u(t.net_n), err, tol, err.abs() <= tol)
                }
                None => (f64::NAN, f64::NAN, tol, false),
            }
        })
        .collect();
    let worst_zero_return = r
        .zero_returns()
        .iter()
        .map(|z| u(*z).abs())
        .fold(0.0, f64::max);
    Findings {
        repeat,
        s,
        s_used,
        min_weight,
        repeat_pass,
        accuracy,
        worst_zero_return,
        declared_repeat: None,
    }
}

/// The routine asked for, parsed.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The repeatability weight.
    pub repeat: TestWeight,
    /// How often it is placed.
    pub n: usize,
    /// The accuracy weights.
    pub accuracy: Vec<TestWeight>,
    /// The accuracy tolerance.
    pub tolerance: Tolerance,
    /// The smallest net weight the lab will weigh (N), if given.
    pub smallest_net_n: Option<f64>,
}

/// The plan of the arguments, masses converted at `g_mps2`.
fn plan(a: &CheckArgs, g_mps2: f64) -> Result<Plan, CliError> {
    let bad = |what: &str, e: String| CliError::invalid(format!("{what}: {e}"));
    let repeat = TestWeight::parse(&a.repeat).map_err(|e| bad("--repeat", e))?;
    let accuracy = a
        .weights
        .iter()
        .map(|w| TestWeight::parse(w))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| bad("--weights", e))?;
    if a.n < 2 {
        return Err(CliError::invalid(
            "-n: repeatability needs at least 2 weighings (USP <41>: 10)",
        ));
    }
    let tolerance = Tolerance::parse(&a.tolerance).map_err(|e| bad("--tolerance", e))?;
    let smallest_net_n = match &a.smallest_net {
        Some(s) => Some(
            Load::parse(s, None)
                .map_err(|e| bad("--smallest-net", e))?
                .newtons(g_mps2),
        ),
        None => None,
    };
    Ok(Plan {
        repeat,
        n: a.n,
        accuracy,
        tolerance,
        smallest_net_n,
    })
}

/// What to ask the person at `step`.
fn prompt(step: Step, p: &Plan) -> String {
    match step {
        Step::Zero => "empty the pan and leave it: zeroing at the first stable reading".into(),
        Step::Place {
            purpose: Purpose::Repeat(i),
            ..
        } => format!(
            "repeatability {} of {}: place {} on the pan",
            i + 1,
            p.n,
            p.repeat.load
        ),
        Step::Place {
            purpose: Purpose::Accuracy(w),
            ..
        } => format!(
            "accuracy {} of {}: place {} on the pan",
            w + 1,
            p.accuracy.len(),
            p.accuracy[w].load
        ),
        Step::Remove { .. } => "remove the weight".into(),
    }
}

/// `elastica check`.
pub fn run(a: &CheckArgs) -> Result<Report, CliError> {
    if !(a.timeout_s.is_finite() && a.timeout_s > 0.0) {
        return Err(CliError::invalid(
            "--timeout-s must be a positive number of seconds",
        ));
    }
    let mut link = Link::for_args(&a.port)?;
    let instrument = super::calibration_report::identify(&mut link);
    let config = super::config::read_config(&mut link)?;
    let shown = device_shown(&mut link, a.unit)?;
    let p = plan(a, shown.g_mps2)?;
    let g = shown.g_mps2;
    let d_n = shown.unit.to_newtons(shown.interval(), g);
    let capacity_n = config.capacity_n;
    for (k, tw) in p.accuracy.iter().chain([&p.repeat]).enumerate() {
        let w = tw.load.newtons(g);
        if w > capacity_n {
            return Err(CliError {
                kind: "over_range",
                message: format!(
                    "the test weight {} is above the capacity Max {}",
                    tw.load,
                    shown.with_unit(capacity_n)
                ),
                code: EXIT_RANGE,
            });
        }
        if k < p.accuracy.len() && w < 0.05 * capacity_n {
            eprintln!(
                "note: {} is below 5 % of Max ({}): USP <41> tests accuracy with weights from 5 % to 100 % of Max",
                tw.load,
                shown.with_unit(0.05 * capacity_n)
            );
        }
    }
    let accuracy_n: Vec<f64> = p.accuracy.iter().map(|w| w.load.newtons(g)).collect();
    let mut r = Routine::new(p.repeat.load.newtons(g), p.n, &accuracy_n, d_n);
    match link.request(
        Message::StreamStart {
            rate_hz: 20,
            raw: false,
            guidance: false,
        },
        TIMEOUT,
    )? {
        Message::Ack { .. } => {}
        m => return Err(reply_error("stream start", m)),
    }
    eprintln!(
        "routine test of device {} (firmware {}): {} steps; each waits at most {} s of the instrument's time (--timeout-s)",
        instrument.device_id,
        instrument.firmware,
        r.progress().1,
        a.timeout_s
    );
    let tty = std::io::stderr().is_terminal();
    let mut log: Vec<Logged> = Vec::new();
    // The declared repeatability (N) of each repeatability reading taken.
    let mut declared: Vec<f64> = Vec::new();
    let mut asked: Option<(usize, f64)> = None;
    while let Some(step) = r.step() {
        let f = link.next_frame(TIMEOUT)?;
        let Message::Measurement(m) = f.msg else {
            continue;
        };
        let t_s = m.t_ms as f64 / 1000.0;
        let weighed = crate::reading::weighed(&m);
        let weight = weighed.map(|w| (w.net_n, w.sigma_n));
        let stable = m.status & status::STABLE != 0;
        log.push(Logged {
            t_s,
            net_n: weight.map(|w| w.0),
            sigma_n: weight.map(|w| w.1),
            stable,
            status: m.status,
        });
        let at = r.progress().0;
        match asked {
            Some((k, since)) if k == at => {
                if t_s - since > a.timeout_s {
                    let _ = link.request(Message::StreamStop, TIMEOUT);
                    return Err(CliError {
                        kind: "check",
                        message: format!(
                            "step {} of {} ({}) not done within {} s (--timeout-s); the instrument says: {}: {}",
                            at + 1,
                            r.progress().1,
                            prompt(step, &p),
                            a.timeout_s,
                            crate::status_words::status_text(m.status),
                            status::action(m.status)
                        ),
                        code: EXIT_OTHER,
                    });
                }
            }
            _ => {
                eprintln!("[{}/{}] {}", at + 1, r.progress().1, prompt(step, &p));
                asked = Some((at, t_s));
            }
        }
        if tty {
            let w = weight.map_or("no weight".to_string(), |w| shown.with_unit(w.0));
            eprint!(
                "\r  {w:>14}  {}   ",
                if stable { "stable" } else { "      " }
            );
        }
        match r.on_reading(t_s, weight, stable) {
            Some(Action::Zero) => match link.request(Message::Zero, TIMEOUT)? {
                Message::Ack { .. } => {
                    r.zeroed();
                    if tty {
                        eprintln!();
                    }
                    eprintln!("  zeroed");
                }
                Message::Error {
                    code: error_code::BUSY,
                    ..
                } => {}
                m => {
                    let _ = link.request(Message::StreamStop, TIMEOUT);
                    return Err(reply_error("zero", m));
                }
            },
            Some(Action::Took(t)) => {
                if tty {
                    eprintln!();
                }
                if let (
                    routine::Step::Place {
                        purpose: routine::Purpose::Repeat(_),
                        ..
                    },
                    Some(w),
                ) = (t.step, weighed)
                {
                    declared.push(w.repeat_sigma_n);
                }
                eprintln!("  read {} at {:.1} s", shown.with_unit(t.net_n), t.t_s);
            }
            None => {}
        }
    }
    let _ = link.request(Message::StreamStop, TIMEOUT);
    let mut f = findings(&r, &p, &shown, capacity_n);
    f.declared_repeat = (!declared.is_empty()).then(|| {
        shown.value((declared.iter().map(|d| d * d).sum::<f64>() / declared.len() as f64).sqrt())
    });
    let files = report::write(&report::Inputs {
        dir: &a.out_dir,
        instrument: &instrument,
        config: &config,
        shown: &shown,
        plan: &p,
        routine: &r,
        findings: &f,
        log: &log,
    })?;
    let mut rep = Report::default();
    let sym = shown.symbol();
    let stat = |rep: &mut Report, key: &str, v: f64| {
        let text = report::shown_value(&shown, v);
        let text = text.trim_end_matches(sym).trim_end().to_string();
        rep.stat(&shown.key(key), v, text, sym);
    };
    rep.text("result", if f.pass() { "pass" } else { "fail" })
        .int("repeatability_n", f.repeat.len() as i64);
    stat(&mut rep, "repeatability_s", f.s);
    if let Some(dr) = f.declared_repeat {
        stat(&mut rep, "repeatability_declared", dr);
    }
    stat(&mut rep, "min_weight", f.min_weight);
    rep.text("repeatability", if f.repeat_pass { "pass" } else { "fail" });
    for (i, (reading, err, tol, ok)) in f.accuracy.iter().enumerate() {
        let k = i + 1;
        stat(&mut rep, &format!("accuracy_{k}_reading"), *reading);
        stat(&mut rep, &format!("accuracy_{k}_error"), *err);
        stat(&mut rep, &format!("accuracy_{k}_tolerance"), *tol);
        rep.text(&format!("accuracy_{k}"), if *ok { "pass" } else { "fail" });
    }
    rep.num(&shown.key("d"), shown.interval(), shown.symbol())
        .text("report", &files.report.display().to_string())
        .text("readings", &files.csv.display().to_string())
        .text("plot", &files.plot.display().to_string());
    if !f.pass() {
        // The report is written and printed; the exit code says it failed.
        if a.port.json {
            println!("{}", rep.to_json());
        } else {
            print!("{}", rep.to_text());
        }
        return Err(CliError {
            kind: "check_failed",
            message: format!(
                "the routine test failed (report {}): {}",
                files.report.display(),
                report::failures(&f, &shown).join("; ")
            ),
            code: EXIT_OTHER,
        });
    }
    Ok(rep)
}

#[cfg(test)]
mod tests {
    use super::*;
    use elastica_proto::unit::{STANDARD_GRAVITY_MPS2, Unit};

    #[test]
    fn test_weights_and_tolerances_parse() {
        let w = TestWeight::parse("200g:F1:DKD-K-12345").unwrap();
        assert_eq!(w.load.value, 200.0);
        assert_eq!(
            (w.class.as_deref(), w.certificate.as_deref()),
            (Some("F1"), Some("DKD-K-12345"))
        );
        let w = TestWeight::parse("0.5kg").unwrap();
        assert_eq!(
            (w.load.unit, w.class, w.certificate),
            (Unit::Kilogram, None, None)
        );
        assert!(TestWeight::parse("200").unwrap_err().contains("no unit"));
        assert!(TestWeight::parse("0g").is_err());
        assert_eq!(
            Tolerance::parse("0.1%").unwrap(),
            Tolerance::Relative(0.001)
        );
        let g = STANDARD_GRAVITY_MPS2;
        assert_eq!(Tolerance::parse("0.1%").unwrap().newtons(2.0, g), 0.002);
        let abs = Tolerance::parse("0.5g").unwrap();
        assert!((abs.newtons(2.0, g) - 0.0005 * g).abs() < 1e-15);
        for bad in ["-1%", "0%", "x%", "0g", "1 lb", ""] {
            assert!(Tolerance::parse(bad).is_err(), "{bad}");
        }
    }

    proptest::proptest! {
        /// No text panics the parsers of test weights and tolerances.
        #[test]
        fn any_text_is_parsed_or_refused(t in "\\PC{0,24}") {
            let _ = TestWeight::parse(&t);
            if let Ok(Tolerance::Relative(r)) = Tolerance::parse(&t) {
                proptest::prop_assert!(r.is_finite() && r > 0.0);
            }
        }
    }
}
