//! Bytes for the host, queued and handed to the USART one at a time as it
//! takes them, so that the 1 kHz sensor loop never waits for the line
//! (a 40-byte frame takes 3.5 ms at 115,200 baud).

/// A byte ring of `N` bytes.
pub struct TxQueue<const N: usize> {
    buf: [u8; N],
    head: usize,
    len: usize,
    /// Bytes dropped because the queue was full.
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

    /// Queues `bytes`; what does not fit is dropped and counted (the host
    /// sees a frame fail its check and resynchronises).
    pub fn push(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if self.len == N {
                self.dropped = self.dropped.wrapping_add(1);
                continue;
            }
            self.buf[(self.head + self.len) % N] = b;
            self.len += 1;
        }
    }

    /// Hands queued bytes to `send` until it refuses one (returns false).
    pub fn drain(&mut self, mut send: impl FnMut(u8) -> bool) {
        while self.len > 0 && send(self.buf[self.head]) {
            self.head = (self.head + 1) % N;
            self.len -= 1;
        }
    }
}
