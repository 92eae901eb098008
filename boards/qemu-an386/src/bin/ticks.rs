//! Instructions per 1 kHz tick of the application alone, on the emulated
//! Cortex-M4F built as the STM32 image is (opt-level "s"), fed a
//! conformance case in lockstep (`feed.bin`, `elastica_firmware::feed`:
//! the simulator ran on the host). `tools/qemu/ticks.sh` writes the feeds
//! and runs it under `-icount shift=0`, where SysTick at the 25 MHz core
//! clock counts once per 40 instructions.
//!
//! A tick's work is what a board's loop does for one sample before it
//! looks at the clock again: the host bytes of that millisecond
//! (requests, MT-SICS), the sample (the pipeline's update, the stream's
//! frames, what MT-SICS owes) and one background step (the table build
//! after a configuration change), plus the time the F411's flash would
//! stall the CPU for what the store programmed and erased in it
//! (`charged`). Prints one line of `name value` pairs.
#![no_std]
#![no_main]

#[path = "../charged.rs"]
mod charged;
#[path = "../feed.rs"]
mod feed;
#[path = "../measure.rs"]
mod measure;
#[cfg(feature = "profile")]
#[path = "../profile.rs"]
mod profile;
#[path = "../uart.rs"]
#[allow(dead_code)] // the count only writes
mod uart;

use core::fmt::Write;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::storage::Store;
use elastica_firmware::tx_queue::TxQueue;
use measure::{exit, paint_stack, stack_used, start};
use static_cell::ConstStaticCell;

/// The budget of one tick's work (instructions): about half of the 1 ms
/// tick at the board's 96 MHz. `ticks.sh` judges by the value this
/// prints.
const BUDGET: u64 = 50_000;
/// Instructions per SysTick count: 1 GHz of virtual instructions over the
/// 25 MHz SysTick clock.
const INSN_PER_COUNT: u64 = 40;
/// The store's two sectors (the F411's are 128 KiB: a run never fills
/// one, as a day at the bench does not).
const SECTOR: usize = 16 * 1024;
type Flash = RamFlash<{ 2 * SECTOR }, SECTOR>;
type Board = App<charged::Charged<&'static mut Flash>, &'static mut FrictionInverter>;

static FLASH: ConstStaticCell<Flash> = ConstStaticCell::new(RamFlash::new());
static TABLES: ConstStaticCell<FrictionInverter> = ConstStaticCell::new(FrictionInverter::EMPTY);

/// What the profile (feature `profile`) samples: the ticks from
/// `PROFILE_FROM_MS` to `PROFILE_TO_MS` (build-time variables), and of
/// each the parts `PROFILE_PARTS` names (`bytes`, `sample`, `background`;
/// all when unset).
#[cfg(feature = "profile")]
fn profiled(t_ms: u32, part: &str) -> bool {
    let num = |v: Option<&str>, d: u32| v.and_then(|s| s.parse().ok()).unwrap_or(d);
    let from = num(option_env!("PROFILE_FROM_MS"), 0);
    let to = num(option_env!("PROFILE_TO_MS"), u32::MAX);
    let parts = option_env!("PROFILE_PARTS").unwrap_or("bytes,sample,background");
    (from..=to).contains(&t_ms) && parts.split(',').any(|p| p == part)
}

/// Turns the profile on for one part of a tick.
fn profile_part(_t_ms: u32, _part: &str) {
    #[cfg(feature = "profile")]
    profile::set(profiled(_t_ms, _part));
}

/// The SysTick counter now.
fn now() -> u32 {
    SYST::get_current()
}

/// Instructions between two SysTick readings (it counts down, 24 bits).
fn since(t0: u32) -> u64 {
    ((t0.wrapping_sub(now())) & 0x00FF_FFFF) as u64 * INSN_PER_COUNT
}

/// The worst tick and what it was made of.
#[derive(Default, Clone, Copy)]
struct Worst {
    total: u64,
    t_ms: u32,
    bytes: u64,
    sample: u64,
    background: u64,
    stall: u64,
}

#[entry]
fn main() -> ! {
    let sp = paint_stack();
    run(sp)
}

#[inline(never)]
fn run(sp: usize) -> ! {
    let mut out = start();
    #[cfg(feature = "profile")]
    profile::start();
    let (mut feed, cfg) = match feed::Feed::open(b"feed.bin\0") {
        Ok(f) => f,
        Err(e) => {
            let _ = writeln!(out, "error: feed.bin: {e:?}");
            exit(1)
        }
    };
    let (Some(flash), Some(tables)) = (FLASH.try_take(), TABLES.try_take()) else {
        exit(1)
    };
    let Ok(store) = Store::new(charged::Charged::new(flash), 0, SECTOR as u32) else {
        exit(1)
    };
    // As the STM32 board makes it: in a static, its buffers on the stack.
    let Some(app) = cortex_m::singleton!(: Board = App::unstarted(store, 1, tables, cfg)) else {
        exit(1)
    };
    app.start();
    let mut tx = [0u8; 512];
    let mut queue = TxQueue::<1024>::new();
    let mut bytes = [0u8; elastica_firmware::feed::MAX_BYTES];
    let (mut n, mut sum, mut over, mut bg_worst) = (0u64, 0u64, 0u64, 0u64);
    let mut worst = Worst::default();
    let (mut stall_most, mut work_worst, mut work_at) = (0u64, 0u64, 0u32);
    // Per part: its worst, and the ticks over the budget it was the
    // largest part of.
    let (mut part_worst, mut over_by) = ([0u64; 4], [0u64; 4]);
    let mut sample_at = 0u32;
    let end = loop {
        let tick = match feed.next(&mut bytes) {
            Ok(t) => t,
            Err(e) => break e,
        };
        let flash0 = charged::counts();
        profile_part(tick.t_ms, "bytes");
        let t0 = now();
        let k = tick.n_bytes as usize;
        let m = app.on_bytes(tick.t_ms, &bytes[..k], &mut tx);
        if !queue.push(&tx[..m]) {
            app.note_dropped();
        }
        let c_bytes = since(t0);
        profile_part(tick.t_ms, "sample");
        let t1 = now();
        let m = app.on_sample(tick.t_ms, tick.raw, &mut tx);
        if !queue.push(&tx[..m]) {
            app.note_dropped();
        }
        let c_sample = since(t1);
        profile_part(tick.t_ms, "background");
        let t2 = now();
        app.background();
        let c_bg = since(t2);
        profile_part(tick.t_ms, "");
        let flash1 = charged::counts();
        let (stall, most) = charged::stall(flash1.0 - flash0.0, flash1.1 - flash0.1);
        // The line is drained outside the count (a board's UART does it).
        queue.drain(|_| true);
        let total = c_bytes + c_sample + c_bg + stall;
        n += 1;
        sum += total;
        over += (total > BUDGET) as u64;
        let parts = [c_bytes, c_sample, c_bg, stall];
        let mut largest = 0;
        if c_sample > part_worst[1] {
            sample_at = tick.t_ms;
        }
        for (i, p) in parts.iter().enumerate() {
            part_worst[i] = part_worst[i].max(*p);
            if *p > parts[largest] {
                largest = i;
            }
        }
        if total > BUDGET {
            over_by[largest] += 1;
            if option_env!("TICKS_OVER").is_some() {
                let _ = writeln!(
                    out,
                    "over {} {c_bytes} {c_sample} {c_bg} {stall}",
                    tick.t_ms
                );
            }
        }
        bg_worst = bg_worst.max(c_bg);
        if c_bytes + c_sample + c_bg > work_worst {
            work_worst = c_bytes + c_sample + c_bg;
            work_at = tick.t_ms;
        }
        stall_most = stall_most.max(most);
        if total > worst.total {
            worst = Worst {
                total,
                t_ms: tick.t_ms,
                bytes: c_bytes,
                sample: c_sample,
                background: c_bg,
                stall,
            };
        }
    };
    if end != feed::Stop::End {
        let _ = writeln!(out, "error: feed.bin: {end:?}");
        exit(1)
    }
    #[cfg(feature = "profile")]
    for (pc, lr, chain) in profile::samples() {
        let _ = write!(out, "pc {pc:08x} {lr:08x}");
        for r in chain.iter().take_while(|r| **r != 0) {
            let _ = write!(out, " {r:08x}");
        }
        let _ = writeln!(out);
    }
    let (words, erases) = charged::counts();
    let _ = writeln!(
        out,
        "ticks {n} budget {BUDGET} mean {} worst {} worst_at_ms {} worst_bytes {} worst_sample {} worst_background {} worst_stall {} over_budget {over} work_worst {work_worst} work_at_ms {work_at} background_worst {bg_worst} flash_words {words} erases {erases} stall_most {stall_most} stack_bytes {} dropped {} bytes_worst {} sample_worst {} sample_at_ms {sample_at} stall_worst {} over_by_bytes {} over_by_sample {} over_by_background {} over_by_stall {}",
        sum / n.max(1),
        worst.total,
        worst.t_ms,
        worst.bytes,
        worst.sample,
        worst.background,
        worst.stall,
        stack_used(sp),
        app.dropped(),
        part_worst[0],
        part_worst[1],
        part_worst[3],
        over_by[0],
        over_by[1],
        over_by[2],
        over_by[3],
    );
    exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(1)
}
