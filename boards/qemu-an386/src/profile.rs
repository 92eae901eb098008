//! A sampling profiler for `ticks` (feature `profile`,
//! `tools/qemu/profile.sh`): the CMSDK TIMER0 of the MPS2 interrupts
//! every `PERIOD_COUNTS` of its 25 MHz clock (4,000 instructions under
//! `-icount shift=0`) and the handler records the interrupted program
//! counter and link register while the profile is on. The host maps them
//! to functions (the ELF's symbol table).

use core::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// TIMER0 of the MPS2 memory map, and its interrupt (IRQ 8).
const TIMER0: usize = 0x4000_0000;
const TIMER0_IRQ: u32 = 8;
/// Timer counts between samples.
const PERIOD_COUNTS: u32 = 100;
/// Samples kept at most.
const MAX: usize = 1 << 16;

static ON: AtomicBool = AtomicBool::new(false);
static TAKEN: AtomicUsize = AtomicUsize::new(0);
/// Program counter and link register of each sample.
static mut PCS: [(u32, u32); MAX] = [(0, 0); MAX];

/// Starts the timer and its interrupt (samples are recorded only while
/// [`set`] has the profile on).
pub fn start() {
    // SAFETY: TIMER0's registers and the NVIC's set-enable register, used
    // by nothing else in this program.
    unsafe {
        ((TIMER0 + 0x8) as *mut u32).write_volatile(PERIOD_COUNTS);
        ((TIMER0 + 0x4) as *mut u32).write_volatile(PERIOD_COUNTS);
        // Enable, interrupt enable.
        (TIMER0 as *mut u32).write_volatile(0b1001);
        (0xE000_E100 as *mut u32).write_volatile(1 << TIMER0_IRQ);
    }
}

/// Whether samples are recorded.
pub fn set(on: bool) {
    ON.store(on, Ordering::Relaxed);
}

/// The recorded program counters.
pub fn samples() -> &'static [(u32, u32)] {
    let n = TAKEN.load(Ordering::Relaxed).min(MAX);
    // SAFETY: read after the run, the handler only appends below `n`.
    let all: &[(u32, u32); MAX] = unsafe { &*core::ptr::addr_of!(PCS) };
    &all[..n]
}

/// Every interrupt comes here: the frame the core stacked is at MSP.
#[unsafe(naked)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn DefaultHandler() {
    core::arch::naked_asm!("mrs r0, msp", "b {sample}", sample = sym sample);
}

extern "C" fn sample(frame: *const u32) {
    // SAFETY: TIMER0's interrupt-clear register; the stacked frame's PC.
    unsafe { ((TIMER0 + 0xC) as *mut u32).write_volatile(1) };
    if ON.load(Ordering::Relaxed) {
        let n = TAKEN.load(Ordering::Relaxed);
        if n < MAX {
            // SAFETY: words 5 and 6 of the exception frame are the link
            // register and the return address.
            let (lr, pc) = unsafe { (frame.add(5).read_volatile(), frame.add(6).read_volatile()) };
            // SAFETY: only the handler writes, below MAX.
            unsafe { (*core::ptr::addr_of_mut!(PCS))[n] = (pc, lr) };
            TAKEN.store(n + 1, Ordering::Relaxed);
        }
    }
}
