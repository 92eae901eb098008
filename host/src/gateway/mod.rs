//! `elastica serve`: the gateway. It holds the instrument's serial port
//! alone (its [`instrument`] thread) and shares the instrument with many
//! clients on the loopback: the binary protocol relayed frame by frame,
//! so that every `elastica` command works through it ([`wire`] is the
//! client's end, found by [`registry`]), a JSON API with a live stream
//! ([`http`], axum on tokio), and MT-SICS over TCP ([`sics_tcp`], proto's
//! dialogue per connection). It sits above `proto` and the host's `Link`,
//! beside the other commands; the firmware knows nothing of it.

pub mod access;
pub mod clock;
pub mod conn;
pub mod http;
pub mod instrument;
pub mod registry;
pub mod sics_tcp;
pub mod wire;

use crate::cli::ServeArgs;
use crate::error::{CliError, EXIT_INVALID, EXIT_OTHER};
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
        .timeout(wire::REPLY_DEADLINE)
        .call()
        .map_err(|e| gone(e.to_string()))?
        .into_json()
        .map_err(|e| gone(e.to_string()))?;
    v["sics"]
        .as_str()
        .map(String::from)
        .ok_or_else(|| gone("no MT-SICS address in its status".into()))
}

/// `n` random bytes.
fn random<const N: usize>() -> Result<[u8; N], CliError> {
    let mut b = [0u8; N];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut b))
        .map_err(|e| CliError::invalid(format!("no randomness for a token: {e}")))?;
    Ok(b)
}

/// The tokens of the `--listen` address: the `--token-file`'s, or one
/// random token of 128 bits for each role.
fn tokens(a: &ServeArgs) -> Result<access::Tokens, CliError> {
    match &a.token_file {
        Some(f) => {
            let t = std::fs::read_to_string(f)
                .map_err(|e| CliError::invalid(format!("cannot read {}: {e}", f.display())))?;
            access::Tokens::parse(&t)
                .map_err(|e| CliError::invalid(format!("{}: {e}", f.display())))
        }
        None => Ok(access::Tokens::generated(&random::<48>()?)),
    }
}

/// `elastica serve`.
pub fn serve(a: &ServeArgs) -> Result<Report, CliError> {
    for addr in [&a.http, &a.sics] {
        let ip = addr.ip();
        if !ip.is_loopback() {
            return Err(CliError {
                kind: "invalid_input",
                message: format!(
                    "{addr}: --http and --sics serve the loopback only (127.0.0.1 or ::1); for other machines give --listen ADDR:PORT, whose every request needs a token (MT-SICS has no authentication: it stays on the loopback)"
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
    if a.port.via.is_some() || a.port.port.is_empty() {
        return Err(CliError::invalid(
            "the gateway holds a serial port itself: give --port PATH, not --via",
        ));
    }
    let http = std::net::TcpListener::bind(a.http)
        .map_err(|e| io(&format!("cannot listen on {}", a.http), e))?;
    let sics = std::net::TcpListener::bind(a.sics)
        .map_err(|e| io(&format!("cannot listen on {}", a.sics), e))?;
    // Beyond the loopback: the tokens every request there needs.
    let remote = match a.listen {
        Some(addr) => {
            let l = std::net::TcpListener::bind(addr)
                .map_err(|e| io(&format!("cannot listen on {addr}"), e))?;
            Some((l, tokens(a)?))
        }
        None => None,
    };
    let clock = if a.clock_stdin {
        clock::Clock::from_stdin()
    } else {
        clock::Clock::wall()
    };
    let inst = instrument::Instrument::start(&a.port.port, a.port.baud, a.rate, clock)?;
    let http_addr = http.local_addr().map_err(|e| io("http", e))?;
    let sics_addr = sics.local_addr().map_err(|e| io("sics", e))?;
    let url = format!("http://{http_addr}");
    let secret = wire::to_hex(&random::<16>()?);
    let _entry = registry::register(&a.port.port, &url, &sics_addr.to_string(), &secret);
    // Written so that a closed stdout does not stop the gateway.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "http: {url}");
    let _ = writeln!(out, "sics: {sics_addr}");
    if let Some((l, t)) = &remote {
        let at = l.local_addr().map_err(|e| io("listen", e))?;
        let _ = writeln!(out, "listen: http://{at}");
        if a.token_file.is_none() {
            for (role, token) in t.each() {
                let label = match role {
                    access::Role::Configure => "token".to_string(),
                    r => format!("token-{}", r.name()),
                };
                let _ = writeln!(out, "{label}: {token}");
            }
        }
    }
    let _ = out.flush();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| io("the runtime", e))?;
    let public_read = a.public_read;
    let names = a.server_name.clone();
    let idle = a
        .idle_s
        .map_or(conn::IDLE, std::time::Duration::from_secs_f64);
    rt.block_on(async move {
        sics.set_nonblocking(true).map_err(|e| io("sics", e))?;
        let s = tokio::net::TcpListener::from_std(sics).map_err(|e| io("sics", e))?;
        tokio::spawn(sics_tcp::serve(s, inst.clone()));
        if let Some((l, tokens)) = remote {
            let port = l.local_addr().map_err(|e| io("listen", e))?.port();
            l.set_nonblocking(true).map_err(|e| io("listen", e))?;
            let l = tokio::net::TcpListener::from_std(l).map_err(|e| io("listen", e))?;
            let rules = access::Access {
                port,
                names,
                audience: access::Audience::Remote {
                    tokens,
                    public_read,
                },
            };
            let r = http::router(inst.clone(), rules, sics_addr);
            tokio::spawn(async move { axum::serve(conn::Guarded::new(l, idle), r).await });
        }
        http.set_nonblocking(true).map_err(|e| io("http", e))?;
        let l = tokio::net::TcpListener::from_std(http).map_err(|e| io("http", e))?;
        let rules = access::Access::local(http_addr.port(), secret);
        axum::serve(
            conn::Guarded::new(l, idle),
            http::router(inst, rules, sics_addr),
        )
        .await
        .map_err(|e| io("http", e))
    })?;
    Ok(Report::default())
}
