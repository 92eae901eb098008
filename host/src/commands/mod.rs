//! One module per subcommand; each turns arguments into a [`Report`].

pub mod calibrate;
pub mod demo;
pub mod forward;
pub mod instrument;
pub mod invert;
pub mod plot;
pub mod range;
pub mod replay;
pub mod simulate;

use crate::cli::ScaleArgs;
use crate::error::CliError;
use elastica_core::Scale;

/// Builds the scale; `purpose` names what needs B and lbar in the message.
pub fn scale(a: &ScaleArgs, purpose: &str) -> Result<Scale, CliError> {
    let b =
        a.b.ok_or_else(|| CliError::invalid(format!("--b (N m^2) is required for {purpose}")))?;
    let lbar = a
        .lbar
        .ok_or_else(|| CliError::invalid(format!("--lbar (m) is required for {purpose}")))?;
    Ok(Scale::new(
        a.alpha_deg.to_radians(),
        a.p1,
        b,
        lbar,
        a.l_star,
    )?)
}
