//! One module per subcommand (zero, tare and home, one request each the
//! same way, share `at_rest`); each turns arguments into a [`Report`](crate::output::Report).

pub mod at_rest;
pub mod calibrate;
pub mod calibration_report;
pub mod check;
pub mod config;
pub mod demo;
pub mod design;
pub mod forward;
pub mod invert;
pub mod monitor;
pub mod plot;
pub mod ports;
pub mod range;
pub mod replay;
pub mod sics;
pub mod sim_device;
pub mod simulate;
pub mod status;

use crate::cli::ScaleArgs;
use crate::error::CliError;
use elastica_core::Scale;

/// A core error for a weight `p2_n` (N) on the scale `s`, with the limit
/// it refers to: below the minimum measurable weight says the minimum.
pub fn with_limit(s: &Scale, p2_n: f64, e: elastica_core::Error) -> CliError {
    let mut c = CliError::from(e);
    if e == elastica_core::Error::BelowRange {
        if let Ok(Some(min)) = elastica_core::range::p2_min(s) {
            c.message = format!(
                "{}: P2 = {p2_n} N is below the minimum measurable weight {min:.6} N of this scale (elastica range shows the whole range)",
                c.message
            );
        }
    }
    c
}

/// Builds the scale; `purpose` names what needs B and lbar in the message.
pub fn scale(a: &ScaleArgs, purpose: &str) -> Result<Scale, CliError> {
    let b =
        a.b.ok_or_else(|| CliError::invalid(format!("--b (N m^2) is required for {purpose}")))?;
    let lbar = a
        .lbar
        .ok_or_else(|| CliError::invalid(format!("--lbar (m) is required for {purpose}")))?;
    Ok(scale_of_degrees(a.alpha_deg, a.p1, b, lbar, a.l_star)?)
}

/// The scale from alpha in degrees: above 45 deg through the complement
/// `90 - alpha`, exact in degrees, so that an inclination near the
/// horizontal keeps its digits.
pub fn scale_of_degrees(
    alpha_deg: f64,
    p1: f64,
    b: f64,
    lbar: f64,
    l_star: f64,
) -> elastica_core::Result<Scale> {
    if alpha_deg > 45.0 {
        Scale::from_complement((90.0 - alpha_deg).to_radians(), p1, b, lbar, l_star)
    } else {
        Scale::new(alpha_deg.to_radians(), p1, b, lbar, l_star)
    }
}
