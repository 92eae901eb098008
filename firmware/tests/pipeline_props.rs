//! The pipeline on arbitrary input: whatever the sensors say, in whatever
//! order and timing, no panic, no NaN or infinity, a sigma with every
//! weight, `no_weight` exactly when there is none, and every status word
//! keeps the rules of `elastica_proto::status`.

use elastica_firmware::pipeline::{AngleSample, Config, Pipeline, RawSample, Status};
use proptest::prelude::*;

/// One tick: angle samples near the reference instrument's angles (so that
/// the weight is often computed) or anywhere, a count that drifts, jumps
/// or sticks, invalid transitions now and then, a clock that advances by
/// 0 to 50 ms.
/// One tick's input: (psi0 code, valid), (psie code, valid), count
/// change, new invalid transitions, ms since the last tick.
type Tick = (Option<(u16, bool)>, Option<(u16, bool)>, i32, u8, u32);

fn tick() -> impl Strategy<Value = Tick> {
    let near = |centre: u16| prop_oneof![500 => centre - 2..centre + 2, 5 => centre - 200..centre + 200, 1 => any::<u16>()];
    (
        proptest::option::weighted(0.1, (near(631), prop::bool::weighted(0.999))),
        proptest::option::weighted(0.1, (near(6554), prop::bool::weighted(0.999))),
        prop_oneof![200 => Just(0), 10 => -1..=1i32, 1 => -3000..=3000i32],
        prop_oneof![400 => Just(0u8), 1 => 1..=3u8],
        prop_oneof![8 => Just(1u32), 1 => 0..=50u32],
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn every_output_keeps_the_promises(ticks in prop::collection::vec(tick(), 1..3000), homing in 0u8..3) {
        let mut p = Pipeline::new(Config { homing, ..Config::default() }).unwrap();
        let (mut t, mut count, mut invalid) = (0u32, 3000i32, 0u32);
        for (psi0, psie, dc, inv, dt) in ticks {
            t = t.wrapping_add(dt);
            count = count.wrapping_add(dc);
            invalid = invalid.wrapping_add(inv as u32);
            let angle = |a: Option<(u16, bool)>| a.map(|(code, valid)| AngleSample { code: code & 0x3FFF, valid });
            let m = p.on_sample(t, RawSample { psi0: angle(psi0), psie: angle(psie), quad_count: count, quad_invalid: invalid, home_switch: dt % 7 == 0, quad_index: (dt % 11 == 0).then_some(count) });
            if let Some(g) = p.guidance() {
                prop_assert!(g.held_n.is_finite() && g.limit_n > 0.0, "{g:?}");
                prop_assert!(g.to_balance_m.is_none_or(|d| d.is_finite() && d.abs() <= 0.5), "{g:?}");
            }
            prop_assert!(m.status.is_consistent(), "{m:?}");
            prop_assert_eq!(m.p2_n.is_none(), m.status.has(Status::NO_WEIGHT), "{:?}", m);
            prop_assert_eq!(m.p2_n.is_some(), m.sigma_n.is_some(), "{:?}", m);
            for v in [m.p2_n, m.gross_n, m.friction_n, m.a_eq_m].into_iter().flatten() {
                prop_assert!(v.is_finite(), "{:?}", m);
            }
            if let Some(s) = m.sigma_n {
                prop_assert!(s.is_finite() && s > 0.0, "{:?}", m);
            }
            if m.status.has(Status::STABLE) {
                prop_assert!(p.is_stable() || p.zero_tare().tared || p.zero_tare().zeroed);
            }
            if dt % 11 == 0 {
                let _ = p.home(t);
            }
        }
    }
}
