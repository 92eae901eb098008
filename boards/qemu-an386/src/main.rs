//! The elastica scale firmware on QEMU's `mps2-an386` (Cortex-M4F): the
//! unchanged application at the real board's 1 kHz, its sensor samples
//! handed over by the host in lockstep (a feed file over semihosting,
//! `feed.bin` in QEMU's working directory, that `tools/qemu/run.sh`
//! writes from the simulator: the emulated CPU runs only the firmware, as
//! on a hardware-in-the-loop rig), the CMSDK UART0 (0x40004000) as the
//! host link, SysTick as the millisecond clock and the configuration in
//! RAM flash. Board code only: wiring, no measurement logic.
#![no_std]
#![no_main]

mod feed;
mod uart;

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::storage::Store;
use static_cell::ConstStaticCell;

/// The MPS2 system clock (Hz).
const SYSCLK_HZ: u32 = 25_000_000;
/// Flash for the configuration: two 1 KiB slots.
const SECTOR: usize = 1024;
/// Device id reported by Identify.
const DEVICE_ID: u64 = 0x0E1A_5386;

static MILLIS: AtomicU32 = AtomicU32::new(0);
/// Storage of the pipeline's per-scale tables, all zero bytes (in .bss,
/// as on the STM32 board).
static TABLES: ConstStaticCell<FrictionInverter> =
    // SAFETY: all zero bytes are a valid FrictionInverter: const
    // evaluation checks the value of a static and refuses an invalid one;
    // the pipeline builds the tables in it before it reads them.
    ConstStaticCell::new(unsafe { core::mem::MaybeUninit::zeroed().assume_init() });

#[exception]
fn SysTick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

#[entry]
fn main() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        halt()
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(SYSCLK_HZ / 1000 - 1);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();
    cp.SYST.enable_interrupt();
    // SAFETY: UART0 of the MPS2 memory map, driven only here.
    let mut uart = unsafe { uart::Uart::new(0x4000_4000) };

    // The instrument the feed was recorded on (its configuration over
    // the defaults).
    let Ok((mut feed, cfg)) = feed::Feed::open(b"feed.bin\0") else {
        halt()
    };
    let Ok(store) = Store::new(RamFlash::<{ 2 * SECTOR }, SECTOR>::new(), 0, SECTOR as u32) else {
        halt()
    };
    // The per-scale tables (16 KiB) in a zero-initialised static, as on a
    // real board.
    let Some(tables) = TABLES.try_take() else {
        halt()
    };
    let mut app = App::with_factory(store, DEVICE_ID, tables, cfg);
    app.set_board("qemu-an386");
    let mut tx = [0u8; 1024];
    let mut fed = [0u8; elastica_firmware::feed::MAX_BYTES];
    // The application's clock is the feed's time of the latest sample.
    let mut last: Option<elastica_firmware::feed::Tick> = None;
    let mut last_ms = MILLIS.load(Ordering::Relaxed);
    loop {
        // Host bytes first: the UART holds one byte at a time.
        let t_app_ms = last.map_or(0, |t| t.t_ms);
        while let Some(b) = uart.read() {
            let n = app.on_bytes(t_app_ms, &[b], &mut tx);
            uart.write_all(&tx[..n]);
            if app.take_reset() {
                // The reply is out (the UART is polled to completion).
                cortex_m::peripheral::SCB::sys_reset();
            }
        }
        let now = MILLIS.load(Ordering::Relaxed);
        if now == last_ms {
            // Nothing due: the weighing tables (after start or a new
            // configuration), a step at a time.
            app.background();
            continue;
        }
        // One sample per millisecond; those a late loop missed are
        // skipped, as a board misses them. Past the feed's end the last
        // sample holds (the rod at rest as the feed left it).
        let mut tick = None;
        for _ in 0..now.wrapping_sub(last_ms) {
            match feed.next(&mut fed) {
                Ok(t) => tick = Some(t),
                Err(feed::Stop::End) => break,
                Err(_) => halt(),
            }
        }
        last_ms = now;
        let Some(t) = tick.or(last.map(|t| elastica_firmware::feed::Tick {
            t_ms: t.t_ms.wrapping_add(1),
            n_bytes: 0,
            ..t
        })) else {
            halt()
        };
        last = Some(t);
        // The feed's own host bytes (none in a feed for a live host).
        let n = app.on_bytes(t.t_ms, &fed[..t.n_bytes as usize], &mut tx);
        uart.write_all(&tx[..n]);
        let n = app.on_sample(t.t_ms, t.raw, &mut tx);
        uart.write_all(&tx[..n]);
    }
}

/// Stops in a low-power loop (an unrecoverable start-up error).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    halt()
}
