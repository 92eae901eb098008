//! The gateway's clock, by which a reading is fresh or stale and an open
//! configuration change expires: the wall clock, or one a test drives
//! (`serve --clock-stdin`), so that a test meets "stale" exactly, however
//! loaded the machine, and never sleeps for it.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The gateway's clock.
#[derive(Debug, Clone)]
pub enum Clock {
    /// The wall clock, from the gateway's start.
    Wall(Instant),
    /// Time in milliseconds set by the controlling process (`to T` lines
    /// on stdin, T in seconds); it stands still between them.
    Driven(Arc<AtomicU64>),
}

impl Clock {
    /// The wall clock, starting now.
    pub fn wall() -> Clock {
        Clock::Wall(Instant::now())
    }

    /// A clock that stands at 0 until a line `to T` on stdin sets it to T
    /// seconds (only forward), each acknowledged by `clock T` on stdout
    /// once in force.
    pub fn from_stdin() -> Clock {
        let ms = Arc::new(AtomicU64::new(0));
        let set = ms.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            for line in std::io::stdin().lines() {
                let Ok(line) = line else { break };
                let t = line
                    .trim()
                    .strip_prefix("to ")
                    .and_then(|t| t.trim().parse::<f64>().ok())
                    .filter(|t| t.is_finite() && *t >= 0.0 && *t < 1e9);
                match t {
                    Some(t) => {
                        set.fetch_max((t * 1000.0).round() as u64, Ordering::SeqCst);
                        let mut out = std::io::stdout();
                        let _ = writeln!(out, "clock {t}");
                        let _ = out.flush();
                    }
                    None => eprintln!("clock: {line:?} is not `to T` (seconds)"),
                }
            }
        });
        Clock::Driven(ms)
    }

    /// Says `what` on stdout when the clock is a test's (a tap, as the
    /// virtual device says the requests it takes): the test then knows a
    /// client has got as far as, say, subscribing, before it lets time
    /// run.
    pub fn tap(&self, what: &str) {
        if let Clock::Driven(_) = self {
            use std::io::Write;
            let mut out = std::io::stdout();
            let _ = writeln!(out, "{what}");
            let _ = out.flush();
        }
    }

    /// Milliseconds since the clock's start.
    pub fn now_ms(&self) -> u64 {
        match self {
            Clock::Wall(t0) => t0.elapsed().as_millis() as u64,
            Clock::Driven(ms) => ms.load(Ordering::SeqCst),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_driven_clock_stands_until_set_and_never_goes_back() {
        let ms = Arc::new(AtomicU64::new(0));
        let c = Clock::Driven(ms.clone());
        assert_eq!(c.now_ms(), 0);
        ms.fetch_max(1500, Ordering::SeqCst);
        ms.fetch_max(1000, Ordering::SeqCst);
        assert_eq!(c.now_ms(), 1500);
    }
}
