//! `elastica replay`: the firmware pipeline over a trace, offline. The
//! quadrature lines go through the firmware's decoder, the codes through
//! the pipeline, with the instrument's parameters taken from the trace's
//! header.

use crate::cli::ReplayArgs;
use crate::error::CliError;
use crate::output::Report;
use crate::status_words::status_words;
use crate::units::Shown;
use elastica_firmware::drivers::quadrature::Quadrature;
use elastica_firmware::pipeline::{AngleSample, Config, Pipeline, RawSample, Status};
use elastica_firmware::sim_source::config_for;
use std::cell::Cell;
use std::collections::HashMap;
use std::io::Write;
use std::rc::Rc;

/// A line level the decoder reads through `InputPin`.
#[derive(Clone)]
struct Line(Rc<Cell<bool>>);
impl embedded_hal::digital::ErrorType for Line {
    type Error = std::convert::Infallible;
}
impl embedded_hal::digital::InputPin for Line {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(self.0.get())
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.0.get())
    }
}

/// The pipeline's configuration from a trace header (`# name = value`):
/// the simulated instrument's parameters by name, calibrated exactly
/// (`sim_source::config_for`); a parameter the header lacks keeps the
/// reference instrument's value.
fn config_from(h: &HashMap<String, f64>) -> Result<Config, CliError> {
    let mut p = elastica_sim::SimParams::default();
    for (name, _) in p.entries() {
        if let Some(&v) = h.get(name) {
            p.set(name, v).map_err(|_| {
                CliError::invalid(format!(
                    "the trace header's {name} = {v} is out of its domain"
                ))
            })?;
        }
    }
    Ok(config_for(&p))
}

/// Runs the replay.
pub fn run(a: &ReplayArgs) -> Result<Report, CliError> {
    let text = std::fs::read_to_string(&a.trace)
        .map_err(|e| CliError::invalid(format!("cannot read {}: {e}", a.trace.display())))?;
    let mut header = HashMap::new();
    let mut lines = text.lines().peekable();
    while let Some(l) = lines.peek() {
        let Some(rest) = l.strip_prefix('#') else {
            break;
        };
        if let Some((k, v)) = rest.split_once('=') {
            if let Ok(v) = v.trim().parse::<f64>() {
                header.insert(k.trim().to_string(), v);
            }
        }
        lines.next();
    }
    let cols: Vec<&str> = lines
        .next()
        .ok_or_else(|| CliError::invalid("the trace has no header line"))?
        .split(',')
        .collect();
    let col = |name: &str| {
        cols.iter()
            .position(|c| *c == name)
            .ok_or_else(|| CliError::invalid(format!("the trace has no column {name}")))
    };
    let (ct, c0, c0v, c0f, ce, cev, cef, ca, cb) = (
        col("t_s")?,
        col("psi0_code")?,
        col("psi0_valid")?,
        col("psi0_fresh")?,
        col("psie_code")?,
        col("psie_valid")?,
        col("psie_fresh")?,
        col("quad_a")?,
        col("quad_b")?,
    );
    let truth_p2 = col("true_p2_n").ok();
    let truth_count = col("true_quad_count").ok();
    let cfg = config_from(&header)?;
    let mut pipe = Pipeline::new(cfg)
        .map_err(|e| CliError::invalid(format!("the trace's instrument: {e}")))?;
    let (la, lb) = (Rc::new(Cell::new(false)), Rc::new(Cell::new(false)));
    let mut quad: Option<Quadrature<Line, Line>> = None;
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
            "t_s,{},{},friction_n,status,flags,stable,{},{}",
            shown.key("p2"),
            shown.key("sigma"),
            shown.key("true_p2"),
            shown.key("d")
        )
        .ok();
    }
    // Stable readings are compared with the truth once the truth has held
    // for a second (the filtered reading lags a step by design).
    let (mut rows, mut stable_rows, mut judged, mut within) = (0u64, 0u64, 0u64, 0u64);
    let (mut last_truth, mut truth_since) = (f64::NAN, 0.0);
    for (i, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let num = |c: usize| {
            f.get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| CliError::invalid(format!("row {}: bad field {}", i + 1, cols[c])))
        };
        la.set(num(ca)? != 0.0);
        lb.set(num(cb)? != 0.0);
        let q = match quad.as_mut() {
            Some(q) => {
                let _ = q.poll();
                q
            }
            None => {
                let mut q = Quadrature::new(Line(la.clone()), Line(lb.clone()))
                    .map_err(|_| CliError::invalid("decoder"))?;
                // Absolute position: from the simulator's truth if recorded.
                let start = truth_count
                    .and_then(|c| f.get(c)?.parse::<i64>().ok())
                    .unwrap_or(cfg.quad.zero_count as i64);
                q.set_position(start as i32);
                quad.insert(q)
            }
        };
        let angle =
            |code: usize, valid: usize, fresh: usize| -> Result<Option<AngleSample>, CliError> {
                Ok((num(fresh)? != 0.0).then_some(AngleSample {
                    code: num(code)? as u16,
                    valid: num(valid)? != 0.0,
                }))
            };
        let raw = RawSample {
            psi0: angle(c0, c0v, c0f)?,
            psie: angle(ce, cev, cef)?,
            quad_count: q.position(),
            quad_invalid: q.invalid_transitions(),
            home_switch: false,
            quad_index: None,
        };
        let t = num(ct)?;
        let m = pipe.on_sample((t * 1000.0).round() as u32, raw);
        rows += 1;
        let stable = m.status.has(Status::STABLE);
        stable_rows += stable as u64;
        if let Some(tp) = truth_p2.and_then(|c| f.get(c)?.parse::<f64>().ok()) {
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
            let tp = truth_p2.and_then(|c| f.get(c)?.parse::<f64>().ok());
            writeln!(
                o,
                "{t:?},{},{},{},{},{},{},{},{d:?}",
                w(m.p2_n),
                w(m.sigma_n),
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
    r.int("rows", rows as i64)
        .int("stable_rows", stable_rows as i64)
        .text("unit", shown.symbol())
        .num(&shown.key("d"), d, shown.symbol());
    if truth_p2.is_some() && judged > 0 {
        r.int("judged_rows", judged as i64).num(
            "within_3_sigma_fraction",
            within as f64 / judged as f64,
            "",
        );
    }
    Ok(r)
}
