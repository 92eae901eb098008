//! Bytes for the host, queued and handed to a UART one at a time as it
//! takes them, so that a board's 1 kHz sensor loop never waits for the
//! line (a 40-byte frame takes 3.5 ms at 115,200 baud). Sans-IO: the board
//! passes a closure that offers one byte to its UART.

/// A byte ring of `N` bytes that takes whole frames or none.
pub struct TxQueue<const N: usize> {
    buf: [u8; N],
    head: usize,
    len: usize,
    /// Frames refused because the queue had no room for them.
    pub dropped: u32,
}

impl<const N: usize> TxQueue<N> {
    /// An empty queue.
    pub const fn new() -> Self {
        TxQueue {
            buf: [0; N],
            head: 0,
            len: 0,
            dropped: 0,
        }
    }

    /// Queues `bytes` (one or more whole frames) if they fit, else none of
    /// them, counting the refusal: a frame is never cut, so the next one
    /// is never spoilt. Returns whether they were queued.
    pub fn push(&mut self, bytes: &[u8]) -> bool {
        if bytes.len() > N - self.len {
            self.dropped = self.dropped.wrapping_add(1);
            return false;
        }
        for &b in bytes {
            self.buf[(self.head + self.len) % N] = b;
            self.len += 1;
        }
        true
    }

    /// Hands queued bytes to `send` until it refuses one (returns false).
    pub fn drain(&mut self, mut send: impl FnMut(u8) -> bool) {
        while self.len > 0 && send(self.buf[self.head]) {
            self.head = (self.head + 1) % N;
            self.len -= 1;
        }
    }

    /// The oldest waiting bytes that lie contiguous in the ring (empty
    /// when nothing waits): for a line that takes a slice at a time, with
    /// [`TxQueue::consume`].
    pub fn front(&self) -> &[u8] {
        let end = (self.head + self.len).min(N);
        &self.buf[self.head..end]
    }

    /// Takes the first `n` waiting bytes out (those the line took); at
    /// most as many as wait.
    pub fn consume(&mut self, n: usize) {
        let n = n.min(self.len);
        self.head = (self.head + n) % N;
        self.len -= n;
    }

    /// Bytes waiting.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing waits.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl<const N: usize> Default for TxQueue<N> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::TxQueue;
    use proptest::prelude::*;
    use std::vec::Vec;

    proptest! {
        /// Whatever the pushes and however slowly the line takes bytes,
        /// they come out in order, a push goes in whole or not at all, and
        /// every refusal is counted.
        #[test]
        fn bytes_come_out_in_order_and_overflow_is_counted(
            chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..40), 0..30),
            takes in prop::collection::vec(0usize..50, 30),
        ) {
            let mut q = TxQueue::<64>::new();
            let (mut sent, mut expected, mut refused) = (Vec::new(), Vec::new(), 0);
            for (chunk, take) in chunks.iter().zip(takes.iter().cycle()) {
                let room = 64 - q.len();
                let fits = chunk.len() <= room;
                if fits {
                    expected.extend_from_slice(chunk);
                } else {
                    refused += 1;
                }
                prop_assert_eq!(q.push(chunk), fits);
                let mut budget = *take;
                q.drain(|b| {
                    if budget == 0 {
                        return false;
                    }
                    budget -= 1;
                    sent.push(b);
                    true
                });
            }
            q.drain(|b| {
                sent.push(b);
                true
            });
            prop_assert!(q.is_empty());
            prop_assert_eq!(&sent, &expected);
            prop_assert_eq!(q.dropped, refused);
        }

        /// The same through `front` and `consume`, a slice at a time, as
        /// a line that takes several bytes per write does.
        #[test]
        fn slices_come_out_in_order(
            chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..40), 0..30),
            takes in prop::collection::vec(0usize..50, 30),
        ) {
            let mut q = TxQueue::<64>::new();
            let (mut sent, mut expected) = (Vec::new(), Vec::new());
            for (chunk, take) in chunks.iter().zip(takes.iter().cycle()) {
                if q.push(chunk) {
                    expected.extend_from_slice(chunk);
                }
                let mut budget = *take;
                while budget > 0 && !q.is_empty() {
                    let n = q.front().len().min(budget);
                    prop_assert!(n > 0);
                    sent.extend_from_slice(&q.front()[..n]);
                    q.consume(n);
                    budget -= n;
                }
            }
            while !q.is_empty() {
                let n = q.front().len();
                sent.extend_from_slice(q.front());
                q.consume(n);
            }
            prop_assert_eq!(&sent, &expected);
        }
    }
}
