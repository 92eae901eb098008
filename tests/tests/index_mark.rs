//! The length encoder's index mark: learned at the first pass after the
//! instrument was homed at a stop, stored with the configuration, and from
//! the next start on a pass over the mark homes the instrument (no push to
//! the stop); a count lost mid-travel comes back at the mark. Against the
//! simulator's truth, through the application and its store.

mod common;
use common::{SECTOR, SimFlash};
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::sim_source::{config_for, now_ms, raw_sample};
use elastica_firmware::storage::Store;
use elastica_sim::{EventKind, SimParams, Simulator, Timeline, scenario};

type Scale = App<SimFlash, Box<FrictionInverter>>;

fn app(flash: SimFlash, factory: elastica_firmware::pipeline::Config) -> Scale {
    let store = Store::new(flash, 0, 2 * SECTOR as u32).unwrap();
    App::with_factory(store, 1, Box::new(FrictionInverter::EMPTY), factory)
}

/// The homing scenario's rod with an index mark at 0.1 m.
fn params() -> SimParams {
    let mut p = scenario("homing").unwrap().params;
    p.quad.index_at_m = 0.1;
    p
}

/// The centre of the index mark's count cell (m).
fn mark_m(p: &SimParams) -> f64 {
    let c = p.quad.counts_per_m;
    ((0.1 * c).floor() + 0.5) / c
}

#[test]
fn the_mark_is_learned_after_homing_stored_and_homes_after_a_restart() {
    let p = params();
    let mut factory = config_for(&p);
    factory.index_a_m = -1.0; // not learned yet
    let mut scale = app(SimFlash::new(), factory);
    // Power-up mid-travel, to the weight's stop from 1 s (over the mark,
    // unreferenced: nothing learned), homed there by the switch, back to
    // the balance from 8 s (over the mark again: learned).
    let mut sim = Simulator::new(p, scenario("homing").unwrap().timeline, 4).unwrap();
    let mut tx = [0u8; 4096];
    let (mut homed_s, mut learned_s) = (None, None);
    loop {
        let s = sim.next_sample().unwrap();
        if s.t_s > 14.0 {
            break;
        }
        scale.on_sample(now_ms(&s), raw_sample(&s), &mut tx);
        if scale.pipeline().homed() {
            homed_s.get_or_insert(s.t_s);
        }
        if scale.pipeline().config().index_a_m >= 0.0 {
            learned_s.get_or_insert(s.t_s);
        }
    }
    let (homed, learned) = (homed_s.unwrap(), learned_s.unwrap());
    assert!(
        (4.5..5.5).contains(&homed),
        "homed at the stop at {homed} s"
    );
    // From the stop at 8 s, 0.1 m at 5 cm/s.
    assert!((9.8..10.3).contains(&learned), "learned at {learned} s");
    let want = mark_m(&p);
    let got = scale.pipeline().config().index_a_m;
    assert!((got - want).abs() < 1e-9, "learned {got} m, mark {want} m");

    // A restart: the store has the mark; the counter starts at 0 again
    // with the rod at its balance (0.2 m). A hand slides it over the mark
    // and back, never near a stop.
    let flash = scale.into_store().release();
    // (The factory configuration, which does not know the mark, is what
    // an empty store would give.)
    let mut scale = app(flash, factory);
    assert_eq!(scale.pipeline().config().index_a_m, got, "stored");
    assert!(!scale.pipeline().homed());
    let mut t = Timeline::default();
    t.push(
        1.0,
        EventKind::MoveRod {
            to_m: 0.05,
            speed_m_per_s: 0.05,
        },
    );
    t.push(
        4.0,
        EventKind::Recentre {
            speed_m_per_s: 0.05,
        },
    );
    let mut sim = Simulator::new(p, t, 5).unwrap();
    let (mut homed_s, mut weights_before, mut checked) = (None, 0, 0);
    loop {
        let s = sim.next_sample().unwrap();
        if s.t_s > 10.0 {
            break;
        }
        assert!(s.truth.a_m > 0.04, "never near the stop");
        scale.on_sample(now_ms(&s), raw_sample(&s), &mut tx);
        let m = scale.last().unwrap();
        if scale.pipeline().homed() {
            homed_s.get_or_insert(s.t_s);
        } else if m.p2_n.is_some() {
            weights_before += 1;
        }
        if s.t_s > 8.0 && m.status.has(elastica_firmware::pipeline::Status::STABLE) {
            let (p2, sigma) = (m.p2_n.unwrap(), m.sigma_n.unwrap());
            assert!((p2 - s.truth.p2_n).abs() < 3.0 * sigma, "{p2} +- {sigma}");
            checked += 1;
        }
    }
    assert_eq!(weights_before, 0, "no weight before the mark");
    // From 0.2 m at 1 s, 0.1 m at 5 cm/s: over the mark at 3 s.
    let homed = homed_s.unwrap();
    assert!(
        (2.8..3.3).contains(&homed),
        "homed at the mark at {homed} s"
    );
    assert!(checked > 1000, "{checked} stable readings after");
}

/// With the mark known, a count lost while the rod runs (unreferenced)
/// comes back at the next pass over the mark, and a count that has slipped
/// is put right there.
#[test]
fn a_reference_lost_mid_travel_comes_back_at_the_mark() {
    use elastica_firmware::pipeline::{Pipeline, RawSample};
    let p = params();
    let cfg = config_for(&p);
    let mut pipe = Pipeline::new(cfg).unwrap();
    let mut sim = Simulator::new(p, Timeline::default(), 2).unwrap();
    // Not homed; a pass over the mark (latched count 700 at 0.1 m, from a
    // counter that started at 0 elsewhere) references it.
    let mut s = sim.next_sample().unwrap();
    let feed = |pipe: &mut Pipeline, s: &elastica_sim::Sample, count: i32, index| {
        let mut raw: RawSample = raw_sample(s);
        raw.quad_count = count;
        raw.quad_index = index;
        pipe.on_sample(now_ms(s), raw)
    };
    feed(&mut pipe, &s, 700, None);
    assert!(!pipe.homed());
    s = sim.next_sample().unwrap();
    feed(&mut pipe, &s, 700, Some(700));
    assert!(pipe.homed());
    let cpm = p.quad.counts_per_m;
    let at = |pipe: &Pipeline, c: i32| pipe.length_of(c).unwrap();
    assert!((at(&pipe, 700) - mark_m(&p)).abs() < 1e-12);
    assert!((at(&pipe, 1700) - (mark_m(&p) + 1000.0 / cpm)).abs() < 1e-9);
    // The count slips by 3 (the mark now latches 703): put right.
    s = sim.next_sample().unwrap();
    feed(&mut pipe, &s, 703, Some(703));
    assert!((at(&pipe, 703) - mark_m(&p)).abs() < 1e-12);
}

/// An index pulse four counts wide (an ungated Z): the rod slides down
/// over the mark, then back up. Taken as the board takes it (the rising
/// capture counting up, the falling one counting down: the same physical
/// edge), both passes find the mark at one count and the reference never
/// moves. Taken on the rising edge alone, the two passes would disagree by
/// three counts and the reference would move at each.
#[test]
fn a_wide_index_pulse_gives_one_mark_in_both_directions() {
    use elastica_firmware::pipeline::Pipeline;
    let sc = scenario("index-mark").unwrap();
    let mut p = sc.params;
    p.quad.index_width_counts = 4;
    let cfg = config_for(&p);
    let run = |rising_only: bool| {
        let mut pipe = Pipeline::new(cfg).unwrap();
        let mut sim = Simulator::new(p, sc.timeline, 3).unwrap();
        let mut refs = Vec::new();
        let mut worst: f64 = 0.0;
        loop {
            let s = sim.next_sample().unwrap();
            if s.t_s > 11.0 {
                break;
            }
            let mut raw = raw_sample(&s);
            if rising_only {
                raw.quad_index = s.quad_index.map(|c| c as i32);
            }
            pipe.on_sample(now_ms(&s), raw);
            if let Some(a0) = pipe.length_of(0) {
                if refs.last() != Some(&a0) {
                    refs.push(a0);
                }
                let a = pipe.length_of(s.quad_counter as i32).unwrap();
                worst = worst.max((a - s.truth.a_m).abs());
            }
        }
        (refs, worst)
    };
    let (refs, worst) = run(false);
    assert_eq!(refs.len(), 1, "the reference moved: {refs:?}");
    let count_m = 1.0 / p.quad.counts_per_m;
    assert!(worst <= count_m, "{worst} m off the truth");
    let (refs, _) = run(true);
    assert!(refs.len() > 1, "the rising edge alone: {refs:?}");
}
