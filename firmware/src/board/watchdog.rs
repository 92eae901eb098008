//! When the board may feed its watchdog: only while samples advance. A
//! main loop that spins without sampling (its millisecond counter
//! stopped, an interrupt that never comes) then starves the watchdog and
//! the chip restarts, instead of looking alive and weighing nothing.

/// The feeding rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FeedRule {
    /// The sample time (ms) the watchdog was last fed at.
    fed_at: Option<u32>,
}

impl FeedRule {
    /// Not fed yet.
    pub const fn new() -> FeedRule {
        FeedRule { fed_at: None }
    }

    /// Whether to feed now, the latest sample having been taken at
    /// `sample_ms`: only when it is a new one since the last feed.
    pub fn feed(&mut self, sample_ms: u32) -> bool {
        if self.fed_at == Some(sample_ms) {
            return false;
        }
        self.fed_at = Some(sample_ms);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loop_whose_samples_stop_stops_feeding() {
        let mut w = FeedRule::new();
        assert!(w.feed(0), "the first sample");
        assert!(!w.feed(0), "the same sample again: a loop spinning");
        assert!(!w.feed(0));
        assert!(w.feed(1), "samples advance");
        assert!(w.feed(2));
        // A counter that wraps still advances.
        let mut w = FeedRule::new();
        assert!(w.feed(u32::MAX));
        assert!(w.feed(0));
    }
}
