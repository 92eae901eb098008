//! A gateway (`elastica serve`) for the tests, on a clock of theirs.
#![allow(clippy::result_large_err)]

use super::bin;
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Stdio};

/// A gateway on `port`, and the addresses it printed; its clock (by
/// which a reading is fresh) is the test's, standing at 0 until
/// [`Gateway::clock_to`].
pub struct Gateway {
    child: Child,
    /// Its HTTP URL.
    pub http: String,
    /// Its MT-SICS address.
    pub sics: String,
    stdin: std::process::ChildStdin,
    out: BufReader<std::process::ChildStdout>,
}

impl Drop for Gateway {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Gateway {
    /// Sets the gateway's clock to `t_s` (s) and returns once it is there.
    pub fn clock_to(&mut self, t_s: f64) {
        writeln!(self.stdin, "to {t_s}").unwrap();
        self.stdin.flush().unwrap();
        self.wait_line("clock ");
    }

    /// Returns once the gateway has said a line starting with `what` (its
    /// test tap: `subscribed frames` when a client's stream begins).
    pub fn wait_line(&mut self, what: &str) {
        let mut l = String::new();
        while !l.starts_with(what) {
            l.clear();
            assert!(self.out.read_line(&mut l).unwrap() > 0, "the gateway ended");
        }
    }

    /// Its process id (to stop and continue it).
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// `GET path` (`/api/status`) as JSON; it must answer 200.
    pub fn json(&self, path: &str) -> serde_json::Value {
        ureq::get(&format!("{}{path}", self.http))
            .call()
            .unwrap()
            .into_json()
            .unwrap()
    }

    /// The relay's secret, from the gateway's registry entry.
    pub fn secret(&self) -> String {
        elastica_host::gateway::registry::secret_for(&self.http).expect("a registry entry")
    }
}

pub fn serve(port: &str) -> Gateway {
    serve_with(port, &[]).0
}

/// A gateway with more arguments, and the lines it printed after its two
/// addresses (the `--listen` address and its tokens: configure, operate,
/// read).
pub fn serve_with(port: &str, more: &[&str]) -> (Gateway, Vec<String>) {
    let mut child = bin()
        .args([
            "serve",
            "--port",
            port,
            "--http",
            "127.0.0.1:0",
            "--sics",
            "127.0.0.1:0",
            "--clock-stdin",
        ])
        .args(more)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdin = child.stdin.take().unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = |prefix: &str| {
        let mut l = String::new();
        out.read_line(&mut l).unwrap();
        l.trim()
            .strip_prefix(prefix)
            .unwrap_or_else(|| panic!("{l:?}"))
            .to_string()
    };
    let http = line("http: ");
    let sics = line("sics: ");
    let extra = if more.contains(&"--listen") {
        vec![
            line("listen: "),
            line("token: "),
            line("token-operate: "),
            line("token-read: "),
        ]
    } else {
        vec![]
    };
    (
        Gateway {
            child,
            http,
            sics,
            stdin,
            out,
        },
        extra,
    )
}

/// A POST of JSON, as a script (not a web page) sends it.
pub fn post_json(url: &str) -> Result<ureq::Response, ureq::Error> {
    ureq::post(url)
        .set("content-type", "application/json")
        .send_string("{}")
}

/// A PUT of JSON.
pub fn put_json(url: &str, body: &str) -> Result<ureq::Response, ureq::Error> {
    ureq::put(url)
        .set("content-type", "application/json")
        .send_string(body)
}

/// The HTTP status of a reply.
pub fn status(r: Result<ureq::Response, ureq::Error>) -> u16 {
    match r {
        Ok(r) => r.status(),
        Err(ureq::Error::Status(c, _)) => c,
        Err(e) => panic!("{e}"),
    }
}
