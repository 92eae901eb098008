//! No client can hang the gateway, and a gateway that stops cannot hang
//! its clients: half-open HTTP connections and bodies that never come are
//! closed (the idle limit shortened here by a test tap), MT-SICS
//! connections are tasks and not threads, at most 32 served at once, and
//! a stopped gateway is an error with a sentence (exit 4), never a wait.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::result_large_err
)]

mod common;
use common::gateway::{Gateway, serve, serve_with};
use common::{Clocked, bin, run_clock, signal, text, wait_at_most};
use elastica_proto::kind;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::Duration;

fn addr(g: &Gateway) -> String {
    g.http.trim_start_matches("http://").to_string()
}

/// Whether the peer closed `c` (EOF or reset), waiting at most 30 s.
fn closed(c: &mut TcpStream) -> bool {
    c.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let mut b = [0u8; 64];
    loop {
        match c.read(&mut b) {
            Ok(0) => return true,
            // A reply (a 408, say) before the close.
            Ok(_) => continue,
            Err(e) => return e.kind() != std::io::ErrorKind::WouldBlock,
        }
    }
}

#[test]
fn half_open_connections_end_and_the_gateway_stays_reachable() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let (g, _) = serve_with(&dev.port, &["--idle-s", "1"]);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    // More silent connections than the gateway serves at once.
    let mut held: Vec<TcpStream> = (0..200)
        .map(|_| TcpStream::connect(addr(&g)).unwrap())
        .collect();
    // A zero whose body never comes (2 of 10 bytes).
    let mut partial = TcpStream::connect(addr(&g)).unwrap();
    write!(
        partial,
        "POST /api/zero HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: 10\r\n\r\n{{}}",
        addr(&g)
    )
    .unwrap();
    // A client still gets its answer (the silent ones make way).
    let r = ureq::get(&format!("{}/api/reading", g.http))
        .timeout(Duration::from_secs(60))
        .call()
        .unwrap();
    assert_eq!(r.status(), 200);
    for c in &mut held {
        assert!(closed(c), "a silent connection held open");
    }
    assert!(closed(&mut partial), "a body that never came held open");
    // And the zero was not done.
    let st: serde_json::Value = g.json("/api/status");
    assert_eq!(st["zero"]["zero_n"], 0.0, "{st}");
}

/// The gateway's thread count.
fn threads(pid: u32) -> usize {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("Threads:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap()
}

fn ask(c: &mut TcpStream, line: &str) -> String {
    c.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    c.write_all(format!("{line}\r\n").as_bytes()).unwrap();
    let mut r = BufReader::new(c.try_clone().unwrap());
    let mut reply = String::new();
    r.read_line(&mut reply).unwrap();
    reply.trim_end().to_string()
}

#[test]
fn mt_sics_connections_are_tasks_not_threads() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    // One dialogue first: the runtime's threads (its workers, the one a
    // blocking request hands its worker's tasks to) are all there by then.
    let mut first = TcpStream::connect(&g.sics).unwrap();
    assert_eq!(ask(&mut first, "SI"), "S S        612 g");
    let before = threads(g.pid());
    let mut idle: Vec<TcpStream> = (0..150)
        .map(|_| TcpStream::connect(&g.sics).unwrap())
        .collect();
    // The first are served at once.
    assert_eq!(ask(&mut idle[0], "SI"), "S S        612 g");
    let during = threads(g.pid());
    assert!(
        during <= before + 4,
        "{during} threads with 150 connections, {before} before"
    );
    // Those beyond the limit wait their turn, and are served once the
    // first close.
    let mut last = idle.pop().unwrap();
    idle.clear();
    drop(first);
    assert_eq!(ask(&mut last, "SI"), "S S        612 g");
}

#[test]
fn a_stopped_gateway_is_an_error_with_a_sentence_not_a_wait() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    signal(g.pid(), "-STOP");
    let port = dev.port.clone();
    let clients: Vec<_> = [
        vec!["status", "--port", &port],
        vec!["config", "get", "--port", &port, "scale_interval_n"],
        vec!["sics", "--port", &port, "SI", "--timeout-s", "2"],
    ]
    .into_iter()
    .map(|args| bin().args(&args).spawn_output())
    .collect();
    for c in clients {
        let o = wait_at_most(c, Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(4), "{}", text(&o));
        let t = text(&o);
        assert!(
            t.contains("did not answer") || t.contains("no reply"),
            "{t}"
        );
    }
    signal(g.pid(), "-CONT");
}

/// A child whose output is captured.
trait SpawnOutput {
    fn spawn_output(&mut self) -> std::process::Child;
}

impl SpawnOutput for std::process::Command {
    fn spawn_output(&mut self) -> std::process::Child {
        self.stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    }
}
