//! `elastica sics`: one MT-SICS command (or a session typed on stdin) on
//! the instrument's serial line, with the replies printed as lab software
//! receives them. Binary frames on the line (a stream another client
//! started) are left out.

use crate::cli::SicsArgs;
use crate::error::{CliError, EXIT_DEVICE, EXIT_INVALID};
use crate::link::open_port;
use crate::output::Report;
use std::io::{BufRead, Read, Write};
use std::time::{Duration, Instant};

/// Text lines out of the bytes of the line: a run that ends at a 0x00
/// was a binary frame, one that ends in CR LF a reply.
#[derive(Default)]
struct Lines {
    cur: Vec<u8>,
}

impl Lines {
    fn push(&mut self, b: u8) -> Option<String> {
        if b == 0 {
            self.cur.clear();
            return None;
        }
        self.cur.push(b);
        if !self.cur.ends_with(b"\r\n") {
            return None;
        }
        let line = std::mem::take(&mut self.cur);
        let text = &line[..line.len() - 2];
        // A CR LF inside a binary frame: not a reply.
        text.iter()
            .all(|c| (0x20..0x7F).contains(c))
            .then(|| String::from_utf8_lossy(text).into_owned())
    }
}

/// Whether `reply` ends the answer to `command`: every line does but an
/// `I0 B` (more follow) and the readings of `SIR`.
fn is_final(command: &str, reply: &str) -> bool {
    if command.split(' ').next() == Some("SIR") && reply.starts_with("S ") {
        return false;
    }
    !reply.starts_with("I0 B")
}

/// Whether a reply is a refusal (`ES`, `ET`, `EL`).
fn is_error(reply: &str) -> bool {
    matches!(reply, "ES" | "ET" | "EL")
}

/// Reads reply lines until `done` says so, or `timeout` of silence.
fn read_replies(
    port: &mut dyn crate::link::Wire,
    lines: &mut Lines,
    timeout: Duration,
    mut done: impl FnMut(&str) -> bool,
) -> Result<(), CliError> {
    let mut buf = [0u8; 256];
    let mut last = Instant::now();
    loop {
        match port.read(&mut buf) {
            Ok(n) => {
                for &b in &buf[..n] {
                    if let Some(l) = lines.push(b) {
                        last = Instant::now();
                        if done(&l) {
                            return Ok(());
                        }
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock
                ) => {}
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                return Err(CliError {
                    kind: "io",
                    message: format!("the device went away: {e}"),
                    code: EXIT_DEVICE,
                });
            }
        }
        if last.elapsed() >= timeout {
            return Err(CliError {
                kind: "timeout",
                message: format!(
                    "no MT-SICS reply within {:.1} s (is the port right, the baud rate?)",
                    timeout.as_secs_f64()
                ),
                code: EXIT_DEVICE,
            });
        }
    }
}

/// A write to the port that failed: the port or the device (exit 4).
fn gone(port: &str, e: std::io::Error) -> CliError {
    CliError {
        kind: "io",
        message: format!("cannot write to {port}: {e} (the device went away?)"),
        code: EXIT_DEVICE,
    }
}

/// `elastica sics`.
pub fn run(a: &SicsArgs) -> Result<Report, CliError> {
    let command = a.command.join(" ");
    if command.bytes().any(|c| !(0x20..0x7F).contains(&c)) {
        return Err(CliError::invalid(
            "an MT-SICS command is printable ASCII (CR LF is added)",
        ));
    }
    // A gateway holding the port: its MT-SICS over TCP, the same dialogue.
    let gateway = match &a.via {
        Some(url) => Some(crate::gateway::sics_address(url)?),
        None => crate::gateway::registry::sics_of(&a.port),
    };
    let through = gateway.clone();
    let mut port: Box<dyn crate::link::Wire> = match gateway {
        Some(addr) => {
            eprintln!(
                "note: {} is held by a gateway: MT-SICS through {addr}",
                a.port
            );
            let s = std::net::TcpStream::connect(&addr).map_err(|e| gone(&addr, e))?;
            s.set_read_timeout(Some(Duration::from_millis(20)))
                .map_err(|e| gone(&addr, e))?;
            Box::new(s)
        }
        None => Box::new(open_port(&a.port, a.baud)?),
    };
    // Stale bytes first (replies to another client, a stream).
    let t0 = Instant::now();
    let mut buf = [0u8; 256];
    while t0.elapsed() < Duration::from_millis(200) {
        match port.read(&mut buf) {
            Ok(n) if n > 0 => continue,
            _ => break,
        }
    }
    let timeout = Duration::from_secs_f64(a.timeout_s);
    let mut lines = Lines::default();
    if command.is_empty() {
        return interactive(port.as_mut(), &mut lines, timeout);
    }
    port.write_all(format!("{command}\r\n").as_bytes())
        .map_err(|e| gone(&a.port, e))?;
    let mut replies: Vec<String> = Vec::new();
    let count = a
        .count
        .unwrap_or(if command == "SIR" { u64::MAX } else { 1 });
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || stop.store(true, std::sync::atomic::Ordering::SeqCst));
    }
    let mut finals = 0;
    let result = read_replies(port.as_mut(), &mut lines, timeout, |l| {
        if !a.json {
            println!("{l}");
        }
        replies.push(l.to_string());
        if is_final(&command, l) || command == "SIR" {
            finals += 1;
        }
        finals >= count || is_error(l) || stop.load(std::sync::atomic::Ordering::SeqCst)
    });
    if command == "SIR" {
        // Stop the repetition: any other command does.
        let _ = port.write_all(b"I4\r\n");
    }
    result.map_err(|e| match &through {
        Some(addr) if e.kind == "timeout" => CliError {
            message: format!(
                "the gateway's MT-SICS at {addr} did not answer within {} s (is the gateway stopped?)",
                a.timeout_s
            ),
            ..e
        },
        _ => e,
    })?;
    if a.json {
        let o = serde_json::json!({"command": command, "replies": replies});
        println!("{o}");
    }
    // `<id> I`: understood, but the instrument cannot do it now (no
    // current weight: starting, a fault, or a gateway that has lost it).
    if command != "SIR"
        && let Some(l) = replies.last()
        && l.split_whitespace().nth(1) == Some("I")
        && l.split_whitespace().count() == 2
    {
        return Err(CliError {
            kind: "not_executable",
            message: format!(
                "{command}: {l}, the instrument cannot do it now (no current weight: it is starting, has a fault, or a gateway has lost it; elastica status says which)"
            ),
            code: crate::error::EXIT_DEVICE,
        });
    }
    if let Some(e) = replies.iter().find(|l| is_error(l)) {
        let why = match e.as_str() {
            "ES" => syntax_error(&command),
            "ET" => "transmission error: the line was not printable ASCII or too long".into(),
            _ => {
                "logical error: the instrument cannot run this command (a parameter it cannot take: TA takes a value of 0 or more and a unit g, kg, mg, N or mN)".into()
            }
        };
        return Err(CliError {
            kind: "refused",
            message: format!("{command}: {e}, {why}"),
            code: EXIT_INVALID,
        });
    }
    Ok(Report::default())
}

/// Why the instrument answered `ES` to `command`: lower case, a
/// parameter where none belongs, or a command it does not know.
pub fn syntax_error(command: &str) -> String {
    use elastica_proto::sics::command::IMPLEMENTED;
    let mut words = command.split_whitespace();
    let name = words.next().unwrap_or("");
    let has_params = words.next().is_some();
    let known = |n: &str| IMPLEMENTED.iter().any(|(_, c)| *c == n);
    let upper = name.to_ascii_uppercase();
    if name != upper && known(&upper) {
        return format!("syntax error: commands are upper case: {upper}, not {name}");
    }
    if known(name) && has_params {
        return if name == "TA" {
            "syntax error: TA takes no parameter (the tare in force) or a value and a unit (TA 10.5 g)".into()
        } else {
            format!("syntax error: {name} takes no parameter")
        };
    }
    let list: Vec<&str> = IMPLEMENTED.iter().map(|(_, c)| *c).collect();
    format!(
        "syntax error: the instrument does not know {name:?}; it answers {} (elastica sics --help)",
        list.join(", ")
    )
}

/// Commands from stdin, one per line, each reply printed as it comes.
fn interactive(
    port: &mut dyn crate::link::Wire,
    lines: &mut Lines,
    timeout: Duration,
) -> Result<Report, CliError> {
    eprintln!("MT-SICS session: one command per line (e.g. SI, S, T, TA 10 g); Ctrl-D ends it");
    let stdin = std::io::stdin();
    for cmd in stdin.lock().lines() {
        let cmd = cmd.map_err(|e| CliError::invalid(format!("stdin: {e}")))?;
        let cmd = cmd.trim_end_matches(['\r', '\n']).to_string();
        if cmd.is_empty() {
            continue;
        }
        port.write_all(format!("{cmd}\r\n").as_bytes())
            .map_err(|e| gone("the port", e))?;
        let mut n = 0;
        read_replies(port, lines, timeout, |l| {
            println!("{l}");
            std::io::stdout().flush().ok();
            n += 1;
            // SIR: ten readings, then the next command stops it.
            is_final(&cmd, l) || n >= 10
        })?;
    }
    Ok(Report::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_are_told_from_frames() {
        let mut l = Lines::default();
        let mut got = Vec::new();
        for &b in b"S S      1.0 g\r\n\x05\x01\r\n\x00\x03\x01\x02\x00I4 A \"1\"\r\n" {
            if let Some(s) = l.push(b) {
                got.push(s);
            }
        }
        assert_eq!(got, ["S S      1.0 g", "I4 A \"1\""]);
        assert!(!is_final("I0", "I0 B 0 \"I0\""));
        assert!(is_final("I0", "I0 A 1 \"TAC\""));
        assert!(!is_final("SIR", "S S 1 g"));
        assert!(is_final("SIR", "ES"));
        assert!(is_error("EL") && !is_error("S I"));
    }

    /// A port that fails between open and write is the port or the
    /// device (exit 4), not bad input (2).
    #[test]
    fn a_syntax_error_says_which_rule_the_line_broke() {
        assert_eq!(syntax_error("S 1"), "syntax error: S takes no parameter");
        assert!(syntax_error("s").contains("upper case: S, not s"));
        assert!(syntax_error("TA 1").contains("a value and a unit"));
        let e = syntax_error("XYZ");
        assert!(
            e.contains("does not know \"XYZ\"") && e.contains("SIR"),
            "{e}"
        );
    }

    #[test]
    fn a_failed_write_is_a_device_error() {
        let e = gone("/dev/pts/9", std::io::Error::from_raw_os_error(5));
        assert_eq!(e.code, EXIT_DEVICE);
        assert!(e.message.contains("went away"), "{}", e.message);
    }
}
