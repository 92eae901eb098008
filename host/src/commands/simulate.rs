//! `elastica simulate`: run a scenario of the simulated instrument and
//! write its trace.

use crate::cli::SimulateArgs;
use crate::error::CliError;
use crate::output::Report;
use elastica_sim::trace::{write_header, write_row};
use elastica_sim::{NAMES, ParamError, SimParams, Simulator, scenario};
use std::io::Write;

/// `fmt::Write` over an `io::Write`, keeping the first IO error.
struct FmtIo<W: Write> {
    inner: W,
    error: Option<std::io::Error>,
}

impl<W: Write> std::fmt::Write for FmtIo<W> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.inner.write_all(s.as_bytes()).map_err(|e| {
            self.error = Some(e);
            std::fmt::Error
        })
    }
}

/// Applies the `name = value` overrides of a TOML file, each checked
/// against its domain (`elastica_sim::domain`) before anything runs: a
/// value out of it, or a string where a number belongs, is refused with
/// the key and its range.
pub(crate) fn apply_params(p: &mut SimParams, path: &std::path::Path) -> Result<(), CliError> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::invalid(format!("cannot read {shown}: {e}")))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| CliError::invalid(format!("{shown}: {}", e.message())))?;
    for (key, value) in &table {
        let Some(d) = elastica_sim::domain(key) else {
            let names: Vec<&str> = p.entries().iter().map(|(n, _)| *n).collect();
            return Err(CliError::invalid(format!(
                "{shown}: unknown parameter {key}; known: {}",
                names.join(", ")
            )));
        };
        let range = format!(
            "{} from {} to {}",
            if d.integer {
                "a whole number"
            } else {
                "a number"
            },
            d.min,
            d.max
        );
        let v = match value {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(CliError::invalid(format!(
                    "{shown}: {key} = {other} is not a number (it must be {range}; write it without quotes)"
                )));
            }
        };
        p.set(key, v).map_err(|e| match e {
            ParamError::Unknown => CliError::invalid(format!("{shown}: unknown parameter {key}")),
            ParamError::Invalid => CliError::invalid(format!(
                "{shown}: {key} = {v} is out of its domain ({range})"
            )),
        })?;
    }
    p.check().map_err(|_| {
        CliError::invalid(format!(
            "{shown}: friction_kinetic_n must not exceed friction_static_n, and dt_s must not exceed 1 / sample_rate_hz"
        ))
    })
}

/// Runs the scenario (or lists them).
pub fn run(a: &SimulateArgs) -> Result<Report, CliError> {
    let mut r = Report::default();
    if a.list {
        for n in NAMES {
            if let Some(sc) = scenario(n) {
                println!("{n:18} {:>5} s  {}", sc.duration_s, sc.about);
            }
        }
        return Ok(r);
    }
    let name = a.scenario.as_deref().unwrap_or_default();
    let sc = scenario(name).ok_or_else(|| {
        CliError::invalid(format!(
            "unknown scenario {name:?}; one of: {}",
            NAMES.join(", ")
        ))
    })?;
    let mut params = sc.params;
    if let Some(path) = &a.params {
        apply_params(&mut params, path)?;
    }
    let duration = a.duration_s.unwrap_or(sc.duration_s);
    if !(duration.is_finite() && duration > 0.0 && duration <= 86_400.0) {
        return Err(CliError::invalid(
            "--duration-s must be between 0 and 86400",
        ));
    }
    let out = a
        .out
        .as_ref()
        .ok_or_else(|| CliError::invalid("--out FILE.csv is required"))?;
    let file = std::fs::File::create(out)
        .map_err(|e| CliError::invalid(format!("cannot create {}: {e}", out.display())))?;
    let mut w = FmtIo {
        inner: std::io::BufWriter::new(file),
        error: None,
    };
    let io_err = |w: &mut FmtIo<_>| {
        let e = w
            .error
            .take()
            .map_or_else(|| "write failed".to_string(), |e| e.to_string());
        CliError {
            kind: "io",
            message: format!("{}: {e}", out.display()),
            code: crate::error::EXIT_OTHER,
        }
    };
    write_header(&mut w, name, a.seed, duration, &params).map_err(|_| io_err(&mut w))?;
    let mut sim = Simulator::new(params, sc.timeline, a.seed)?;
    let rows = (duration * params.sample_rate_hz).round() as u64;
    let mut last = None;
    for _ in 0..rows {
        let s = sim.next_sample()?;
        write_row(&mut w, &s).map_err(|_| io_err(&mut w))?;
        last = Some(s.truth);
    }
    w.inner.flush().map_err(|e| CliError {
        kind: "io",
        message: format!("{}: {e}", out.display()),
        code: crate::error::EXIT_OTHER,
    })?;
    r.text("scenario", name)
        .int("seed", a.seed as i64)
        .int("rows", rows as i64)
        .num("duration_s", duration, "s");
    r.text("out", &out.display().to_string());
    if let Some(t) = last {
        r.text("final_motion", t.motion.name())
            .num("final_a_m", t.a_m, "m")
            .num("final_p2_n", t.p2_n, "N");
    }
    Ok(r)
}
