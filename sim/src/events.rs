//! What happens to the instrument over time: a fixed-capacity, time-ordered
//! list of events (no allocation).

/// A sensor a fault can hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorId {
    /// The left-tip angle encoder.
    Psi0,
    /// The right-tip angle encoder.
    Psie,
    /// The quadrature encoder on a.
    Quad,
}

/// A sensor fault, from its event time until a `Clear`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// The reading freezes at its last value, and nothing says so (an
    /// encoder without diagnostics, or one whose diagnostics the board
    /// does not read).
    Stuck,
    /// The reading freezes at its last value and the encoder says so (the
    /// AS5048A's error flag, or its diagnostics register read by the
    /// board: the field lost, the CORDIC overflowed): its valid flag drops.
    StuckFlagged,
    /// No reading at all (the valid flag drops).
    Dropout,
    /// Each sample is garbage (angles: a random code; quadrature: an
    /// invalid A/B transition) with this probability.
    Glitches(f64),
    /// Each due change is missed with this probability (quadrature: the
    /// lines hold, so the next change jumps two states and the decoder loses
    /// a count; angles: the sample is not taken and the old one is held).
    Missed(f64),
    /// Back to normal.
    Clear,
}

/// One kind of event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The total weight on the pan becomes this (N); a step from one weight
    /// to another is one event.
    SetWeight(f64),
    /// The counterweight becomes this (N).
    SetCounterweight(f64),
    /// An impulse along the sleeve, positive toward a longer left arm (N s).
    Bump(f64),
    /// The temperature starts changing at this rate (K/s); 0 stops a ramp.
    TempRate(f64),
    /// A sensor fault starts (or clears).
    Fault(SensorId, Fault),
    /// A hand slides the rod to this sliding length at this speed and lets
    /// go there (friction holds it, or it runs off again).
    MoveRod {
        /// Where to (m).
        to_m: f64,
        /// How fast (m/s, > 0).
        speed_m_per_s: f64,
    },
    /// A hand slides the rod to the balance of the loads on it at that
    /// moment (where the net axial force, spring included, is zero; the
    /// one nearest the rod if there are several) at this speed (m/s, > 0)
    /// and lets go there: what a user guided by `monitor` does, on any rod.
    Recentre {
        /// How fast (m/s, > 0).
        speed_m_per_s: f64,
    },
}

/// An event at a time (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// When (s from the start).
    pub t_s: f64,
    /// What.
    pub kind: EventKind,
}

/// Capacity of a timeline.
pub const MAX_EVENTS: usize = 32;

/// Events in time order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeline {
    events: [Option<Event>; MAX_EVENTS],
    len: usize,
}

impl Default for Timeline {
    fn default() -> Self {
        Timeline {
            events: [None; MAX_EVENTS],
            len: 0,
        }
    }
}

impl Timeline {
    /// Adds an event; `false` (and nothing added) when full or out of order.
    pub fn push(&mut self, t_s: f64, kind: EventKind) -> bool {
        let in_order = self.len == 0 || self.events[self.len - 1].is_some_and(|e| e.t_s <= t_s);
        if self.len == MAX_EVENTS || !in_order || !t_s.is_finite() {
            return false;
        }
        self.events[self.len] = Some(Event { t_s, kind });
        self.len += 1;
        true
    }

    /// The events, in order.
    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        self.events[..self.len].iter().flatten()
    }

    /// Number of events.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is no event.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}
