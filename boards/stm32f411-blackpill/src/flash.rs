//! The chip's flash as the store's NOR flash: reads from the memory map,
//! unlocks the controller for each erase or write and locks it again.
//! Offsets are from 0x08000000; the store uses sectors 6 and 7 (128 KiB
//! each), which memory.x keeps out of the program.

use embedded_storage::nor_flash::{ErrorType, NorFlash, ReadNorFlash};
use stm32f4xx_hal::flash::{Error, FlashExt, LockedFlash};

/// The flash, locked between operations.
pub struct BoardFlash(LockedFlash);

impl BoardFlash {
    /// Takes the flash controller.
    pub fn new(flash: LockedFlash) -> Self {
        BoardFlash(flash)
    }
}

impl ErrorType for BoardFlash {
    type Error = Error;
}

impl ReadNorFlash for BoardFlash {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Error> {
        ReadNorFlash::read(&mut self.0, offset, bytes)
    }

    fn capacity(&self) -> usize {
        ReadNorFlash::capacity(&self.0)
    }
}

impl NorFlash for BoardFlash {
    const WRITE_SIZE: usize = 1;
    /// Sectors 5-7 are 128 KiB; the store's slots are whole sectors.
    const ERASE_SIZE: usize = 128 * 1024;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), Error> {
        // The CPU stalls while a sector erases (1-2 s): the watchdog period
        // in main.rs allows for it.
        NorFlash::erase(&mut self.0.unlocked(), from, to)
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Error> {
        NorFlash::write(&mut self.0.unlocked(), offset, bytes)
    }
}
