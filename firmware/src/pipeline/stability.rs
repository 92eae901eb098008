//! Motion detection as weighing instruments do it: stable when every
//! reading of a window lies within a band (in scale intervals e).
//!
//! The ring holds single-precision copies: the band is a few scale
//! intervals, far above f32's 1e-7 relative resolution, and the hardware
//! FPU compares f32 in one instruction where f64 takes a library call.

/// Capacity of the window.
pub const MAX_WINDOW: usize = 64;

/// A ring of the last readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    values: [f32; MAX_WINDOW],
    len: usize,
    next: usize,
    window: usize,
}

impl Stability {
    /// A detector over `window` samples (clamped to 1..=64).
    pub fn new(window: u16) -> Self {
        Stability {
            values: [0.0; MAX_WINDOW],
            len: 0,
            next: 0,
            window: (window as usize).clamp(1, MAX_WINDOW),
        }
    }

    /// Adds a reading (N).
    pub fn push(&mut self, v: f64) {
        self.values[self.next] = v as f32;
        self.next = (self.next + 1) % self.window;
        self.len = (self.len + 1).min(self.window);
    }

    /// Forgets everything (after a fault or a jump).
    pub fn clear(&mut self) {
        self.len = 0;
        self.next = 0;
    }

    /// Whether the window is full and its spread is at most `band` (N).
    pub fn is_stable(&self, band: f64) -> bool {
        if self.len < self.window {
            return false;
        }
        let w = &self.values[..self.window];
        let (lo, hi) = w
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        ((hi - lo) as f64) <= band
    }
}
