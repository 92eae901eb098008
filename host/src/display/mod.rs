//! The live display of `elastica monitor` on a terminal: a full screen a
//! person watches (ratatui on crossterm), with keys to zero, tare, clear
//! the tare, home, change the unit and log. [`state`] holds what it shows
//! and turns keys into requests without any IO; [`view`] draws it; this
//! module owns the terminal (raw mode and the alternate screen, restored
//! however the display ends) and the loop over keys and readings.

pub mod digits;
pub mod state;
pub mod view;

use crate::cli::MonitorArgs;
use crate::commands::at_rest::zero_state;
use crate::commands::monitor::{CsvLog, csv_header, csv_line, wall_clock};
use crate::error::{CliError, EXIT_OTHER};
use crate::link::{Link, TIMEOUT};
use crate::output::Report;
use crate::units::Shown;
use crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use elastica_proto::{Message, config_key, status};
use state::{KeyAction, State, refusal};
use std::time::{Duration, Instant};

/// The terminal in raw mode on the alternate screen; put back as it was
/// when dropped (a return, an error, a panic).
struct Screen(ratatui::Terminal<ratatui::backend::CrosstermBackend<std::io::Stdout>>);

impl Screen {
    fn open() -> Result<Screen, CliError> {
        let io = |e: std::io::Error| CliError {
            kind: "io",
            message: format!("the terminal: {e}"),
            code: EXIT_OTHER,
        };
        crossterm::terminal::enable_raw_mode().map_err(io)?;
        let mut out = std::io::stdout();
        crossterm::execute!(
            out,
            crossterm::terminal::EnterAlternateScreen,
            crossterm::cursor::Hide
        )
        .map_err(io)?;
        let t = ratatui::Terminal::new(ratatui::backend::CrosstermBackend::new(out)).map_err(io)?;
        Ok(Screen(t))
    }
}

impl Drop for Screen {
    fn drop(&mut self) {
        let _ = crossterm::execute!(
            std::io::stdout(),
            crossterm::terminal::LeaveAlternateScreen,
            crossterm::cursor::Show
        );
        let _ = crossterm::terminal::disable_raw_mode();
    }
}

/// The display on `link` (streaming already) until `q`.
pub fn run(mut link: Link, shown: Shown, a: &MonitorArgs) -> Result<Report, CliError> {
    let capacity_n = match link.request(
        Message::GetConfig {
            key: config_key::CAPACITY_N,
        },
        TIMEOUT,
    )? {
        Message::ConfigValue { value, .. } => value,
        _ => f64::NAN,
    };
    let title = match link.request(Message::Identify, TIMEOUT)? {
        Message::IdentifyReply {
            firmware,
            device_id,
            ..
        } => format!(
            "{}  device {device_id:016x}, firmware {}.{}.{}",
            a.port.port, firmware[0], firmware[1], firmware[2]
        ),
        _ => a.port.port.clone(),
    };
    let mut st = State::new(shown, capacity_n);
    st.zero = zero_state(&mut link);
    let mut log = match &a.csv {
        Some(p) => {
            st.logging = Some(p.display().to_string());
            Some(CsvLog::open(p, &csv_header(&st.shown))?)
        }
        None => None,
    };
    let mut screen = Screen::open()?;
    let mut drawn = Instant::now() - Duration::from_secs(1);
    let mut flags_seen = 0u16;
    loop {
        // Every key waiting, then the readings that came meanwhile.
        while event::poll(Duration::ZERO).unwrap_or(false) {
            let Ok(Event::Key(k)) = event::read() else {
                continue;
            };
            if k.kind != KeyEventKind::Press {
                continue;
            }
            let c = match k.code {
                KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => 'q',
                KeyCode::Char(c) => c,
                KeyCode::Esc => 'q',
                _ => continue,
            };
            match state::key_action(c) {
                Some(KeyAction::Quit) => {
                    drop(screen);
                    let _ = link.request(Message::StreamStop, TIMEOUT);
                    eprintln!("{} dropped readings", st.dropped);
                    return Ok(Report::default());
                }
                Some(KeyAction::Request(msg, what)) => {
                    st.message = Some(match link.request(msg, TIMEOUT) {
                        Ok(Message::Ack { .. }) => {
                            st.zero = zero_state(&mut link);
                            done(&st, msg, what)
                        }
                        Ok(Message::Error { code, .. }) => refusal(what, code),
                        Ok(m) => format!("{what}: unexpected reply {m:?}"),
                        Err(e) => format!("{what}: {}", e.message),
                    });
                }
                Some(KeyAction::NextUnit) => {
                    st.next_unit();
                    st.message = Some(format!("unit: {}", st.shown.symbol()));
                }
                Some(KeyAction::ToggleLog) => {
                    if log.take().is_some() {
                        st.message = Some(format!(
                            "log stopped ({})",
                            st.logging.take().unwrap_or_default()
                        ));
                    } else {
                        let path = a.csv.clone().unwrap_or_else(|| {
                            let stamp =
                                humantime::format_rfc3339_seconds(std::time::SystemTime::now())
                                    .to_string()
                                    .replace(':', "");
                            std::path::PathBuf::from(format!("elastica-{stamp}.csv"))
                        });
                        match CsvLog::open(&path, &csv_header(&st.shown)) {
                            Ok(l) => {
                                log = Some(l);
                                st.logging = Some(path.display().to_string());
                                st.message = Some(format!("logging to {}", path.display()));
                            }
                            Err(e) => st.message = Some(format!("log: {}", e.message)),
                        }
                    }
                }
                Some(KeyAction::ToggleHelp) => st.help = !st.help,
                None => st.message = Some(format!("{c:?} is no key here: ? for help")),
            }
        }
        match link.next_frame(Duration::from_millis(40)) {
            Ok(f) => match f.msg {
                Message::Measurement(m) => {
                    st.reading(f.seq, m);
                    if let Some(l) = log.as_mut() {
                        l.row(&csv_line(
                            &wall_clock(),
                            f.seq,
                            &m,
                            st.guidance.as_ref(),
                            &st.shown,
                        ))?;
                    }
                    // A zero or tare from elsewhere (the board's keys, MT-SICS).
                    let z = m.status & (status::ZEROED | status::TARED);
                    if z != flags_seen {
                        flags_seen = z;
                        st.zero = zero_state(&mut link);
                    }
                }
                Message::Guidance(g) => st.guidance = Some(g),
                _ => {}
            },
            Err(e) if e.kind == "timeout" => {}
            Err(e) => return Err(e),
        }
        if drawn.elapsed() >= Duration::from_millis(100) {
            drawn = Instant::now();
            let rejected = link.rejected();
            screen
                .0
                .draw(|f| view::draw(f, &st, &title, rejected))
                .map_err(|e| CliError {
                    kind: "io",
                    message: format!("the terminal: {e}"),
                    code: EXIT_OTHER,
                })?;
        }
    }
}

/// What a key's request did, once acknowledged.
fn done(st: &State, msg: Message, what: &str) -> String {
    let s = &st.shown;
    match (msg, st.zero) {
        (Message::Zero, Some(z)) => format!("zero: done, at {}", s.with_unit(z.zero_n)),
        (Message::Tare, Some(z)) => format!("tare: done, {}", s.with_unit(z.tare_n)),
        _ => format!("{what}: done"),
    }
}
