//! A test tap on the virtual instrument's transmit line: bursts of garbage
//! between frames and frames with a flipped bit, so that the host's
//! rejection and counting can be exercised over a real pty.

/// Injects faults into the bytes the device sends.
#[derive(Debug, Clone)]
pub struct LineNoise {
    every_s: f64,
    next_s: f64,
    rng: u64,
    corrupt_next: bool,
    /// Garbage bursts written so far.
    pub bursts: u64,
    /// Frames corrupted so far.
    pub corrupted: u64,
}

impl LineNoise {
    /// One fault every `every_s` simulated seconds (alternating a garbage
    /// burst and a corrupted frame), with a seeded byte generator.
    pub fn new(every_s: f64, seed: u64) -> Self {
        LineNoise {
            every_s: every_s.max(1e-3),
            next_s: every_s.max(1e-3),
            rng: seed | 1,
            corrupt_next: false,
            bursts: 0,
            corrupted: 0,
        }
    }

    fn byte(&mut self) -> u8 {
        // xorshift64*
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        (self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
    }

    /// Called with the frames about to be written at simulated time `t_s`:
    /// may corrupt one of them in place, and returns the garbage (ending in
    /// a frame delimiter) to write before them.
    pub fn apply(&mut self, t_s: f64, frames: &mut [u8]) -> Vec<u8> {
        if t_s < self.next_s || frames.len() < 4 {
            return Vec::new();
        }
        // No catching up on a time without frames: one fault per period.
        self.next_s = (self.next_s + self.every_s).max(t_s + 0.5 * self.every_s);
        if self.corrupt_next {
            self.corrupt_next = false;
            // Flip the top bit of a byte inside the first frame, never
            // making a delimiter out of it (0x80 would become 0x00).
            let end = frames.iter().position(|&b| b == 0).unwrap_or(frames.len());
            if let Some(b) = frames[1..end].iter_mut().find(|b| **b != 0x80) {
                *b ^= 0x80;
                self.corrupted += 1;
            }
            Vec::new()
        } else {
            self.corrupt_next = true;
            self.bursts += 1;
            let n = 5 + (self.byte() % 40) as usize;
            let mut junk: Vec<u8> = (0..n).map(|_| self.byte() | 1).collect();
            junk.push(0);
            junk
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};

    #[test]
    fn every_fault_is_rejected_by_the_decoder_and_good_frames_pass() {
        let mut noise = LineNoise::new(1.0, 7);
        let mut dec = Decoder::new();
        let (mut good, mut t) = (0, 0.0);
        for seq in 0..200u16 {
            t += 0.1;
            let mut buf = [0u8; MAX_ENCODED];
            let n = encode(
                &Frame {
                    seq,
                    msg: Message::Ack { of: 4 },
                },
                &mut buf,
            )
            .unwrap();
            let mut frame = buf[..n].to_vec();
            let junk = noise.apply(t, &mut frame);
            for b in junk.iter().chain(&frame) {
                if let Some(Ok(_)) = dec.push(*b) {
                    good += 1;
                }
            }
        }
        assert!(noise.bursts >= 9 && noise.corrupted >= 9, "{noise:?}");
        assert_eq!(good as u64, 200 - noise.corrupted);
        assert_eq!(dec.stats().rejected as u64, noise.bursts + noise.corrupted);
    }
}
