//! The elastica scale firmware on QEMU's `mps2-an386` (Cortex-M4F): the
//! unchanged application, the simulator as sensor source, the CMSDK UART0
//! (0x40004000) as the host link, SysTick as the millisecond clock and the
//! configuration in RAM flash. Board code only: wiring, no measurement logic.
#![no_std]
#![no_main]

mod uart;

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::sim_source::{now_ms, raw_sample};
use elastica_firmware::storage::Store;
use elastica_sim::{Simulator, scenario};
use static_cell::ConstStaticCell;

/// The MPS2 system clock (Hz).
const SYSCLK_HZ: u32 = 25_000_000;
/// Flash for the configuration: two 1 KiB slots.
const SECTOR: usize = 1024;
/// The scenario the emulated scale runs (a weighing sequence).
const SCENARIO: &str = "weight-sequence";
/// Sensor samples per simulated second.
const SAMPLE_RATE_HZ: f64 = 50.0;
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

    let Ok(store) = Store::new(RamFlash::<{ 2 * SECTOR }, SECTOR>::new(), 0, SECTOR as u32) else {
        halt()
    };
    // The per-scale tables (16 KiB) in a zero-initialised static, as on a
    // real board.
    let Some(tables) = TABLES.try_take() else {
        halt()
    };
    let mut app = App::with_tables(store, DEVICE_ID, tables);
    let Some(sc) = scenario(SCENARIO) else { halt() };
    // The pipeline's software double arithmetic costs more per update than
    // the emulated CPU gives at 1 kHz: sample at SAMPLE_RATE_HZ (the
    // dynamics keep their own 1 ms step).
    let mut params = sc.params;
    params.sample_rate_hz = SAMPLE_RATE_HZ;
    let Ok(mut sim) = Simulator::new(params, sc.timeline, 1) else {
        halt()
    };
    let mut tx = [0u8; 1024];
    // The application's clock is the simulated time of the latest sample.
    let mut t_app_ms = 0;
    loop {
        // Host bytes first: the UART holds one byte at a time.
        // Bytes of a frame follow each other closely: keep reading until the
        // line has been quiet for 2 ms.
        let mut last_byte = None;
        loop {
            let t = MILLIS.load(Ordering::Relaxed);
            if let Some(b) = uart.read() {
                let n = app.on_bytes(t_app_ms, &[b], &mut tx);
                uart.write_all(&tx[..n]);
                if app.take_reset() {
                    // The reply is out (the UART is polled to completion).
                    cortex_m::peripheral::SCB::sys_reset();
                }
                last_byte = Some(t);
            } else if last_byte.is_none_or(|t0: u32| t.wrapping_sub(t0) >= 2) {
                break;
            }
        }
        let now = MILLIS.load(Ordering::Relaxed);
        // Sensor ticks that are due (the simulated clock follows SysTick,
        // and falls behind if the CPU cannot keep up).
        if (sim.time_s() * 1000.0) as u32 > now {
            // Nothing due: the weighing tables (after start or a new
            // configuration), a step at a time.
            app.background();
            continue;
        }
        match sim.next_sample() {
            Ok(s) => {
                t_app_ms = now_ms(&s);
                let n = app.on_sample(t_app_ms, raw_sample(&s), &mut tx);
                uart.write_all(&tx[..n]);
                // The simulator leaves this board no idle time: a few more
                // table-build steps per sample (each at most 350,000
                // instructions, a third of one simulator sample).
                for _ in 0..8 {
                    if !app.background() {
                        break;
                    }
                }
            }
            Err(_) => halt(),
        }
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
