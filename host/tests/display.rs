//! The live display as a person uses it: `elastica monitor` in a real
//! terminal (tmux: keys sent, the screen captured) against the virtual
//! instrument on the test-driven clock. The digits match the truth, `z`
//! zeroes, `t` tares to 0, `q` leaves the terminal as it was.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::Clocked;
use std::process::Command;
use std::time::{Duration, Instant};

/// A tmux session of its own, killed when dropped.
struct Tmux(String);

impl Tmux {
    fn start(cols: u16, rows: u16) -> Tmux {
        let name = format!("elastica-display-{}", std::process::id());
        let ok = Command::new("tmux")
            .args([
                "new-session",
                "-d",
                "-s",
                &name,
                "-x",
                &cols.to_string(),
                "-y",
                &rows.to_string(),
            ])
            .args(["bash", "--norc", "--noprofile"])
            .env("TERM", "xterm-256color")
            .status()
            .expect("tmux is installed (apt-get install tmux; .ci/run does)");
        assert!(ok.success());
        Tmux(name)
    }

    fn keys(&self, keys: &[&str]) {
        let ok = Command::new("tmux")
            .args(["send-keys", "-t", &self.0])
            .args(keys)
            .status()
            .unwrap();
        assert!(ok.success());
    }

    fn screen(&self) -> String {
        let o = Command::new("tmux")
            .args(["capture-pane", "-p", "-t", &self.0])
            .output()
            .unwrap();
        String::from_utf8_lossy(&o.stdout).to_string()
    }

    /// The screen once `ok` holds of it (a guard of 20 s against a hang:
    /// the display redraws every 100 ms).
    fn until(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let s = self.screen();
            if ok(&s) {
                return s;
            }
            assert!(t0.elapsed() < Duration::from_secs(20), "never {what}:\n{s}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["kill-session", "-t", &self.0])
            .status();
    }
}

/// The number before ` g` in the weight line (`gross 612 g  stable ...`).
fn grams(screen: &str, word: &str) -> f64 {
    let line = screen
        .lines()
        .find(|l| l.contains(&format!("{word} ")) && l.contains(" sigma "))
        .unwrap_or_else(|| panic!("no weight line: {screen}"));
    let after = line.split(&format!("{word} ")).nth(1).unwrap();
    after.split(" g").next().unwrap().trim().parse().unwrap()
}

#[test]
fn the_live_display_weighs_zeroes_tares_and_leaves_the_terminal_as_it_was() {
    // weight-sequence: the 6 N pan (611.83 g), 0.2 N placed at 2 s.
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let tmux = Tmux::start(100, 40);
    let bin = env!("CARGO_BIN_EXE_elastica");
    tmux.keys(&[
        &format!("echo BEFORE; {bin} monitor --port {}", dev.port),
        "Enter",
    ]);
    dev.wait_request(elastica_proto::kind::STREAM_START);
    let mut t = 0.0;
    while t < 1.5 {
        t += 0.05;
        dev.run_to(t);
    }
    let s = tmux.until("stable on the empty pan", |s| s.contains("stable  sigma"));
    // The digits are the truth rounded to d = 1 g (sigma 0.35 g).
    let pan_g = 6.0 / elastica_proto::unit::STANDARD_GRAVITY_MPS2 * 1000.0;
    let shown = grams(&s, "gross");
    assert!(
        (shown - pan_g).abs() <= 0.5 + 3.0 * 0.35,
        "{shown} g against {pan_g} g:\n{s}"
    );
    assert!(
        s.contains("gross 612 g of Max 1224 g"),
        "the range bar:\n{s}"
    );
    assert!(
        s.contains("status: stable: read it"),
        "the status, once:\n{s}"
    );
    assert!(
        s.contains("readings/s, 0 dropped"),
        "the link's health:\n{s}"
    );
    assert!(
        s.contains("held ") && s.contains(" of 2.00 N"),
        "the guidance:\n{s}"
    );
    // z: zeroed, and said so.
    tmux.keys(&["z"]);
    tmux.until("zeroed", |s| s.contains("zero: done, at 612 g"));
    // 0.2 N (20.39 g) placed at 2 s: t tares it and the net reads 0.
    while t < 3.0 {
        t += 0.05;
        dev.run_to(t);
    }
    let s = tmux.until("stable with 20 g", |s| s.contains("gross 20 g  stable"));
    assert!(!s.contains("tare: done"));
    tmux.keys(&["t"]);
    tmux.until("tared", |s| s.contains("tare: done, 20 g"));
    while t < 3.6 {
        t += 0.05;
        dev.run_to(t);
    }
    let s = tmux.until("the net at 0", |s| s.contains("net 0 g  stable"));
    assert!(s.contains("tare 20 g  zero 612 g"), "{s}");
    // A key it does not know is answered, not ignored.
    tmux.keys(&["x"]);
    tmux.until("the unknown key answered", |s| {
        s.contains("'x' is no key here: ? for help")
    });
    // q: the terminal as it was, the line before the display still there.
    tmux.keys(&["q"]);
    let s = tmux.until("the display gone", |s| !s.contains("readings/s"));
    assert!(s.contains("\nBEFORE\n"), "{s}");
    assert!(!s.contains('█') && !s.contains("elastica monitor  "), "{s}");
}
