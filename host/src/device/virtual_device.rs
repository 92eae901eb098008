//! Runs the firmware application on simulator samples and moves bytes
//! between it and a pty master. IO only: the instrument is the firmware's
//! `App`, the sensors the simulator's (through the firmware's `sim_source`,
//! as on the emulated board).

use super::flash::{FileFlash, SECTOR};
use super::line_noise::LineNoise;
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::pipeline::Config;
use elastica_firmware::sim_source::{config_for, raw_sample};
use elastica_firmware::storage::Store;
use elastica_firmware::tx_queue::TxQueue;
use elastica_sim::{Simulator, scenario};
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// What to run.
#[derive(Debug, Clone)]
pub struct DeviceOptions {
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Simulated seconds per wall-clock second.
    pub speed: f64,
    /// Stop after this many simulated seconds (none: run forever).
    pub stop_after_s: Option<f64>,
    /// Test tap: a fault on the measurement stream every this many
    /// simulated seconds (none: a clean line).
    pub line_noise_every_s: Option<f64>,
    /// The simulated scale's parameters (none: the scenario's own).
    pub params: Option<elastica_sim::SimParams>,
    /// Whose clock the simulated time follows.
    pub clock: Clock,
}

/// Whose clock the simulated time follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// The wall clock, times `speed`.
    Wall,
    /// The controlling process's: simulated time stands still until a
    /// line `to T` on stdin, then runs as fast as it can to T simulated
    /// seconds, prints `clock T` on stdout and stands still there again
    /// (requests are answered meanwhile, at that time); `free` hands it
    /// back to the wall clock. What a test drives, so that it meets a
    /// scenario's window exactly, however loaded the machine.
    Stdin,
}

/// Where the simulated time goes next.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pace {
    /// Paced to the wall clock from `start`, simulated `from_s` then.
    Wall { start: Instant, from_s: f64 },
    /// As fast as it can up to this simulated time (s).
    Until(f64),
    /// Standing still.
    Held,
}

/// A line of the stdin clock: `to T` or `free`.
fn clock_line(line: &str) -> Option<Result<f64, ()>> {
    let line = line.trim();
    if line == "free" {
        return Some(Err(()));
    }
    let t: f64 = line.strip_prefix("to ")?.trim().parse().ok()?;
    (t.is_finite() && t >= 0.0).then_some(Ok(t))
}

/// The stdin clock's requests, read on their own thread.
fn stdin_clock() -> std::sync::mpsc::Receiver<Result<f64, ()>> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::stdin().lines() {
            let Ok(line) = line else { break };
            match clock_line(&line) {
                Some(r) => {
                    if tx.send(r).is_err() {
                        break;
                    }
                }
                None => eprintln!("clock: {line:?} is neither `to T` (seconds) nor `free`"),
            }
        }
    });
    rx
}

/// A pty pair: the device's end and the path a client opens.
pub struct Pty {
    /// The device's end.
    pub master: TTYPort,
    /// Held open so the pty stays up while no client is connected.
    pub slave: TTYPort,
    /// Path of the client's end (`/dev/pts/N`).
    pub path: String,
}

/// Opens a pseudo-terminal.
pub fn open_pty() -> Result<Pty, String> {
    let (master, slave) =
        TTYPort::pair().map_err(|e| format!("cannot open a pseudo-terminal: {e}"))?;
    let path = slave.name().ok_or("the pseudo-terminal has no name")?;
    Ok(Pty {
        master,
        slave,
        path,
    })
}

/// Bytes waiting for the pty (a UART's FIFO and more): a reply or reading
/// that does not fit is dropped whole and counted (LinkStats `dropped`),
/// never cut.
const TX_QUEUE: usize = 16 * 1024;

/// Queues one call's output whole, or drops it and counts it.
fn queue<F: embedded_storage::nor_flash::NorFlash>(
    q: &mut TxQueue<TX_QUEUE>,
    app: &mut App<F>,
    bytes: &[u8],
) {
    if !bytes.is_empty() && !q.push(bytes) {
        app.note_dropped();
    }
}

/// Hands the pty as many queued bytes as it takes now (it never blocks).
fn drain(q: &mut TxQueue<TX_QUEUE>, master: &mut TTYPort) {
    while !q.is_empty() {
        match master.write(q.front()) {
            Ok(n) if n > 0 => q.consume(n),
            _ => break,
        }
    }
}

/// Bytes from the host into the application, its replies queued. With
/// the stdin clock, `tap` (a decoder of its own) says each binary request
/// on stdout as `request 0xKK` when the application takes it, so that the
/// test driving the clock knows when a client has asked (e.g. started its
/// stream) before it lets time run.
fn serve<F: embedded_storage::nor_flash::NorFlash>(
    master: &mut TTYPort,
    app: &mut App<F>,
    out: &mut TxQueue<TX_QUEUE>,
    now_ms: u32,
    (rx, tx): (&mut [u8], &mut [u8]),
    tap: &mut Option<elastica_proto::Decoder>,
) {
    if master.bytes_to_read().unwrap_or(0) > 0 {
        if let Ok(n) = master.read(rx) {
            // One byte at a time, as a UART delivers them: every reply has
            // the whole buffer, however many requests came at once.
            for &b in &rx[..n] {
                let m = app.on_bytes(now_ms, &[b], tx);
                queue(out, app, &tx[..m]);
                if let Some(Some(Ok(f))) = tap.as_mut().map(|d| d.push(b)) {
                    println!("request {:#04x}", f.msg.kind());
                    std::io::stdout().flush().ok();
                }
            }
        }
    }
}

/// Runs the device on `flash` until the stop time (or forever).
pub fn run(pty: Pty, o: &DeviceOptions, flash: FileFlash) -> Result<(), String> {
    let sc = scenario(&o.scenario).ok_or_else(|| format!("unknown scenario {:?}", o.scenario))?;
    let params = o.params.unwrap_or(sc.params);
    let mut sim = Simulator::new(params, sc.timeline, o.seed).map_err(|e| e.to_string())?;
    let damage = flash.damage().map(str::to_string);
    if let Some(note) = &damage {
        eprintln!("warning: {note}; reported as store_damaged until the next save");
    }
    let store = Store::new(flash, 0, SECTOR as u32).map_err(|_| "flash geometry")?;
    // The virtual instrument comes calibrated to its simulated scale,
    // except in the calibration scenario, whose point is to calibrate a
    // device that does not know its B and offsets.
    let factory = if sc.name == "calibration" {
        Config::default()
    } else {
        config_for(&params)
    };
    let mut app = App::with_factory(
        store,
        0x0E1A_5000 | o.seed,
        FrictionInverter::EMPTY,
        factory,
    );
    app.set_board("virtual");
    if damage.is_some() {
        app.report_store_damage();
    }
    let Pty {
        mut master, slave, ..
    } = pty;
    // Writes never wait: what the pty does not take stays queued.
    master
        .set_timeout(Duration::ZERO)
        .map_err(|e| e.to_string())?;
    let mut out = TxQueue::<TX_QUEUE>::new();
    let mut rx = [0u8; 1024];
    let mut tx = [0u8; 4096];
    let mut noise = o.line_noise_every_s.map(|s| LineNoise::new(s, o.seed));
    let (mut pace, requests) = match o.clock {
        Clock::Wall => (
            Pace::Wall {
                start: Instant::now(),
                from_s: 0.0,
            },
            None,
        ),
        Clock::Stdin => (Pace::Held, Some(stdin_clock())),
    };
    let mut tap = requests.as_ref().map(|_| elastica_proto::Decoder::new());
    loop {
        let t_sim = sim.time_s();
        if o.stop_after_s.is_some_and(|t| t_sim >= t) {
            break;
        }
        if let Some(r) = &requests {
            if let Ok(req) = r.try_recv() {
                pace = match req {
                    Ok(t) => Pace::Until(t),
                    Err(()) => Pace::Wall {
                        start: Instant::now(),
                        from_s: t_sim,
                    },
                };
            }
        }
        let now_ms = (t_sim * 1000.0).round() as u32;
        let ahead = match pace {
            // Pace simulated time to the wall clock.
            Pace::Wall { start, from_s } => {
                let due = Duration::from_secs_f64((t_sim - from_s) / o.speed.max(1e-3));
                due.checked_sub(start.elapsed())
            }
            Pace::Until(t) if t_sim + 5e-7 >= t => {
                println!("clock {t:.3}");
                std::io::stdout().flush().ok();
                pace = Pace::Held;
                Some(Duration::from_millis(1))
            }
            Pace::Until(_) => None,
            Pace::Held => Some(Duration::from_millis(1)),
        };
        // Bytes from the host at each sample, and all the while a device
        // standing still keeps answering, at its time.
        let held = pace == Pace::Held;
        if ahead.is_none() || held {
            let bufs = (&mut rx[..], &mut tx[..]);
            serve(&mut master, &mut app, &mut out, now_ms, bufs, &mut tap);
        }
        if let Some(wait) = ahead {
            if held {
                // Standing still, it still finishes what a request began
                // (a configuration change takes three ticks).
                let n = app.poll(now_ms, &mut tx);
                queue(&mut out, &mut app, &tx[..n]);
                drain(&mut out, &mut master);
            }
            // Ahead of time: the weighing tables first (after start or a
            // new configuration), as a board does between samples.
            if !app.background() {
                std::thread::sleep(wait.min(Duration::from_millis(5)));
            }
            continue;
        }
        // Behind its time (run as fast as it can, or a wall clock it
        // cannot keep up with on a busy machine), the device still has the
        // idle time a board has between samples for the weighing tables:
        // else a request that waits for them would wait as long as the
        // machine is busy.
        for _ in 0..elastica_firmware::app::BOARD_STEPS_PER_MS {
            if !app.background() {
                break;
            }
        }
        // One sensor tick.
        let s = sim.next_sample().map_err(|e| e.to_string())?;
        let raw = raw_sample(&s);
        let m = app.on_sample(now_ms, raw, &mut tx);
        if m > 0 {
            if let Some(n) = noise.as_mut() {
                let junk = n.apply(t_sim, &mut tx[..m]);
                queue(&mut out, &mut app, &junk);
            }
            queue(&mut out, &mut app, &tx[..m]);
        }
        drain(&mut out, &mut master);
    }
    drop(slave);
    Ok(())
}
