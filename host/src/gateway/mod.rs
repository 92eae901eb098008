//! `elastica serve`: the gateway. It holds the instrument's serial port
//! alone (its [`instrument`] thread) and shares the instrument with many
//! clients on the loopback: the binary protocol relayed frame by frame,
//! so that every `elastica` command works through it ([`wire`] is the
//! client's end, found by [`registry`]), a JSON API with a live stream
//! ([`http`], axum on tokio), and MT-SICS over TCP ([`sics_tcp`], proto's
//! dialogue per connection). It sits above `proto` and the host's `Link`,
//! beside the other commands; the firmware knows nothing of it.

pub mod http;
pub mod instrument;
pub mod registry;
pub mod sics_tcp;
pub mod wire;

use crate::cli::ServeArgs;
use crate::error::{CliError, EXIT_INVALID, EXIT_OTHER};
use crate::link::Link;
use crate::output::Report;
use std::io::Write;

/// The MT-SICS address of the gateway at `url` (its `/api/status` says).
pub fn sics_address(url: &str) -> Result<String, CliError> {
    let gone = |e: String| CliError {
        kind: "io",
        message: format!("the gateway at {url}: {e}"),
        code: crate::error::EXIT_DEVICE,
    };
    let v: serde_json::Value = ureq::get(&format!("{}/api/status", url.trim_end_matches('/')))
        .call()
        .map_err(|e| gone(e.to_string()))?
        .into_json()
        .map_err(|e| gone(e.to_string()))?;
    v["sics"]
        .as_str()
        .map(String::from)
        .ok_or_else(|| gone("no MT-SICS address in its status".into()))
}

/// The token of the `--listen` address: the `--token-file`'s first line,
/// or 128 random bits in hexadecimal.
fn token(a: &ServeArgs) -> Result<String, CliError> {
    if let Some(f) = &a.token_file {
        let t = std::fs::read_to_string(f)
            .map_err(|e| CliError::invalid(format!("cannot read {}: {e}", f.display())))?;
        let t = t.lines().next().unwrap_or("").trim().to_string();
        if t.len() < 16 {
            return Err(CliError::invalid(format!(
                "{}: a token of at least 16 characters on its first line",
                f.display()
            )));
        }
        return Ok(t);
    }
    let mut b = [0u8; 16];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut b))
        .map_err(|e| CliError::invalid(format!("no randomness for a token: {e}")))?;
    Ok(wire::to_hex(&b))
}

/// `elastica serve`.
pub fn serve(a: &ServeArgs) -> Result<Report, CliError> {
    for addr in [&a.http, &a.sics] {
        let ip = addr.ip();
        if !ip.is_loopback() {
            return Err(CliError {
                kind: "invalid_input",
                message: format!(
                    "{addr}: --http and --sics serve the loopback only (127.0.0.1 or ::1); for other machines give --listen ADDR:PORT, whose every request needs the token printed at start"
                ),
                code: EXIT_INVALID,
            });
        }
    }
    let io = |what: &str, e: std::io::Error| CliError {
        kind: "io",
        message: format!("{what}: {e}"),
        code: EXIT_OTHER,
    };
    let http = std::net::TcpListener::bind(a.http)
        .map_err(|e| io(&format!("cannot listen on {}", a.http), e))?;
    let sics = std::net::TcpListener::bind(a.sics)
        .map_err(|e| io(&format!("cannot listen on {}", a.sics), e))?;
    if a.port.via.is_some() || a.port.port.is_empty() {
        return Err(CliError::invalid(
            "the gateway holds a serial port itself: give --port PATH, not --via",
        ));
    }
    // Beyond the loopback: the token every request there needs.
    let remote = match a.listen {
        Some(addr) => {
            let l = std::net::TcpListener::bind(addr)
                .map_err(|e| io(&format!("cannot listen on {addr}"), e))?;
            Some((l, token(a)?))
        }
        None => None,
    };
    let link = Link::open_at(&a.port.port, a.port.baud)?;
    let inst = instrument::Instrument::start(link, a.rate)?;
    let http_addr = http.local_addr().map_err(|e| io("http", e))?;
    let sics_addr = sics.local_addr().map_err(|e| io("sics", e))?;
    let url = format!("http://{http_addr}");
    let _entry = registry::register(&a.port.port, &url, &sics_addr.to_string());
    // Written so that a closed stdout does not stop the gateway.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "http: {url}");
    let _ = writeln!(out, "sics: {sics_addr}");
    if let Some((l, t)) = &remote {
        let at = l.local_addr().map_err(|e| io("listen", e))?;
        let _ = writeln!(out, "listen: http://{at}");
        if a.token_file.is_none() {
            let _ = writeln!(out, "token: {t}");
        }
    }
    let _ = out.flush();
    let i = inst.clone();
    std::thread::spawn(move || sics_tcp::serve(sics, i));
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| io("the runtime", e))?;
    let public_read = a.public_read;
    rt.block_on(async move {
        if let Some((l, token)) = remote {
            l.set_nonblocking(true).map_err(|e| io("listen", e))?;
            let l = tokio::net::TcpListener::from_std(l).map_err(|e| io("listen", e))?;
            let r = http::router(
                inst.clone(),
                Some(http::Auth { token, public_read }),
                sics_addr,
            );
            tokio::spawn(async move { axum::serve(l, r).await });
        }
        http.set_nonblocking(true).map_err(|e| io("http", e))?;
        let l = tokio::net::TcpListener::from_std(http).map_err(|e| io("http", e))?;
        axum::serve(l, http::router(inst, None, sics_addr))
            .await
            .map_err(|e| io("http", e))
    })?;
    Ok(Report::default())
}
