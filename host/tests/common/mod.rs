//! What the pty tests share: the binary, a virtual instrument, JSON.
#![allow(dead_code)]

pub mod gateway;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

/// The `elastica` binary.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_elastica"))
}

/// Runs `elastica ARGS` to its end.
pub fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().unwrap()
}

/// A command's stdout and stderr, one after the other.
pub fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Starts a virtual instrument and returns it with its port path.
pub fn device(args: &[&str]) -> (Child, String) {
    let mut child = bin()
        .arg("sim-device")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let port = line
        .trim()
        .strip_prefix("port: ")
        .unwrap_or_else(|| panic!("first line was {line:?}"))
        .to_string();
    (child, port)
}

/// A number of the JSON object on the last line of `text`.
pub fn json_num(text: &str, key: &str) -> f64 {
    let last = text.lines().last().unwrap_or("");
    let v: serde_json::Value =
        serde_json::from_str(last).unwrap_or_else(|e| panic!("not JSON ({e}): {last}"));
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number {key} in {last}"))
}

/// Kills the child when dropped.
pub struct Kill(pub Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A virtual instrument whose simulated time the test drives
/// (`sim-device --clock-stdin`): it stands still until [`Clocked::run_to`],
/// so a test meets a scenario's window exactly, however loaded the
/// machine, and never sleeps for it.
pub struct Clocked {
    child: Child,
    stdin: std::process::ChildStdin,
    stdout: BufReader<std::process::ChildStdout>,
    /// The binary requests the device has said it took (`request 0xKK`),
    /// not yet waited for.
    requests: Vec<u8>,
    /// The client's end of the pty.
    pub port: String,
    /// Where simulated time stands (s).
    now_s: f64,
}

impl Clocked {
    /// Starts one, standing still at 0 s.
    pub fn start(args: &[&str]) -> Clocked {
        Clocked::spawn(args, Stdio::null())
    }

    /// Starts one, standing still at 0 s, with its stderr (its warnings).
    pub fn start_with_stderr(args: &[&str]) -> (Clocked, std::process::ChildStderr) {
        let mut dev = Clocked::spawn(args, Stdio::piped());
        let err = dev.child.stderr.take().expect("stderr piped");
        (dev, err)
    }

    fn spawn(args: &[&str], stderr: Stdio) -> Clocked {
        let mut child = bin()
            .arg("sim-device")
            .arg("--clock-stdin")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let port = line
            .trim()
            .strip_prefix("port: ")
            .unwrap_or_else(|| panic!("first line was {line:?}"))
            .to_string();
        Clocked {
            child,
            stdin,
            stdout,
            requests: Vec::new(),
            port,
            now_s: 0.0,
        }
    }

    /// Where simulated time stands (s): after [`Clocked::client`] it is
    /// as far as the client needed.
    pub fn now(&self) -> f64 {
        self.now_s
    }

    /// Runs simulated time to `t_s` (s) and returns once the device
    /// stands there.
    pub fn run_to(&mut self, t_s: f64) {
        use std::io::Write;
        writeln!(self.stdin, "to {t_s}").unwrap();
        self.stdin.flush().unwrap();
        while self.next_line() != Some(0) {}
        self.now_s = self.now_s.max(t_s);
    }

    /// The device's next line: `Some(0)` for its clock standing, the kind
    /// of a request it took (kept for [`Clocked::wait_request`]).
    fn next_line(&mut self) -> Option<u8> {
        let mut line = String::new();
        assert!(
            self.stdout.read_line(&mut line).unwrap() > 0,
            "the device ended"
        );
        if line.starts_with("clock ") {
            return Some(0);
        }
        let kind = line
            .trim()
            .strip_prefix("request 0x")
            .and_then(|k| u8::from_str_radix(k, 16).ok())?;
        self.requests.push(kind);
        None
    }

    /// Returns once the device has taken a binary request of `kind`
    /// (its clock standing meanwhile).
    pub fn wait_request(&mut self, kind: u8) {
        loop {
            if let Some(i) = self.requests.iter().position(|&k| k == kind) {
                self.requests.drain(..=i);
                return;
            }
            self.next_line();
        }
    }

    /// Hands the device back to the wall clock.
    pub fn free(&mut self) {
        use std::io::Write;
        writeln!(self.stdin, "free").unwrap();
        self.stdin.flush().unwrap();
    }

    /// Its process id (to stop and continue it).
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Stops it (as a pulled plug: killed).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Clocked {
    fn drop(&mut self) {
        self.kill();
    }
}

impl Clocked {
    /// Runs simulated time on in steps of `step_s` while `client` runs
    /// (up to `until_s`): what a streaming client needs once it has said it
    /// streams ([`wait_for_line`]), the readings then all taken at known
    /// simulated times. Whether the client ended.
    pub fn run_while(
        &mut self,
        client: &mut Child,
        from_s: f64,
        step_s: f64,
        until_s: f64,
    ) -> bool {
        let mut t = from_s;
        while t < until_s {
            if client.try_wait().unwrap().is_some() {
                return true;
            }
            t += step_s;
            self.run_to(t);
        }
        client.try_wait().unwrap().is_some()
    }
}

/// Reads `from` line by line until one contains `what`; every line read,
/// joined. Panics if `from` ends first.
pub fn wait_for_line(from: &mut impl BufRead, what: &str) -> String {
    let mut all = String::new();
    loop {
        let mut line = String::new();
        assert!(
            from.read_line(&mut line).unwrap() > 0,
            "ended before {what:?}: {all}"
        );
        all.push_str(&line);
        if line.contains(what) {
            return all;
        }
    }
}

/// The lines `child` prints on stdout, as they come, on a channel (read
/// by a thread of their own to the end).
pub fn lines_of(child: &mut Child) -> std::sync::mpsc::Receiver<String> {
    let out = child.stdout.take().expect("stdout piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    rx
}

impl Clocked {
    /// Runs the clock on in 10 ms steps until `n` lines have come on
    /// `lines` (a streaming client's: its readings at known simulated
    /// times); panics if `client` ends first.
    pub fn run_until_lines(
        &mut self,
        lines: &std::sync::mpsc::Receiver<String>,
        n: usize,
        client: &mut Child,
    ) {
        let mut seen = 0;
        while seen < n {
            while lines.try_recv().is_ok() {
                seen += 1;
            }
            if seen >= n {
                break;
            }
            assert!(client.try_wait().unwrap().is_none(), "the client ended");
            let t = self.now() + 0.01;
            self.run_to(t);
        }
    }
}

impl Clocked {
    /// `config get KEY --json` on the device (its clock running while it
    /// asks): the value.
    pub fn config_value(&mut self, key: &str) -> f64 {
        let port = self.port.clone();
        let o = self.during(&["config", "get", "--port", &port, key, "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        json_num(&String::from_utf8_lossy(&o.stdout), "value")
    }
}

/// Runs the device's clock on from where it stands to `to_s` (s) in 50 ms
/// steps.
pub fn run_clock(dev: &mut Clocked, to_s: f64) {
    let mut t = dev.now();
    while t < to_s {
        t += 0.05;
        dev.run_to(t);
    }
}

/// Sends `sig` (`-STOP`, `-CONT`) to the process `pid`.
pub fn signal(pid: u32, sig: &str) {
    let ok = std::process::Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} {pid}");
}

/// Waits for `child` to end, at most `limit` (a guard against a hang, not
/// a timing the test relies on).
pub fn wait_at_most(child: Child, limit: std::time::Duration) -> std::process::Output {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("still running after {limit:?}: it hangs"))
        .unwrap()
}

impl Clocked {
    /// Runs `elastica ARGS`, a command that reads the stream (`status`,
    /// `monitor`), against the device standing at `from_s`: once the
    /// device has taken its StreamStart, simulated time runs on in steps of
    /// `step_s` until the command ends (at most 300 s on), so its readings
    /// are the scenario's from `from_s` on, however slow the machine. Its
    /// output.
    pub fn client(&mut self, args: &[&str], from_s: f64, step_s: f64) -> std::process::Output {
        self.run_command(args, Some(from_s), step_s)
    }

    /// Runs `elastica ARGS` while the clock runs on from where it stands
    /// in 50 ms steps, at most 300 s on (a command whose requests, through a
    /// gateway, need the device's time to move; no StreamStart awaited).
    pub fn during(&mut self, args: &[&str]) -> std::process::Output {
        self.run_command(args, None, 0.05)
    }

    /// `client` (awaiting the command's StreamStart, then from `from_s`)
    /// or `during` (from now).
    fn run_command(
        &mut self,
        args: &[&str],
        from_s: Option<f64>,
        step_s: f64,
    ) -> std::process::Output {
        let mut child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Its output read as it comes: a client that prints a lot would
        // otherwise stop on a full pipe, and stop reading its port.
        let read = |r: Option<Box<dyn std::io::Read + Send>>| {
            std::thread::spawn(move || {
                let mut v = Vec::new();
                if let Some(mut r) = r {
                    let _ = r.read_to_end(&mut v);
                }
                v
            })
        };
        let out = read(child.stdout.take().map(|o| Box::new(o) as _));
        let err = read(child.stderr.take().map(|e| Box::new(e) as _));
        let from_s = match from_s {
            Some(t) => {
                self.wait_request(elastica_proto::kind::STREAM_START);
                t
            }
            None => self.now(),
        };
        // However slowly a busy machine runs the client, the device's
        // time waits for it only so far: 300 s on (a guard against a hang;
        // the clients here end within seconds of simulated time).
        let ended = self.run_while(&mut child, from_s, step_s, from_s + 300.0);
        if !ended {
            let _ = child.kill();
        }
        let status = child.wait().unwrap();
        let o = std::process::Output {
            status,
            stdout: out.join().unwrap(),
            stderr: err.join().unwrap(),
        };
        assert!(
            ended,
            "{args:?} still runs 300 s on: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        o
    }
}
