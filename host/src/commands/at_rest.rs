//! `elastica zero`, `tare` and `home`: one request each that needs the rod
//! at rest (zero and tare a stable reading, home a count standing still
//! against the home stop), so one module. Each says what it did (the zero
//! or the tare it took) or the one reason it was refused, with the command
//! that helps.

use crate::cli::PortArgs;
use crate::error::{CliError, EXIT_OTHER, EXIT_RANGE};
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use crate::units::{Shown, UnitArg, device_shown};
use elastica_proto::{Message, ZeroState, config_key, error_code, status};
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

/// The zero-setting range, as a fraction of Max (firmware's rule, OIML R76).
const ZERO_RANGE: f64 = 0.04;

/// `elastica zero|tare|home`: waits up to 3 s for the rod to be at rest,
/// as a person would wait for the scale to settle; a scale out of range
/// is refused at once (exit 3).
pub fn run(which: Which, a: &PortArgs, unit: Option<UnitArg>) -> Result<Report, CliError> {
    let mut link = Link::for_args(a)?;
    on_link(&mut link, which, &a.port, unit)
}

/// The request on an open link; `port` names the port in the commands the
/// messages suggest.
pub fn on_link(
    link: &mut Link,
    which: Which,
    port: &str,
    unit: Option<UnitArg>,
) -> Result<Report, CliError> {
    let (msg, name) = match which {
        Which::Zero => (Message::Zero, "zero"),
        Which::Tare => (Message::Tare, "tare"),
        Which::Home => (Message::Home, "home"),
    };
    let t0 = Instant::now();
    loop {
        let reply = link.request(msg, TIMEOUT)?;
        let Message::Error { code, .. } = reply else {
            if matches!(reply, Message::Ack { .. }) {
                break;
            }
            return Err(reply_error(name, reply));
        };
        let flags = status_flags(link);
        match code {
            error_code::BUSY => {
                if let Some(e) = flags.and_then(|f| out_of_range(name, f)) {
                    return Err(e);
                }
                if t0.elapsed() < Duration::from_secs(3) {
                    std::thread::sleep(Duration::from_millis(50));
                    continue;
                }
                return Err(not_at_rest(which, name, flags, port));
            }
            error_code::OUT_OF_RANGE if which == Which::Tare => {
                return Err(CliError {
                    kind: "below_range",
                    message: format!(
                        "tare refused: the net weight is below zero (a tare cannot be negative): empty the pan and zero it (elastica zero --port {})",
                        port
                    ),
                    code: EXIT_RANGE,
                });
            }
            error_code::OUT_OF_RANGE if which == Which::Zero => {
                return Err(zero_range_refusal(link, unit, port));
            }
            error_code::NOT_AT_STOP => return Err(home_refusal(link, port)),
            _ => return Err(reply_error(name, reply)),
        }
    }
    let mut r = Report::default();
    r.text("result", "ok");
    match which {
        Which::Home => {
            r.text(
                "next",
                "homed: slide the rod back toward its balance (elastica monitor shows where)",
            );
        }
        Which::Zero | Which::Tare => {
            let shown = device_shown(link, unit)?;
            if let Some(z) = zero_state(link) {
                if which == Which::Zero {
                    r.weight(&shown.key("zero"), &shown, Some(z.zero_n));
                } else {
                    r.weight(&shown.key("tare"), &shown, Some(z.tare_n));
                }
            }
        }
    }
    Ok(r)
}

/// The status word now (`None` if the device does not answer).
fn status_flags(link: &mut Link) -> Option<u16> {
    match link.request(Message::Status, TIMEOUT) {
        Ok(Message::StatusReply { flags, .. }) => Some(flags),
        _ => None,
    }
}

/// The zero and tare in force (`None` from a device without GetZero).
pub fn zero_state(link: &mut Link) -> Option<ZeroState> {
    match link.request(Message::GetZero, TIMEOUT) {
        Ok(Message::ZeroReply(z)) => Some(z),
        _ => None,
    }
}

/// A scale over or under range cannot be zeroed or tared: said at once.
fn out_of_range(name: &str, flags: u16) -> Option<CliError> {
    let (kind, what) = if flags & status::OVER_RANGE != 0 {
        ("over_range", "over range")
    } else if flags & status::UNDER_RANGE != 0 {
        ("below_range", "under range")
    } else {
        return None;
    };
    (name != "home").then(|| CliError {
        kind,
        message: format!(
            "{name} refused: the instrument is {what}: {}",
            status::action(flags)
        ),
        code: EXIT_RANGE,
    })
}

/// No stable reading (or, for home, no count at rest) within 3 s: the
/// one reason that applies.
fn not_at_rest(which: Which, name: &str, flags: Option<u16>, port: &str) -> CliError {
    let why = match (which, flags) {
        (Which::Home, Some(f)) if f & status::SLIDING != 0 => {
            "the rod is sliding: hold it still against the home stop".to_string()
        }
        (Which::Home, _) => {
            "the count did not stand still for the stability window, or the weighing tables are still being built: hold the rod still against the home stop and try again".to_string()
        }
        (_, Some(f)) if f & status::UNREFERENCED != 0 => format!(
            "the sliding length is not homed: push the rod against its home stop, hold it still and run elastica home --port {port}"
        ),
        (_, Some(f)) => format!(
            "no stable reading within 3 s ({}): {}",
            crate::status_words::status_text(f),
            status::action(f)
        ),
        (_, None) => "no stable reading within 3 s".to_string(),
    };
    CliError {
        kind: "device",
        message: format!("{name} refused: {why}"),
        code: EXIT_OTHER,
    }
}

/// Home refused with NOT_AT_STOP: not configured to home, or the left tip
/// says the rod is elsewhere; which of the two.
fn home_refusal(link: &mut Link, port: &str) -> CliError {
    let homing = match link.request(
        Message::GetConfig {
            key: config_key::HOMING,
        },
        TIMEOUT,
    ) {
        Ok(Message::ConfigValue { value, .. }) => Some(value),
        _ => None,
    };
    let message = match homing {
        Some(0.0) => format!(
            "home refused: the instrument is not configured to home (its count is taken as right from start); if the length encoder counts from 0 at power-up, set the home stop: elastica config set --port {port} homing 1 (the weight's end stop) or 2 (the counterweight's)"
        ),
        Some(h) => format!(
            "home refused: the left tip says the rod is not against the {} end stop: push it there, hold it still and run elastica home --port {port} again",
            if h == 1.0 {
                "weight's"
            } else {
                "counterweight's"
            }
        ),
        None => "home refused: the rod is not against its home stop".to_string(),
    };
    CliError {
        kind: "device",
        message,
        code: EXIT_OTHER,
    }
}

/// A zero beyond the zero-setting range: how far the load is from the
/// adjusted zero, against the limit.
fn zero_range_refusal(link: &mut Link, unit: Option<UnitArg>, port: &str) -> CliError {
    let detail = (|| {
        let shown = device_shown(link, unit).ok()?;
        let z = zero_state(link)?;
        let max = match link
            .request(
                Message::GetConfig {
                    key: config_key::CAPACITY_N,
                },
                TIMEOUT,
            )
            .ok()?
        {
            Message::ConfigValue { value, .. } => value,
            _ => return None,
        };
        let off = z.gross_n - z.adjusted_n;
        if !off.is_finite() {
            return None;
        }
        Some(format!(
            "the load is {} from the adjusted zero ({}), beyond the zero-setting range of +-{} (4 % of Max {})",
            shown.with_unit(off),
            shown.with_unit(z.adjusted_n),
            shown.with_unit(ZERO_RANGE * max),
            shown.with_unit(max)
        ))
    })()
    .unwrap_or_else(|| "the load is beyond the zero-setting range (4 % of Max)".to_string());
    CliError {
        kind: "over_range",
        message: format!(
            "zero refused: {detail}: empty the pan; if the pan itself changed, re-adjust (elastica calibrate --port {port})"
        ),
        code: EXIT_RANGE,
    }
}

/// The zero, tare, adjusted zero and initial zero rows of `status`.
pub fn zero_rows(link: &mut Link, shown: &Shown, capacity_n: Option<f64>, r: &mut Report) {
    let Some(z) = zero_state(link) else {
        return;
    };
    r.weight(&shown.key("zero"), shown, Some(z.zero_n))
        .weight(&shown.key("tare"), shown, Some(z.tare_n))
        .weight(
            &shown.key("adjusted_zero"),
            shown,
            z.adjusted_n.is_finite().then_some(z.adjusted_n),
        )
        .weight(&shown.key("zero_tracked"), shown, Some(z.tracking_n));
    if let (true, Some(max)) = (z.adjusted_n.is_finite(), capacity_n) {
        let used = (z.zero_n - z.adjusted_n) / (ZERO_RANGE * max);
        r.num("zero_setting_range_used_pct", 100.0 * used, "%");
    }
    let initial = match z.initial() {
        0 => "off",
        1 => "waiting for the first stable reading",
        2 => "set at the first stable reading",
        _ if z.flags & ZeroState::INITIAL_ABOVE != 0 => {
            "refused: the load at power-up was above 20 % of Max from the adjusted zero (the stored zero is in force)"
        }
        _ => {
            "refused: the load at power-up was below 20 % of Max from the adjusted zero (the stored zero is in force)"
        }
    };
    r.text("initial_zero", initial);
}
