//! A sampling profiler for `ticks` (feature `profile`,
//! `tools/qemu/profile.sh`): the CMSDK TIMER0 of the MPS2 interrupts
//! every `PERIOD_COUNTS` of its 25 MHz clock (4,000 instructions under
//! `-icount shift=0`) and the handler records the interrupted program
//! counter and link register while the profile is on, and the return
//! addresses of the frame-pointer chain above it (`profile.sh` builds
//! with `-C force-frame-pointers=yes`: r7 is the frame pointer, the
//! record at it the caller's r7 and the return address). The host maps
//! them to functions (the ELF's symbol table).

use core::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// TIMER0 of the MPS2 memory map, and its interrupt (IRQ 8).
const TIMER0: usize = 0x4000_0000;
const TIMER0_IRQ: u32 = 8;
/// Timer counts between samples.
const PERIOD_COUNTS: u32 = 100;
/// Samples kept at most.
const MAX: usize = 1 << 15;
/// Return addresses kept per sample, from the frame-pointer chain.
pub const DEPTH: usize = 6;
/// The stack's bounds (the MPS2's RAM): a frame pointer outside is not one.
const RAM: core::ops::Range<u32> = 0x2000_0000..0x2040_0000;

static ON: AtomicBool = AtomicBool::new(false);
static TAKEN: AtomicUsize = AtomicUsize::new(0);
/// One sample: the program counter, the link register and the return
/// addresses of the chain (0 past its end).
pub type Sample = (u32, u32, [u32; DEPTH]);
/// Each sample.
static mut PCS: [Sample; MAX] = [(0, 0, [0; DEPTH]); MAX];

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
pub fn samples() -> &'static [Sample] {
    let n = TAKEN.load(Ordering::Relaxed).min(MAX);
    // SAFETY: read after the run, the handler only appends below `n`.
    let all: &[Sample; MAX] = unsafe { &*core::ptr::addr_of!(PCS) };
    &all[..n]
}

/// Every interrupt comes here: the frame the core stacked is at MSP, the
/// interrupted code's frame pointer in r7.
#[unsafe(naked)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn DefaultHandler() {
    core::arch::naked_asm!("mrs r0, msp", "mov r1, r7", "b {sample}", sample = sym sample);
}

extern "C" fn sample(frame: *const u32, fp: u32) {
    // SAFETY: TIMER0's interrupt-clear register; the stacked frame's PC.
    unsafe { ((TIMER0 + 0xC) as *mut u32).write_volatile(1) };
    if ON.load(Ordering::Relaxed) {
        let n = TAKEN.load(Ordering::Relaxed);
        if n < MAX {
            // SAFETY: words 5 and 6 of the exception frame are the link
            // register and the return address.
            let (lr, pc) = unsafe { (frame.add(5).read_volatile(), frame.add(6).read_volatile()) };
            let mut chain = [0u32; DEPTH];
            let mut fp = fp;
            for r in chain.iter_mut() {
                // A frame record is word-aligned, in RAM, and the next one
                // is above it (a soft-float leaf may use r7 as a plain
                // register: such a chain ends at once).
                if !fp.is_multiple_of(4) || !RAM.contains(&fp) || !RAM.contains(&(fp + 4)) {
                    break;
                }
                // SAFETY: a word-aligned address inside the RAM.
                let (up, ret) = unsafe {
                    (
                        (fp as *const u32).read_volatile(),
                        ((fp + 4) as *const u32).read_volatile(),
                    )
                };
                *r = ret;
                if up <= fp {
                    break;
                }
                fp = up;
            }
            // SAFETY: only the handler writes, below MAX.
            unsafe { (*core::ptr::addr_of_mut!(PCS))[n] = (pc, lr, chain) };
            TAKEN.store(n + 1, Ordering::Relaxed);
        }
    }
}
