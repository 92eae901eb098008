//! The chip's flash controller and memory as the firmware's
//! `Stm32f4Flash` sees them ([`FlashRegs`]): FLASH at 0x4002_3C00, the
//! memory from 0x0800_0000 (offsets are from there). The store uses
//! sectors 6 and 7 (128 KiB each), which memory.x keeps out of the
//! program. The sequence (BSY, the sticky error flags, x32, the cache
//! flush, the watchdog fed around an erase) is the firmware's, tested on
//! the desktop against a register mock.

use elastica_firmware::drivers::stm32f4_flash::{FlashRegs, Parallelism, Stm32f4Flash};
use stm32f4xx_hal::pac;

/// The flash's base address.
const BASE: u32 = 0x0800_0000;

/// The registers and memory of the chip's one flash.
pub struct ChipFlash(pac::FLASH);

/// The store's flash: the F411's 512 KiB at x32 (the Black Pill runs at
/// 3.3 V), the watchdog fed around each erase.
pub type BoardFlash = Stm32f4Flash<ChipFlash, 512>;

/// Takes the flash controller.
pub fn board_flash(flash: pac::FLASH) -> BoardFlash {
    Stm32f4Flash::new(ChipFlash(flash), Parallelism::X32, feed_watchdog)
}

/// Reloads the independent watchdog (IWDG_KR = 0xAAAA), from wherever the
/// flash driver waits.
fn feed_watchdog() {
    // SAFETY: a write of the reload key to IWDG_KR, which main.rs has
    // started; the key only reloads the counter.
    unsafe { (*pac::IWDG::ptr()).kr().write(|w| w.key().bits(0xAAAA)) }
}

impl FlashRegs for ChipFlash {
    fn sr(&mut self) -> u32 {
        self.0.sr().read().bits()
    }
    fn write_sr(&mut self, v: u32) {
        // SAFETY: FLASH_SR's flags clear by writing 1; other bits ignore it.
        self.0.sr().write(|w| unsafe { w.bits(v) });
    }
    fn cr(&mut self) -> u32 {
        self.0.cr().read().bits()
    }
    fn write_cr(&mut self, v: u32) {
        // SAFETY: the driver writes the bits RM0383 documents.
        self.0.cr().write(|w| unsafe { w.bits(v) });
    }
    fn write_keyr(&mut self, v: u32) {
        // SAFETY: the unlock keys.
        self.0.keyr().write(|w| unsafe { w.bits(v) });
    }
    fn acr(&mut self) -> u32 {
        self.0.acr().read().bits()
    }
    fn write_acr(&mut self, v: u32) {
        // SAFETY: the latency is kept as read; only the cache bits change.
        self.0.acr().write(|w| unsafe { w.bits(v) });
    }
    fn program_word(&mut self, offset: u32, v: u32) {
        // SAFETY: an aligned word of the flash, the controller in PG mode
        // at x32 (the driver checks the alignment and the bounds).
        unsafe { core::ptr::write_volatile((BASE + offset) as *mut u32, v) }
    }
    fn program_byte(&mut self, offset: u32, v: u8) {
        // SAFETY: a byte of the flash, the controller in PG mode at x8.
        unsafe { core::ptr::write_volatile((BASE + offset) as *mut u8, v) }
    }
    fn read(&mut self, offset: u32, out: &mut [u8]) {
        for (i, b) in out.iter_mut().enumerate() {
            // SAFETY: the memory-mapped flash, within its 512 KiB (the
            // driver checks the bounds).
            *b = unsafe { core::ptr::read_volatile((BASE + offset + i as u32) as *const u8) };
        }
    }
}
