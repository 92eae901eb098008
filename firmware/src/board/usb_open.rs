//! Whether the host has the USB serial port open, so that the board sends
//! its replies and stream there (and drops them otherwise, rather than
//! hold them until its queue fills).
//!
//! A host that opens a CDC-ACM port raises DTR (Linux and macOS do it
//! themselves, the `elastica` host asks for it everywhere), but Windows
//! never raises it by itself: so a request received over USB counts as
//! the port being open too, until DTR falls (a host that closes the port
//! drops it).

/// The port's state as the board sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UsbOpen {
    /// DTR as last seen.
    dtr: bool,
    /// A request came since DTR last fell (or since the start).
    spoke: bool,
}

impl UsbOpen {
    /// Closed: no DTR, no request.
    pub const fn new() -> UsbOpen {
        UsbOpen {
            dtr: false,
            spoke: false,
        }
    }

    /// DTR as the port reports it now: a fall closes the port.
    pub fn dtr(&mut self, dtr: bool) {
        if self.dtr && !dtr {
            self.spoke = false;
        }
        self.dtr = dtr;
    }

    /// A request arrived over USB: the host is there.
    pub fn request(&mut self) {
        self.spoke = true;
    }

    /// The bus was reset or unplugged: closed.
    pub fn reset(&mut self) {
        *self = UsbOpen::new();
    }

    /// Whether to send on the port.
    pub fn is_open(&self) -> bool {
        self.dtr || self.spoke
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_never_raises_dtr_and_still_gets_its_replies() {
        let mut u = UsbOpen::new();
        assert!(!u.is_open(), "nobody there");
        u.dtr(false);
        u.request();
        assert!(u.is_open(), "a request is a host");
        u.dtr(false);
        assert!(u.is_open(), "DTR that never rose does not fall");
    }

    #[test]
    fn a_host_that_closes_the_port_drops_dtr_and_gets_nothing() {
        let mut u = UsbOpen::new();
        u.dtr(true);
        assert!(u.is_open());
        u.request();
        u.dtr(false);
        assert!(!u.is_open(), "closed: the stream is dropped, not queued");
        u.request();
        assert!(u.is_open(), "asked again without DTR");
        u.reset();
        assert!(!u.is_open());
    }
}
