//! `elastica status`: what the instrument says of itself, and its present
//! weight in a unit.

use crate::cli::StatusArgs;
use crate::error::CliError;
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use crate::status_words::status_text;
use crate::units::device_shown;
use elastica_proto::{BuildInfo, Message, config_key, status};
use std::time::{Duration, Instant};

/// The device's checks (SelfTest bits), in bit order.
const CHECKS: [&str; 7] = [
    "flash",
    "stored records",
    "left-tip encoder",
    "right-tip encoder",
    "length encoder",
    "left-tip magnet",
    "right-tip magnet",
];

/// The angle encoders' magnets as SelfTest says (bits 5 and 6): what a
/// builder checks first at bring-up.
fn magnets(passed: u8, failed: u8) -> String {
    let one = |bit: u8| {
        if failed & (1 << bit) != 0 {
            "BAD (no field, too weak or too strong, or not yet compensated: check the magnet's placement and gap)"
        } else if passed & (1 << bit) != 0 {
            "ok"
        } else {
            "not read (the board reads no diagnostics)"
        }
    };
    format!("left tip {}, right tip {}", one(5), one(6))
}

/// The latest reading: the running stream's next one, or (no stream) one
/// from a stream started and stopped for it.
pub fn one_reading(link: &mut Link, streaming: bool) -> Option<elastica_proto::Measurement> {
    if !streaming {
        let start = Message::StreamStart {
            rate_hz: 100,
            raw: false,
            guidance: false,
        };
        if !matches!(link.request(start, TIMEOUT).ok()?, Message::Ack { .. }) {
            return None;
        }
    }
    let t0 = Instant::now();
    let mut got = None;
    while got.is_none() && t0.elapsed() < Duration::from_secs(1) {
        if let Ok(Message::Measurement(m)) = link.next_frame(TIMEOUT).map(|f| f.msg) {
            got = Some(m);
        }
    }
    if !streaming {
        let _ = link.request(Message::StreamStop, TIMEOUT);
    }
    got
}

/// `elastica status`.
pub fn run(a: &StatusArgs) -> Result<Report, CliError> {
    let mut link = Link::for_args(&a.port)?;
    on_link(&mut link, a.unit)
}

/// `elastica status` on an open link, weights in `unit` (else the
/// device's display unit).
pub fn on_link(link: &mut Link, unit: Option<crate::units::UnitArg>) -> Result<Report, CliError> {
    let mut r = Report::default();
    let reply = link.request(Message::Status, TIMEOUT)?;
    let Message::StatusReply {
        flags,
        uptime_ms,
        rate_hz,
    } = reply
    else {
        return Err(reply_error("status", reply));
    };
    r.hex("flags", flags)
        .text("status", &status_text(flags))
        .num("uptime_s", uptime_ms as f64 / 1000.0, "s")
        .int("stream_rate_hz", rate_hz as i64);
    if let Message::IdentifyReply {
        firmware,
        protocol,
        device_id,
    } = link.request(Message::Identify, TIMEOUT)?
    {
        r.text(
            "firmware",
            &format!("{}.{}.{}", firmware[0], firmware[1], firmware[2]),
        )
        .int("protocol", protocol as i64)
        .text("device_id", &format!("{device_id:016x}"));
    }
    // Which build: firmware before the Build request answers Error 1.
    match link.request(Message::Build, TIMEOUT)? {
        Message::BuildReply(b) => {
            let commit: String = b.commit_text().collect();
            let dirty = if b.flags & BuildInfo::DIRTY != 0 {
                " (uncommitted changes)"
            } else {
                ""
            };
            let profile = if b.flags & BuildInfo::RELEASE != 0 {
                "release"
            } else {
                "debug"
            };
            r.text("build_commit", &format!("{commit}{dirty}"))
                .text("build_profile", profile)
                .text("board", &b.board_text().collect::<String>());
        }
        _ => {
            r.text(
                "build_commit",
                "unknown (this firmware does not report its build)",
            );
        }
    }
    r.text("action", status::action(flags));
    r.text(
        "homed",
        if flags & status::UNREFERENCED != 0 {
            "no: not homed (elastica home --help)"
        } else {
            "yes"
        },
    );
    // The index mark's stored length (a device without the key answers
    // with an error: left out).
    if let Ok(Message::ConfigValue { value, .. }) = link.request(
        Message::GetConfig {
            key: config_key::INDEX_A_M,
        },
        TIMEOUT,
    ) {
        if value >= 0.0 {
            r.num("index_mark_m", value, "m");
        } else {
            r.text(
                "index_mark",
                "none known (learned at the first pass over it after homing)",
            );
        }
    }
    // The weight now, in the unit asked for.
    let shown = device_shown(link, unit)?;
    let reading = one_reading(link, rate_hz > 0);
    let weight = reading.as_ref().and_then(crate::reading::weighed);
    r.weight(&shown.key("weight"), &shown, weight.map(|w| w.net_n))
        .sigma(&shown.key("sigma"), &shown, weight.map(|w| w.sigma_n))
        .sigma(
            &shown.key("repeat_sigma"),
            &shown,
            weight.map(|w| w.repeat_sigma_n),
        )
        .num(&shown.key("d"), shown.interval(), shown.symbol());
    let capacity = match link.request(
        Message::GetConfig {
            key: config_key::CAPACITY_N,
        },
        TIMEOUT,
    )? {
        Message::ConfigValue { value, .. } => {
            r.weight(&shown.key("capacity"), &shown, Some(value));
            Some(value)
        }
        _ => None,
    };
    crate::commands::at_rest::zero_rows(link, &shown, capacity, &mut r);
    r.num("gravity_mps2", shown.g_mps2, "m/s^2");
    // The device's own checks and its link counters (a device too old for
    // a request answers it with an error: left out).
    if let Message::SelfTestReply { passed, failed } = link.request(Message::SelfTest, TIMEOUT)? {
        r.text("magnets", &magnets(passed, failed));
        let bad: Vec<&str> = CHECKS
            .iter()
            .enumerate()
            .filter(|(i, _)| failed & (1 << i) != 0)
            .map(|(_, n)| *n)
            .collect();
        r.text(
            "self_test",
            &if bad.is_empty() {
                "passed".to_string()
            } else {
                format!("failed: {}", bad.join(", "))
            },
        );
        if failed & 0b11 != 0 {
            eprintln!(
                "warning: the instrument's store is damaged or unreadable; the configuration in force is the last good one (or the defaults): check it with `elastica config pull` and store it again"
            );
        }
    }
    if let Message::LinkStatsReply {
        frames,
        rejected,
        dropped,
    } = link.request(Message::LinkStats, TIMEOUT)?
    {
        r.int("link_frames", frames as i64)
            .int("link_rejected", rejected as i64)
            .int("link_dropped", dropped as i64);
    }
    Ok(r)
}
