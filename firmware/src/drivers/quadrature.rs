//! A software quadrature decoder on two `InputPin`s: x4 counting by a
//! state table, invalid transitions (both lines changed between two polls)
//! counted and reported, 32-bit position.

use embedded_hal::digital::InputPin;

/// Driver errors: a pin read failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<E> {
    /// The A or B pin could not be read.
    Pin(E),
}

/// What one poll saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// No change.
    None,
    /// One count up (A leads B).
    Up,
    /// One count down.
    Down,
    /// Both lines changed: a glitch or a missed transition; position kept.
    Invalid,
}

/// Transition table indexed by `(previous << 2) | current`, with the state
/// `(A << 1) | B` in Gray order 00, 10, 11, 01 for increasing counts.
const TABLE: [Step; 16] = {
    use Step::*;
    // prev\cur: 00      01      10    11
    [
        None, Down, Up, Invalid, // 00
        Up, None, Invalid, Down, // 01
        Down, Invalid, None, Up, // 10
        Invalid, Up, Down, None,
    ] // 11
};

/// The decoder; poll it faster than the lines can change twice.
#[derive(Debug)]
pub struct Quadrature<A, B> {
    a: A,
    b: B,
    state: u8,
    position: i32,
    invalid: u32,
}

impl<A: InputPin, B: InputPin<Error = A::Error>> Quadrature<A, B> {
    /// Takes the pins and reads the starting state; position starts at 0.
    pub fn new(mut a: A, mut b: B) -> Result<Self, Error<A::Error>> {
        let state = read(&mut a, &mut b)?;
        Ok(Quadrature {
            a,
            b,
            state,
            position: 0,
            invalid: 0,
        })
    }

    /// Reads both lines once and updates the count.
    pub fn poll(&mut self) -> Result<Step, Error<A::Error>> {
        let now = read(&mut self.a, &mut self.b)?;
        let step = TABLE[((self.state << 2) | now) as usize];
        match step {
            Step::Up => self.position = self.position.wrapping_add(1),
            Step::Down => self.position = self.position.wrapping_sub(1),
            Step::Invalid => self.invalid = self.invalid.saturating_add(1),
            Step::None => {}
        }
        self.state = now;
        Ok(step)
    }

    /// Counts since start (x4).
    pub fn position(&self) -> i32 {
        self.position
    }

    /// Sets the count (e.g. after homing).
    pub fn set_position(&mut self, p: i32) {
        self.position = p;
    }

    /// Invalid transitions seen so far.
    pub fn invalid_transitions(&self) -> u32 {
        self.invalid
    }

    /// The pins, in place (a test rig or a replay drives its own).
    pub fn pins_mut(&mut self) -> (&mut A, &mut B) {
        (&mut self.a, &mut self.b)
    }

    /// Gives the pins back.
    pub fn release(self) -> (A, B) {
        (self.a, self.b)
    }
}

fn read<A: InputPin, B: InputPin<Error = A::Error>>(
    a: &mut A,
    b: &mut B,
) -> Result<u8, Error<A::Error>> {
    let ha = a.is_high().map_err(Error::Pin)? as u8;
    let hb = b.is_high().map_err(Error::Pin)? as u8;
    Ok((ha << 1) | hb)
}
