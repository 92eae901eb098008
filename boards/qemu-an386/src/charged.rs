//! A NOR flash that counts what the store does to it, so that the tick
//! counter can charge each tick the time the STM32F411's flash would stall
//! the CPU for (emulated flash never stalls; on the F411, one bank, the
//! core waits on every fetch while the flash programs or erases).
//!
//! Times from the STM32F411xC/E datasheet (DS10314, "Flash memory
//! programming"), at x32 parallelism as the Black Pill's store programs:
//! a word in 16 us typical, 100 us at most; a 128 KiB sector (the store's)
//! erased in 1 s typical, 2 s at most.

use core::sync::atomic::{AtomicU32, Ordering};
use embedded_storage::nor_flash::{ErrorType, NorFlash, ReadNorFlash};

/// Words programmed so far (every [`Charged`] flash).
static WORDS: AtomicU32 = AtomicU32::new(0);
/// Sectors erased so far.
static ERASES: AtomicU32 = AtomicU32::new(0);

/// The words programmed and the sectors erased so far.
pub fn counts() -> (u64, u64) {
    (
        WORDS.load(Ordering::Relaxed).into(),
        ERASES.load(Ordering::Relaxed).into(),
    )
}

/// Instructions per microsecond at the board's 96 MHz core clock (about
/// one instruction a cycle).
pub const INSN_PER_US: u64 = 96;
/// Word programming time (us): typical, most.
pub const PROGRAM_WORD_US: (u64, u64) = (16, 100);
/// Erase of a 128 KiB sector (us): typical, most.
pub const ERASE_SECTOR_US: (u64, u64) = (1_000_000, 2_000_000);

/// `F`, its words programmed and sectors erased counted ([`counts`]).
pub struct Charged<F> {
    inner: F,
}

impl<F> Charged<F> {
    /// `inner`, counted.
    pub fn new(inner: F) -> Self {
        Charged { inner }
    }
}

/// The stall (instructions, at typical and at most times) of `words`
/// programmed and `erases` sectors erased.
pub fn stall(words: u64, erases: u64) -> (u64, u64) {
    let at = |(w, e): (u64, u64)| (words * w + erases * e) * INSN_PER_US;
    (
        at((PROGRAM_WORD_US.0, ERASE_SECTOR_US.0)),
        at((PROGRAM_WORD_US.1, ERASE_SECTOR_US.1)),
    )
}

impl<F: ErrorType> ErrorType for Charged<F> {
    type Error = F::Error;
}

impl<F: ReadNorFlash> ReadNorFlash for Charged<F> {
    const READ_SIZE: usize = F::READ_SIZE;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        self.inner.read(offset, bytes)
    }
    fn capacity(&self) -> usize {
        self.inner.capacity()
    }
}

impl<F: NorFlash> NorFlash for Charged<F> {
    const WRITE_SIZE: usize = F::WRITE_SIZE;
    const ERASE_SIZE: usize = F::ERASE_SIZE;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        let n = to.saturating_sub(from).div_ceil(F::ERASE_SIZE as u32);
        ERASES.fetch_add(n, Ordering::Relaxed);
        self.inner.erase(from, to)
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        WORDS.fetch_add((bytes.len() as u32).div_ceil(4), Ordering::Relaxed);
        self.inner.write(offset, bytes)
    }
}
