//! The CMSDK APB UART of the MPS2 boards (QEMU `cmsdk-apb-uart`): a
//! one-byte receive buffer, polled.

use core::ptr::{read_volatile, write_volatile};

const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const BAUDDIV: usize = 0x10;
const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;

/// A UART at a base address.
pub struct Uart {
    base: usize,
}

impl Uart {
    /// Enables transmit and receive of the UART at `base`.
    ///
    /// # Safety
    /// `base` must be a CMSDK UART that nothing else drives.
    pub unsafe fn new(base: usize) -> Self {
        let u = Uart { base };
        // SAFETY: the caller guarantees a UART at `base`.
        unsafe {
            write_volatile((base + BAUDDIV) as *mut u32, 16);
            write_volatile((base + CTRL) as *mut u32, 0b11);
        }
        u
    }

    fn reg(&self, off: usize) -> *mut u32 {
        (self.base + off) as *mut u32
    }

    /// A received byte, if there is one.
    pub fn read(&mut self) -> Option<u8> {
        // SAFETY: registers of the UART this value owns.
        unsafe {
            if read_volatile(self.reg(STATE)) & STATE_RX_FULL != 0 {
                Some(read_volatile(self.reg(DATA)) as u8)
            } else {
                None
            }
        }
    }

    /// Sends bytes, waiting for room in the transmit buffer.
    pub fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            // SAFETY: as above.
            unsafe {
                while read_volatile(self.reg(STATE)) & STATE_TX_FULL != 0 {}
                write_volatile(self.reg(DATA), b as u32);
            }
        }
    }
}
