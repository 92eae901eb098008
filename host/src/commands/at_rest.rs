//! `elastica zero`, `tare` and `home`: one request each that needs the rod
//! at rest (zero and tare a stable reading, home a count standing still
//! against the home stop), so one module.

use crate::cli::PortArgs;
use crate::error::CliError;
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use elastica_proto::Message;
use std::time::{Duration, Instant};

/// What to set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Zero at the present weight.
    Zero,
    /// Tare the present load.
    Tare,
    /// Home the sliding length at the configured end stop.
    Home,
}

/// `elastica zero|tare|home`: waits up to 3 s for the rod to be at rest,
/// as a person would wait for the scale to settle.
pub fn run(which: Which, a: &PortArgs) -> Result<Report, CliError> {
    let mut link = Link::open_at(&a.port, a.baud)?;
    let (msg, name) = match which {
        Which::Zero => (Message::Zero, "zero"),
        Which::Tare => (Message::Tare, "tare"),
        Which::Home => (Message::Home, "home"),
    };
    let t0 = Instant::now();
    loop {
        match link.request(msg, TIMEOUT)? {
            Message::Ack { .. } => break,
            Message::Error {
                code: elastica_proto::error_code::BUSY,
                ..
            } if t0.elapsed() < Duration::from_secs(3) => {
                std::thread::sleep(Duration::from_millis(50));
            }
            Message::Error {
                code: elastica_proto::error_code::OUT_OF_RANGE,
                ..
            } if which == Which::Tare => {
                return Err(CliError::invalid(
                    "tare refused: the net weight is below zero (a tare cannot be negative): zero the instrument with the pan empty instead (elastica zero)",
                ));
            }
            Message::Error {
                code: elastica_proto::error_code::NOT_AT_STOP,
                ..
            } => {
                return Err(CliError {
                    kind: "device",
                    message: "home refused: the rod is not against its home stop (push it there and hold it still), or the instrument is not configured to home (elastica config set homing 1 or 2)".into(),
                    code: crate::error::EXIT_OTHER,
                });
            }
            Message::Error {
                code: elastica_proto::error_code::BUSY,
                ..
            } => {
                // Say why there is no stable reading, and what to do.
                let why = match link.request(Message::Status, TIMEOUT) {
                    Ok(Message::StatusReply { flags, .. }) => format!(
                        " ({}): {}",
                        crate::status_words::status_text(flags),
                        elastica_proto::status::action(flags)
                    ),
                    _ => String::new(),
                };
                return Err(CliError {
                    kind: "device",
                    message: format!("{name} refused: no stable reading within 3 s{why}"),
                    code: crate::error::EXIT_OTHER,
                });
            }
            m => return Err(reply_error(name, m)),
        }
    }
    let mut r = Report::default();
    r.text("result", "ok");
    if which == Which::Home {
        r.text(
            "next",
            "homed: slide the rod back toward its balance (elastica monitor shows where)",
        );
    }
    Ok(r)
}
