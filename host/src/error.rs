//! Errors of the host tool: one line for a person, a kind for a program,
//! and the process exit code.

use elastica_core::{Error as CoreError, Problem, Quantity};

/// Exit code for invalid input (as clap uses for bad arguments).
pub const EXIT_INVALID: i32 = 2;
/// Exit code for no equilibrium or a reading out of the measuring range.
pub const EXIT_RANGE: i32 = 3;
/// Exit code for any other failure.
pub const EXIT_OTHER: i32 = 1;
/// Exit code for the device or the port: not found, not a device, no
/// answer, gone away.
pub const EXIT_DEVICE: i32 = 4;

/// A failed command.
#[derive(Debug, Clone, PartialEq)]
pub struct CliError {
    /// Machine-readable kind (`invalid_input`, `below_range`, ...).
    pub kind: &'static str,
    /// One line for a person.
    pub message: String,
    /// Process exit code.
    pub code: i32,
}

impl CliError {
    /// Invalid input found by the host itself (a missing option, say).
    pub fn invalid(message: impl Into<String>) -> Self {
        CliError {
            kind: "invalid_input",
            message: message.into(),
            code: EXIT_INVALID,
        }
    }
}

/// The command-line flag and its accepted range, for a rejected quantity.
fn flag(q: Quantity) -> &'static str {
    match q {
        Quantity::Alpha => "--alpha-deg (0 to 90 deg)",
        Quantity::P1 => "--p1 (N, > 0)",
        Quantity::P2 => "--p2 (N, > 0)",
        Quantity::B => "--b (N m^2, > 0, with B/(P1 lbar^2) from 1e-4 to 1e12)",
        Quantity::Lbar => "--lbar (m, > 0)",
        Quantity::LStar => "--l-star (m, > 0)",
        Quantity::Psi0 => "--psi0-deg (0 to alpha, at most 90 deg)",
        Quantity::Psie => {
            "--psie-deg (alpha to 180 deg; 90 to 180 deg where the axial balance is used)"
        }
        Quantity::AEq => "--a-eq (0 to lbar m)",
        Quantity::Sigma => "the sigma options (> 0)",
        Quantity::Sensitivity => "--s-min (m/N, > 0)",
        Quantity::Buffer => "the number of points",
        Quantity::Friction => "--friction-n (N, >= 0)",
        Quantity::Spring => "--spring-n-per-m (N/m, > 0)",
    }
}

impl From<CoreError> for CliError {
    fn from(e: CoreError) -> Self {
        let code = match e {
            CoreError::Invalid { .. } | CoreError::NoReadings | CoreError::Indeterminate => {
                EXIT_INVALID
            }
            CoreError::BelowRange | CoreError::OverRange | CoreError::Unstable => EXIT_RANGE,
            CoreError::NoConvergence => EXIT_OTHER,
        };
        let message = match e {
            CoreError::Invalid { quantity, problem } => {
                let why = match problem {
                    Problem::NotFinite => "is not a finite number",
                    Problem::NotPositive => "must be positive",
                    Problem::OutOfRange => "is out of range",
                };
                format!("{} {why}", flag(quantity))
            }
            other => other.to_string(),
        };
        CliError {
            kind: e.kind(),
            message,
            code,
        }
    }
}
