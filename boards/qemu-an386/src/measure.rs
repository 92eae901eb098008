//! What the counting binaries (`cost`, `ticks`) share: stack painting and
//! the semihosting exit that ends QEMU with the run's status.

/// Stack painting: a word pattern below the stack pointer, and how deep
/// a run overwrote it.
const MARK: u32 = 0xA5A5_A5A5;
/// How far below the present stack pointer to paint (bytes).
const PAINT: usize = 256 * 1024;

/// Paints `[sp - PAINT, sp - 512)` with MARK (512 bytes spare for this
/// function's own frame); the stack pointer it started from.
#[inline(never)]
pub fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    for a in (sp - PAINT..sp - 512).step_by(4) {
        // SAFETY: free stack below the live frames, inside QEMU's 4 MiB RAM.
        unsafe { (a as *mut u32).write_volatile(MARK) };
    }
    sp
}

/// Bytes of stack below `sp` that a run overwrote.
pub fn stack_used(sp: usize) -> usize {
    let mut a = sp - PAINT;
    // SAFETY: the same painted range.
    while a < sp && unsafe { (a as *const u32).read_volatile() } == MARK {
        a += 4;
    }
    sp - a
}

/// Ends QEMU: success for `code` 0.
pub fn exit(code: i32) -> ! {
    let status = if code == 0 {
        cortex_m_semihosting::debug::EXIT_SUCCESS
    } else {
        cortex_m_semihosting::debug::EXIT_FAILURE
    };
    cortex_m_semihosting::debug::exit(status);
    loop {
        cortex_m::asm::wfi();
    }
}

/// UART0 as a text writer (the counts' output).
pub struct Out(crate::uart::Uart);

impl core::fmt::Write for Out {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.0.write_all(s.as_bytes());
        Ok(())
    }
}

/// Starts a count: SysTick free-running on the core clock (24 bits, one
/// count per 40 instructions under `-icount shift=0`), and UART0 for the
/// output.
pub fn start() -> Out {
    use cortex_m::peripheral::syst::SystClkSource;
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        exit(1)
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();
    // SAFETY: UART0 of the MPS2 memory map, driven only by this program.
    Out(unsafe { crate::uart::Uart::new(0x4000_4000) })
}
