//! `elastica replay`: the firmware pipeline over a trace, offline, fed as
//! the conformance rig feeds it live (`sim_source::Feeder`): the board's
//! hardware counter with its end-stop switch and index captures, or the
//! A/B lines through the firmware's decoder; the codes through the
//! pipeline, with the instrument's parameters taken from the trace's
//! header.

use crate::cli::{CounterArg, ReplayArgs};
use crate::error::CliError;
use crate::output::Report;
use crate::status_words::status_words;
use crate::units::Shown;
use elastica_firmware::pipeline::Status;
use elastica_firmware::sim_source::{Counter, Replay, ReplayError};
use elastica_sim::trace::{params_of, parts};
use std::io::Write;

/// Runs the replay.
pub fn run(a: &ReplayArgs) -> Result<Report, CliError> {
    let text = std::fs::read_to_string(&a.trace)
        .map_err(|e| CliError::invalid(format!("cannot read {}: {e}", a.trace.display())))?;
    let (comments, header, lines) = parts(&text);
    // The simulated instrument's parameters by name, calibrated exactly
    // (`sim_source::config_for`); a parameter the header lacks keeps the
    // reference instrument's value.
    let params = params_of(comments).map_err(|(name, v)| {
        CliError::invalid(format!(
            "the trace header's {name} = {v} is out of its domain"
        ))
    })?;
    let header = header.ok_or_else(|| CliError::invalid("the trace has no header line"))?;
    let counter = a.counter.map(|c| match c {
        CounterArg::Hardware => Counter::Hardware,
        CounterArg::Polled => Counter::Polled,
    });
    let mut replay = Replay::new(header, &params, counter).map_err(|e| match e {
        ReplayError::Trace(e) => CliError::invalid(e.to_string()),
        ReplayError::NoCounter => CliError::invalid(
            "--counter hardware needs a version 2 trace (its quad_counter column); \
             this one has only the A/B lines: replay it with --counter polled",
        ),
        ReplayError::Config(e) => CliError::invalid(format!("the trace's instrument: {e}")),
    })?;
    let cfg = *replay.config();
    let counter = replay.counter();
    let mut out = match &a.csv {
        Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p).map_err(
            |e| CliError::invalid(format!("cannot create {}: {e}", p.display())),
        )?)),
        None => None,
    };
    // Weights in the unit asked for (a mass at the configuration's local
    // gravity); the sleeve's axial force stays a force.
    let shown = Shown::new(a.unit, cfg.gravity_mps2, cfg.scale_interval_n);
    let d = shown.interval();
    if let Some(o) = out.as_mut() {
        writeln!(
            o,
            "t_s,{},{},{},friction_n,status,flags,stable,{},{}",
            shown.key("p2"),
            shown.key("sigma"),
            shown.key("repeat_sigma"),
            shown.key("true_p2"),
            shown.key("d")
        )
        .ok();
    }
    // Stable readings are compared with the truth once the truth has held
    // for a second (the filtered reading lags a step by design).
    let (mut rows, mut stable_rows, mut judged, mut within) = (0u64, 0u64, 0u64, 0u64);
    let (mut last_truth, mut truth_since) = (f64::NAN, 0.0);
    for l in lines {
        let (s, m) = replay
            .row(l)
            .map_err(|e| CliError::invalid(e.to_string()))?;
        let t = s.t_s;
        rows += 1;
        let stable = m.status.has(Status::STABLE);
        stable_rows += stable as u64;
        let truth = Some(s.truth.p2_n).filter(|p| p.is_finite());
        if let Some(tp) = truth {
            if tp != last_truth {
                (last_truth, truth_since) = (tp, t);
            }
            if let (true, true, Some(p), Some(s)) =
                (stable, t - truth_since >= 1.0, m.gross_n, m.sigma_n)
            {
                judged += 1;
                within += ((p - tp).abs() <= 3.0 * s) as u64;
            }
        }
        if let Some(o) = out.as_mut() {
            let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:?}"));
            let w = |v: Option<f64>| opt(v.map(|x| shown.value(x)));
            let tp = truth;
            writeln!(
                o,
                "{t:?},{},{},{},{},{},{},{},{},{d:?}",
                w(m.p2_n),
                w(m.sigma_n),
                w(m.repeat_sigma_n),
                opt(m.friction_n),
                status_words(m.status.0).join(" "),
                m.status.0,
                stable as u8,
                w(tp)
            )
            .ok();
        }
    }
    if let Some(o) = out.as_mut() {
        o.flush()
            .map_err(|e| CliError::invalid(format!("write: {e}")))?;
    }
    let mut r = Report::default();
    r.text(
        "counter",
        match counter {
            Counter::Hardware => "hardware",
            Counter::Polled => "polled",
        },
    )
    .int("rows", rows as i64)
    .int("stable_rows", stable_rows as i64)
    .text("unit", shown.symbol())
    .num(&shown.key("d"), d, shown.symbol());
    if judged > 0 {
        r.int("judged_rows", judged as i64).num(
            "within_3_sigma_fraction",
            within as f64 / judged as f64,
            "",
        );
    }
    Ok(r)
}
