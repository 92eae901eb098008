//! `elastica plot curves|shape`.

use crate::cli::PlotCommand;
use crate::error::CliError;
use crate::output::Report;
use crate::plot::curves::{curve_data, curves, curves_csv};
use crate::plot::{design::design, shape::shape};

/// Writes the plot as SVG or, for a `.png` name, as a PNG image.
fn write(out: &std::path::Path, svg: &str) -> Result<Report, CliError> {
    let bytes = match out.extension().and_then(|e| e.to_str()) {
        Some("svg") => svg.as_bytes().to_vec(),
        Some("png") => crate::plot::png::svg_to_png(svg).map_err(CliError::invalid)?,
        _ => {
            return Err(CliError::invalid(format!(
                "{}: the output must end in .svg or .png",
                out.display()
            )));
        }
    };
    write_bytes(out, bytes)
}

/// Writes `bytes` to `out` and reports it.
fn write_bytes(out: &std::path::Path, bytes: Vec<u8>) -> Result<Report, CliError> {
    std::fs::write(out, &bytes)
        .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", out.display())))?;
    let mut r = Report::default();
    r.text("out", &out.display().to_string())
        .int("bytes", bytes.len() as i64);
    Ok(r)
}

/// Runs a plot command.
pub fn run(c: &PlotCommand) -> Result<Report, CliError> {
    match c {
        PlotCommand::Curves(a) => {
            if a.alpha_deg.is_empty() || a.alpha_deg.len() > 6 {
                return Err(CliError::invalid(
                    "give 1 to 6 inclinations with --alpha-deg",
                ));
            }
            let p2_max = a.p2_max.unwrap_or(6.0 * a.p1);
            if !(p2_max.is_finite() && p2_max > 0.0) {
                return Err(CliError::invalid("--p2-max must be positive"));
            }
            if a.out.extension().and_then(|e| e.to_str()) == Some("csv") {
                let data = curve_data(&a.alpha_deg, a.p1, a.b, a.lbar, p2_max)?;
                return write_bytes(&a.out, curves_csv(&data).into_bytes());
            }
            let svg = curves(&a.alpha_deg, a.p1, a.b, a.lbar, p2_max)?;
            write(&a.out, &svg)
        }
        PlotCommand::Design(a) => {
            let pts = super::design::points(&a.design)?;
            let svg = design(&pts, a.design.friction_n, a.design.spring_n_per_m);
            write(&a.out, &svg)
        }
        PlotCommand::Shape(a) => {
            let s = super::scale(&a.scale, "plot shape")?;
            let svg = shape(&s, a.p2).map_err(|e| super::with_limit(&s, a.p2, e))?;
            write(&a.out, &svg)
        }
    }
}

/// Whether a plot command asked for JSON (the design and shape plots take
/// the scale's `--json`).
pub fn wants_json(c: &PlotCommand) -> bool {
    match c {
        PlotCommand::Curves(_) => false,
        PlotCommand::Design(a) => a.design.scale.json,
        PlotCommand::Shape(a) => a.scale.json,
    }
}
