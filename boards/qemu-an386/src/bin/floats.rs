//! The digest of f64 arithmetic on awkward operands as this image computes
//! it (libgcc's routines where `firmware/build.rs` links them), printed as
//! `float_digest HEX` for `tools/qemu/test.sh` to compare with the host's
//! (`cargo run -p elastica-tests --bin float_digest`): the routines give
//! IEEE-754's results bit for bit.
#![no_std]
#![no_main]

#[path = "../../../../tests/src/float_digest.rs"]
mod float_digest;
#[path = "../measure.rs"]
#[allow(dead_code)] // only the output and the exit
mod measure;
#[path = "../uart.rs"]
#[allow(dead_code)] // only writes
mod uart;

use core::fmt::Write;
use cortex_m_rt::entry;

/// Operand pairs of the digest (the host's binary uses the same).
const PAIRS: u32 = 20_000;

#[entry]
fn main() -> ! {
    let mut out = measure::start();
    // As the firmware's f64 code: through the linked routines, not folded.
    let d = float_digest::digest(core::hint::black_box(PAIRS));
    let _ = writeln!(out, "float_digest {d:016x}");
    measure::exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    measure::exit(1)
}
