//! Instructions per operation on the emulated Cortex-M4F. Run under QEMU
//! with `-icount shift=0` (one instruction = 1 ns of virtual time), so that
//! SysTick, clocked at the 25 MHz core clock, advances once per 40
//! instructions; `tools/qemu/cost.sh` runs it and prints the table.
#![no_std]
#![no_main]

#[path = "../measure.rs"]
mod measure;
#[path = "../uart.rs"]
#[allow(dead_code)] // the cost run only writes
mod uart;

use core::fmt::Write;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use elastica_core::invert::{
    FrictionInverter, Observation, Readings, fused_with_friction, length_p2,
};
use elastica_core::{Scale, axial_state, equilibrium};
use elastica_firmware::pipeline::{Config, Pipeline};
use elastica_firmware::sim_source::{now_ms, raw_sample};
use elastica_sim::{Simulator, scenario};
use measure::{exit, paint_stack, stack_used, start};

/// Instructions per SysTick count: 1 GHz of virtual instructions over the
/// 25 MHz SysTick clock.
const INSN_PER_TICK: u64 = 40;

/// Instructions taken by `f` (a resolution of 40).
fn cost<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let t0 = SYST::get_current();
    let r = core::hint::black_box(f());
    let t1 = SYST::get_current();
    (
        ((t0.wrapping_sub(t1)) & 0x00FF_FFFF) as u64 * INSN_PER_TICK,
        r,
    )
}

/// Table storage for the two application runs, as a board keeps it.
static TABLES_A: static_cell::ConstStaticCell<FrictionInverter> =
    static_cell::ConstStaticCell::new(FrictionInverter::EMPTY);
static TABLES_B: static_cell::ConstStaticCell<FrictionInverter> =
    static_cell::ConstStaticCell::new(FrictionInverter::EMPTY);

/// The application as a board runs it: made in a static, 200 samples,
/// a configuration change (the per-scale tables rebuilt), 200 samples.
#[inline(never)]
fn run_app() -> Option<u32> {
    use elastica_firmware::app::App;
    use elastica_firmware::ram_flash::RamFlash;
    use elastica_firmware::storage::Store;
    use elastica_proto::config_key as key;
    use elastica_proto::{Frame, Message, encode};
    let store = Store::new(RamFlash::<2048, 1024>::new(), 0, 1024).ok()?;
    let tables = TABLES_A.try_take()?;
    let app = cortex_m::singleton!(
        : App<RamFlash<2048, 1024>, &'static mut FrictionInverter> = App::with_tables(store, 1, tables)
    )?;
    let sc = scenario("step-load")?;
    let mut sim = Simulator::new(sc.params, sc.timeline, 1).ok()?;
    let mut tx = [0u8; 1024];
    let mut frames = 0u32;
    for i in 0..400 {
        let s = sim.next_sample().ok()?;
        if i == 200 {
            let mut req = [0u8; 64];
            let f = Frame {
                seq: 7,
                msg: Message::SetConfig {
                    key: key::B_NM2,
                    value: 0.101,
                },
            };
            let n = encode(&f, &mut req).ok()?;
            frames += (app.on_bytes(now_ms(&s), &req[..n], &mut tx) > 0) as u32;
        }
        let _ = app.on_sample(now_ms(&s), raw_sample(&s), &mut tx);
    }
    Some(frames)
}

/// Only the board's start: the App made into a static.
#[inline(never)]
fn make_app() -> bool {
    use elastica_firmware::app::App;
    use elastica_firmware::ram_flash::RamFlash;
    use elastica_firmware::storage::Store;
    let Ok(store) = Store::new(RamFlash::<2048, 1024>::new(), 0, 1024) else {
        return false;
    };
    let Some(tables) = TABLES_B.try_take() else {
        return false;
    };
    cortex_m::singleton!(
        : App<RamFlash<2048, 1024>, &'static mut FrictionInverter> = App::with_tables(store, 2, tables)
    )
    .is_some()
}

/// The plain baseline: bisection on core's forward model for a_eq(P2) = a.
fn bisect_p2(s: &Scale, a: f64) -> f64 {
    let (mut lo, mut hi) = (4.5, 60.0);
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        match equilibrium(s, mid) {
            Ok(e) if e.a_eq_m < a => lo = mid,
            Ok(_) => hi = mid,
            Err(_) => lo = mid,
        }
    }
    0.5 * (lo + hi)
}

#[entry]
fn main() -> ! {
    let mut out = start();
    let _ = writeln!(
        out,
        "# instructions per call on the emulated Cortex-M4F (resolution 40)"
    );

    // Calibration: 100,000 iterations of a 4-instruction loop.
    let (n, _) = cost(|| {
        for _ in 0..100_000u32 {
            cortex_m::asm::nop();
        }
    });
    let _ = writeln!(out, "calibration_loop_100k {n}");

    let Ok(s) = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1) else {
        exit(1)
    };
    let a = 0.278_240_709_009_155; // P2 = 8 N
    let (n, p) = cost(|| length_p2(&s, a));
    let _ = writeln!(out, "core_length_p2 {n} p2={:?}", p.ok());
    let (n, p) = cost(|| bisect_p2(&s, a));
    let _ = writeln!(out, "naive_bisection_forward {n} p2={p}");
    let (n, e) = cost(|| equilibrium(&s, 8.0));
    let _ = writeln!(out, "core_equilibrium {n} a={:?}", e.ok().map(|e| e.a_eq_m));

    // Peak stack of the application, made and reconfigured as on a board.
    let sp = paint_stack();
    let replied = run_app();
    let _ = writeln!(
        out,
        "app_stack_peak_bytes {} (reconfigured: {:?})",
        stack_used(sp),
        replied
    );
    let sp = paint_stack();
    let ok = make_app();
    let _ = writeln!(out, "app_start_stack_bytes {} {ok}", stack_used(sp));
    let sp = paint_stack();
    let ok = Scale::new(0.5, 5.0, 0.1, 0.5, 0.1)
        .map(|s| core::hint::black_box(FrictionInverter::new(&s)).has_tables());
    let _ = writeln!(
        out,
        "friction_inverter_new_stack_bytes {} {:?}",
        stack_used(sp),
        ok
    );
    let sp = paint_stack();
    let ok = Pipeline::new(Config::default()).map(|p| core::hint::black_box(p).config().p1_n);
    let _ = writeln!(
        out,
        "pipeline_new_stack_bytes {} {:?}",
        stack_used(sp),
        ok.ok()
    );
    let sp = paint_stack();
    let ok = scenario("step-load")
        .and_then(|sc| Simulator::new(sc.params, sc.timeline, 1).ok())
        .map(|mut sim| sim.next_sample().is_ok());
    let _ = writeln!(out, "simulator_stack_bytes {} {:?}", stack_used(sp), ok);

    // The friction-aware fit: exact, and from the per-scale tables.
    let (n, fast) = cost(|| FrictionInverter::new(&s));
    let _ = writeln!(out, "friction_tables_build {n}");
    // The same build in steps, as the pipeline does it (one per sample).
    let mut fast = fast;
    fast.start_build(&s);
    let (mut steps, mut worst_step) = (0u32, 0u64);
    loop {
        let (n, more) = cost(|| fast.build_step());
        steps += 1;
        worst_step = worst_step.max(n);
        if !more {
            break;
        }
    }
    let _ = writeln!(
        out,
        "friction_tables_build_steps {steps} worst_step {worst_step}"
    );
    let Ok(x) = axial_state(&s, 8.0, 0.27) else {
        exit(1)
    };
    let o = |v, sd| {
        Some(Observation {
            value: v,
            sigma: sd,
        })
    };
    let r = Readings {
        psi0_rad: o(x.psi0_rad + 3e-4, 1e-3),
        psie_rad: o(x.psie_rad - 2e-4, 1e-3),
        a_eq_m: o(0.27 + 5e-5, 1e-4),
    };
    let (n, f) = cost(|| fused_with_friction(&s, &r));
    let _ = writeln!(
        out,
        "friction_fit_exact {n} p2={:?}",
        f.ok().map(|f| f.p2_n)
    );
    let (n, f) = cost(|| fast.fit(&r));
    let _ = writeln!(
        out,
        "friction_fit_tables {n} p2={:?}",
        f.as_ref().ok().map(|f| (f.p2_n, f.iterations))
    );
    // As the pipeline calls it: started at the previous sample's length.
    let hint = f.ok().map(|f| f.a_eq_m + 2e-6);
    let (n, f) = cost(|| fast.fit_near(&r, hint));
    let _ = writeln!(
        out,
        "friction_fit_tables_warm {n} p2={:?}",
        f.as_ref().ok().map(|f| (f.p2_n, f.iterations))
    );
    let hint = f.as_ref().ok().map(|f| f.a_eq_m + 1e-4);
    let (n, f) = cost(|| fast.fit_near(&r, hint));
    let _ = writeln!(
        out,
        "friction_fit_tables_jump {n} p2={:?}",
        f.ok().map(|f| (f.p2_n, f.iterations))
    );
    // A configuration change, in parts.
    let cfg = Config::default();
    let (n, _) = cost(|| core::hint::black_box(&cfg).validate().is_ok());
    let _ = writeln!(out, "config_validate {n}");
    let (n, _) = cost(|| {
        let c = core::hint::black_box(&cfg);
        Scale::new(c.alpha_rad, c.p1_n, c.b_nm2, c.lbar_m, c.l_star_m).is_ok()
    });
    let _ = writeln!(out, "config_validate_scale_part {n}");
    let mut changed = cfg;
    changed.b_nm2 *= 1.0001;
    let (n, _) = cost(|| core::hint::black_box(&cfg).keeps_zero_tare(&changed));
    let _ = writeln!(out, "config_keeps_zero_tare {n}");
    {
        use elastica_firmware::ram_flash::RamFlash;
        use elastica_firmware::record::{self, KeySet};
        use elastica_firmware::storage::{MAX_ITEMS, Store};
        let z = elastica_firmware::pipeline::ZeroTare::default();
        let mut items = heapless::Vec::<(u8, f64), MAX_ITEMS>::new();
        let (n, _) = cost(|| {
            for i in record::items(&cfg, KeySet::ALL, &z) {
                let _ = items.push(i);
            }
        });
        let _ = writeln!(out, "config_items {n}");
        if let Ok(mut store) = Store::new(RamFlash::<8192, 4096>::new(), 0, 4096) {
            let _ = store.reload();
            let (n, _) = cost(|| store.commit(&items).is_ok());
            let _ = writeln!(out, "store_commit_whole {n}");
            items.clear();
            for i in record::items(&changed, KeySet::ALL, &z) {
                let _ = items.push(i);
            }
            let (n, _) = cost(|| store.commit(&items).is_ok());
            let _ = writeln!(out, "store_commit_one_change {n}");
        }
    }
    if let Ok(mut p) = Pipeline::new(cfg) {
        let (n, _) = cost(|| p.reconfigure(changed).is_ok());
        let _ = writeln!(out, "pipeline_reconfigure {n}");
    }
    let (n, _) = cost(|| libm::cos(core::hint::black_box(0.7f64)));
    let _ = writeln!(out, "libm_cos_f64 {n}");
    let (n, _) = cost(|| core::hint::black_box(0.7f64) / core::hint::black_box(0.3f64));
    let _ = writeln!(out, "f64_divide {n}");
    let v = core::hint::black_box(0.7f64);
    let (n, _) = cost(|| libm::sincos(core::hint::black_box(v)));
    let _ = writeln!(out, "libm_sincos_f64 {n}");
    let (n, _) = cost(|| libm::sqrt(core::hint::black_box(v)));
    let _ = writeln!(out, "libm_sqrt_f64 {n}");
    let (n, _) = cost(|| {
        let mut p = core::hint::black_box(1.0f64);
        for _ in 0..100 {
            p = p * v + 0.3;
        }
        p
    });
    let _ = writeln!(out, "f64_multiply_add_x100 {n}");

    // The pipeline at 1 kHz on a settled plateau of the step-load scenario.
    let Some(sc) = scenario("step-load") else {
        exit(1)
    };
    let Ok(mut sim) = Simulator::new(sc.params, sc.timeline, 1) else {
        exit(1)
    };
    let Ok(mut pipe) = Pipeline::new(Config::default()) else {
        exit(1)
    };
    // The settled plateau (1.0 to 1.5 s), then across the 0.5 N step at
    // 2 s (1.9 to 2.6 s: the step found, the filters restarted, the
    // weight stable again).
    let (mut total, mut worst, mut count, mut sim_total) = (0u64, 0u64, 0u64, 0u64);
    let (mut step_total, mut step_worst, mut step_count) = (0u64, 0u64, 0u64);
    let (mut guide_total, mut guide_worst, mut guide_count) = (0u64, 0u64, 0u64);
    for i in 0..2600u32 {
        let (ns, sample) = cost(|| sim.next_sample());
        let Ok(sample) = sample else { exit(1) };
        let (n, m) = cost(|| pipe.on_sample(now_ms(&sample), raw_sample(&sample)));
        if (1000..1500).contains(&i) {
            total += n;
            worst = worst.max(n);
            count += 1;
            sim_total += ns;
            // The guidance back to balance, as a stream at 10 Hz asks.
            if i % 100 == 0 {
                let (g, _) = cost(|| pipe.guidance());
                guide_total += g;
                guide_worst = guide_worst.max(g);
                guide_count += 1;
            }
            if i == 1499 {
                let _ = writeln!(out, "# last weight {:?} N", m.p2_n);
            }
        }
        if i >= 1900 {
            step_total += n;
            step_worst = step_worst.max(n);
            step_count += 1;
            if i == 2599 {
                let _ = writeln!(
                    out,
                    "# weight after the step {:?} N, stable {}",
                    m.p2_n,
                    m.status.0 & 1
                );
            }
        }
    }
    let _ = writeln!(out, "pipeline_update_mean {}", total / count.max(1));
    let _ = writeln!(out, "pipeline_update_max {worst}");
    let _ = writeln!(
        out,
        "pipeline_update_across_step_mean {}",
        step_total / step_count.max(1)
    );
    let _ = writeln!(out, "pipeline_update_across_step_max {step_worst}");
    let _ = writeln!(out, "simulator_sample_mean {}", sim_total / count.max(1));
    let _ = writeln!(out, "guidance_mean {}", guide_total / guide_count.max(1));
    let _ = writeln!(out, "guidance_max {guide_worst}");
    exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(1)
}
