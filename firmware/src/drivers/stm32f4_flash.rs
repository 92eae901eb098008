//! The STM32F4 flash controller (RM0383 section 3) as the store's NOR
//! flash, over its registers ([`FlashRegs`]) so that the sequence is
//! tested on the desktop against a register mock. The HAL's driver misses
//! four things a store needs:
//!
//! * it starts an operation without waiting for BSY;
//! * it never clears the sticky error flags, so one error fails every
//!   later save until reset;
//! * it does not flush the caches after an erase, so reads of the erased
//!   sector can return the old bytes;
//! * it erases and programs at x8 only, although a 2.7-3.6 V supply allows
//!   x32: half the erase time.
//!
//! Before each erase this driver calls `feed` (the watchdog) as well: the
//! CPU stalls on flash fetches while a sector erases.

use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};

/// The controller's registers and the flash memory, as the driver uses
/// them. A board maps them to the chip (FLASH at 0x4002_3C00, the memory
/// at 0x0800_0000); a test to a mock.
pub trait FlashRegs {
    /// FLASH_SR.
    fn sr(&mut self) -> u32;
    /// Writes FLASH_SR (its error flags clear by writing 1).
    fn write_sr(&mut self, v: u32);
    /// FLASH_CR.
    fn cr(&mut self) -> u32;
    /// Writes FLASH_CR.
    fn write_cr(&mut self, v: u32);
    /// Writes FLASH_KEYR.
    fn write_keyr(&mut self, v: u32);
    /// FLASH_ACR.
    fn acr(&mut self) -> u32;
    /// Writes FLASH_ACR.
    fn write_acr(&mut self, v: u32);
    /// Programs one word (x32) at `offset` from the flash's base.
    fn program_word(&mut self, offset: u32, v: u32);
    /// Programs one byte (x8) at `offset`.
    fn program_byte(&mut self, offset: u32, v: u8);
    /// Reads the memory at `offset`.
    fn read(&mut self, offset: u32, out: &mut [u8]);
}

/// FLASH_SR bits.
pub mod sr {
    /// End of operation.
    pub const EOP: u32 = 1 << 0;
    /// Operation error.
    pub const OPERR: u32 = 1 << 1;
    /// Write protection error.
    pub const WRPERR: u32 = 1 << 4;
    /// Programming alignment error.
    pub const PGAERR: u32 = 1 << 5;
    /// Programming parallelism error.
    pub const PGPERR: u32 = 1 << 6;
    /// Programming sequence error.
    pub const PGSERR: u32 = 1 << 7;
    /// Read protection error.
    pub const RDERR: u32 = 1 << 8;
    /// Busy.
    pub const BSY: u32 = 1 << 16;
    /// Every sticky flag (cleared by writing 1).
    pub const ERRORS: u32 = OPERR | WRPERR | PGAERR | PGPERR | PGSERR | RDERR;
}

/// FLASH_CR bits.
pub mod cr {
    /// Programming.
    pub const PG: u32 = 1 << 0;
    /// Sector erase.
    pub const SER: u32 = 1 << 1;
    /// Sector number (bits 3-6).
    pub const SNB_SHIFT: u32 = 3;
    /// Sector number mask.
    pub const SNB_MASK: u32 = 0xF << SNB_SHIFT;
    /// Parallelism (bits 8-9): 0 x8, 2 x32.
    pub const PSIZE_SHIFT: u32 = 8;
    /// Parallelism mask.
    pub const PSIZE_MASK: u32 = 0b11 << PSIZE_SHIFT;
    /// Start (erase).
    pub const STRT: u32 = 1 << 16;
    /// Locked.
    pub const LOCK: u32 = 1 << 31;
}

/// FLASH_ACR bits.
pub mod acr {
    /// Instruction cache enable.
    pub const ICEN: u32 = 1 << 9;
    /// Data cache enable.
    pub const DCEN: u32 = 1 << 10;
    /// Instruction cache reset.
    pub const ICRST: u32 = 1 << 11;
    /// Data cache reset.
    pub const DCRST: u32 = 1 << 12;
}

/// The unlock keys.
pub const KEYS: [u32; 2] = [0x4567_0123, 0xCDEF_89AB];

/// Program and erase parallelism, as the supply allows (RM0383 table 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parallelism {
    /// x8: any supply from 1.7 V; a 128 KiB erase takes 2 s (4 s at most).
    X8,
    /// x32: 2.7-3.6 V; a 128 KiB erase takes 1 s (2 s at most).
    X32,
}

/// Why an operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// The controller raised these FLASH_SR error flags (now cleared).
    Flags(u32),
    /// Outside the memory, or not aligned to a sector (erase) or a word
    /// (x32 program).
    Bounds,
    /// The controller stayed locked after the keys.
    Locked,
}

impl NorFlashError for Error {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            Error::Bounds => NorFlashErrorKind::OutOfBounds,
            _ => NorFlashErrorKind::Other,
        }
    }
}

/// The sector layout of a one-bank STM32F4 of `kib` KiB (RM0383 table 5:
/// four of 16 KiB, one of 64 KiB, then 128 KiB): the sector holding
/// `offset` and its start and size, or `None` outside the memory.
pub fn sector_of(offset: u32, kib: u32) -> Option<(u8, u32, u32)> {
    let k = 1024;
    let mut start = 0;
    let mut n = 0u8;
    while start < kib * k {
        let size = match n {
            0..=3 => 16 * k,
            4 => 64 * k,
            _ => 128 * k,
        };
        if offset < start + size {
            return Some((n, start, size));
        }
        start += size;
        n += 1;
    }
    None
}

/// The flash as a NOR flash of `KIB` KiB.
#[derive(Debug)]
pub struct Stm32f4Flash<R, const KIB: u32> {
    regs: R,
    parallelism: Parallelism,
    feed: fn(),
}

impl<R: FlashRegs, const KIB: u32> Stm32f4Flash<R, KIB> {
    /// The controller, locked; `feed` is called before each erase (the
    /// watchdog).
    pub fn new(regs: R, parallelism: Parallelism, feed: fn()) -> Self {
        Stm32f4Flash {
            regs,
            parallelism,
            feed,
        }
    }

    /// The registers back.
    pub fn release(self) -> R {
        self.regs
    }

    fn wait_idle(&mut self) {
        while self.regs.sr() & sr::BSY != 0 {}
    }

    /// Ready for an operation: idle, the sticky flags of an earlier one
    /// cleared, unlocked.
    fn begin(&mut self) -> Result<(), Error> {
        self.wait_idle();
        let stale = self.regs.sr() & (sr::ERRORS | sr::EOP);
        if stale != 0 {
            self.regs.write_sr(stale);
        }
        if self.regs.cr() & cr::LOCK != 0 {
            for k in KEYS {
                self.regs.write_keyr(k);
            }
            if self.regs.cr() & cr::LOCK != 0 {
                return Err(Error::Locked);
            }
        }
        Ok(())
    }

    /// After an operation: idle, its error flags read and cleared, the
    /// mode bits cleared and the controller locked again.
    fn end(&mut self) -> Result<(), Error> {
        self.wait_idle();
        let flags = self.regs.sr() & sr::ERRORS;
        if flags != 0 {
            self.regs.write_sr(flags);
        }
        let c = self.regs.cr() & !(cr::PG | cr::SER | cr::SNB_MASK | cr::STRT);
        self.regs.write_cr(c | cr::LOCK);
        if flags != 0 {
            Err(Error::Flags(flags))
        } else {
            Ok(())
        }
    }

    fn psize(&self) -> u32 {
        match self.parallelism {
            Parallelism::X8 => 0,
            Parallelism::X32 => 2 << cr::PSIZE_SHIFT,
        }
    }

    /// Resets the instruction and data caches (they may hold the erased
    /// sector's old bytes), then enables them as they were.
    fn flush_caches(&mut self) {
        let a = self.regs.acr() & !(acr::ICRST | acr::DCRST);
        let on = a & (acr::ICEN | acr::DCEN);
        self.regs.write_acr(a & !(acr::ICEN | acr::DCEN));
        self.regs
            .write_acr((a & !(acr::ICEN | acr::DCEN)) | acr::ICRST | acr::DCRST);
        self.regs.write_acr(a & !(acr::ICEN | acr::DCEN));
        self.regs.write_acr((a & !(acr::ICEN | acr::DCEN)) | on);
    }

    fn erase_sector(&mut self, n: u8) -> Result<(), Error> {
        self.begin()?;
        (self.feed)();
        let base = self.regs.cr() & !(cr::PG | cr::SNB_MASK | cr::PSIZE_MASK);
        let c = base | cr::SER | self.psize() | (u32::from(n) << cr::SNB_SHIFT);
        self.regs.write_cr(c);
        self.regs.write_cr(c | cr::STRT);
        let r = self.end();
        (self.feed)();
        self.flush_caches();
        r
    }
}

impl<R: FlashRegs, const KIB: u32> ErrorType for Stm32f4Flash<R, KIB> {
    type Error = Error;
}

impl<R: FlashRegs, const KIB: u32> ReadNorFlash for Stm32f4Flash<R, KIB> {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Error> {
        let end = offset as usize + bytes.len();
        if end > self.capacity() {
            return Err(Error::Bounds);
        }
        self.regs.read(offset, bytes);
        Ok(())
    }

    fn capacity(&self) -> usize {
        KIB as usize * 1024
    }
}

impl<R: FlashRegs, const KIB: u32> NorFlash for Stm32f4Flash<R, KIB> {
    /// Words: x32 programs whole words (x8 would take single bytes, but
    /// one size serves both).
    const WRITE_SIZE: usize = 4;
    /// The store's sectors are the 128 KiB ones.
    const ERASE_SIZE: usize = 128 * 1024;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), Error> {
        let mut at = from;
        while at < to {
            let (n, start, size) = sector_of(at, KIB).ok_or(Error::Bounds)?;
            if start != at || at + size > to {
                return Err(Error::Bounds);
            }
            self.erase_sector(n)?;
            at += size;
        }
        Ok(())
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Error> {
        if !offset.is_multiple_of(4)
            || !bytes.len().is_multiple_of(4)
            || offset as usize + bytes.len() > self.capacity()
        {
            return Err(Error::Bounds);
        }
        self.begin()?;
        let base = self.regs.cr() & !(cr::SER | cr::SNB_MASK | cr::PSIZE_MASK);
        self.regs.write_cr(base | cr::PG | self.psize());
        for (i, w) in bytes.chunks_exact(4).enumerate() {
            let at = offset + 4 * i as u32;
            match self.parallelism {
                Parallelism::X32 => {
                    self.regs
                        .program_word(at, u32::from_le_bytes([w[0], w[1], w[2], w[3]]));
                    self.wait_idle();
                }
                Parallelism::X8 => {
                    for (j, b) in w.iter().enumerate() {
                        self.regs.program_byte(at + j as u32, *b);
                        self.wait_idle();
                    }
                }
            }
            if self.regs.sr() & sr::ERRORS != 0 {
                break;
            }
        }
        self.end()
    }
}
