//! One weighing instrument for the fuzz targets, built once (its tables
//! take 657 build steps) and cloned for each input, so that every input
//! starts from the same state (a crash reproduces from its input alone)
//! and reaches the weighing paths: a stable weight is in force, so S, Z,
//! T, the stream and the guidance all answer with a weight.

use elastica_firmware::app::App;
use elastica_firmware::pipeline::{RawSample, Status};
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::sim_source;
use elastica_firmware::storage::Store;
use std::sync::OnceLock;

/// The flash of the fuzzed instrument.
pub type Flash = RamFlash<2048, 1024>;

/// A weighing instrument, its clock (ms) and the sample that keeps it
/// weighing.
pub struct Weighing {
    pub app: App<Flash>,
    pub now_ms: u32,
    pub sample: RawSample,
}

static BASE: OnceLock<(App<Flash>, u32, RawSample)> = OnceLock::new();

/// A clone of the instrument, stable on 6 N of the step-load scenario.
pub fn weighing() -> Weighing {
    let (app, now_ms, sample) = BASE.get_or_init(|| {
        let sc = elastica_sim::scenario("step-load").expect("scenario");
        let cfg = sim_source::config_for(&sc.params);
        let store = Store::new(Flash::new(), 0, 1024).expect("geometry");
        let tables = elastica_core::invert::FrictionInverter::EMPTY;
        let mut app = App::with_factory(store, 1, tables, cfg);
        let mut sim = elastica_sim::Simulator::new(sc.params, sc.timeline, 1).expect("sim");
        let mut tx = [0u8; 4096];
        let (mut now, mut last) = (0, None);
        while let Ok(s) = sim.next_sample() {
            let raw = sim_source::raw_sample(&s);
            now = sim_source::now_ms(&s);
            app.on_sample(now, raw, &mut tx);
            if raw.psi0.is_some() && raw.psie.is_some() {
                last = Some(raw);
            }
            let m = app.last().expect("a measurement");
            if now > 2000 && m.status.has(Status::STABLE) && m.p2_n.is_some() && last.is_some() {
                break;
            }
            assert!(now < 20_000, "the base instrument never weighed stably");
        }
        (app, now, last.expect("a sample with both tips"))
    });
    Weighing {
        app: app.clone(),
        now_ms: *now_ms,
        sample: *sample,
    }
}
