//! The prototype as it will be built, on the simulator: an incremental
//! counter homed at the end stop, the guidance back to balance against the
//! simulator's truth, the near-breakaway warning, and a spring-stabilised
//! rod.

use elastica_core::{Scale, equilibrium};
use elastica_firmware::pipeline::{NEAR_BREAKAWAY_FRACTION, Status};
use elastica_sim::mechanics::Motion;
use elastica_sim::{EventKind, SimParams, Timeline, scenario};
use elastica_tests::rig::Rig;

fn scale(p: &SimParams) -> Scale {
    let r = p.rod;
    Scale::new(r.alpha_rad, r.p1_n, r.b_nm2, r.lbar_m, r.l_star_m).unwrap()
}

#[test]
fn an_incremental_counter_gives_no_weight_until_homed() {
    let sc = scenario("homing").unwrap();
    let mut rig = Rig::new(sc.params, sc.timeline, 7);
    let (mut homed_at, mut weights_before) = (None, 0);
    loop {
        let (s, m) = rig.tick();
        if s.t_s >= sc.duration_s - 1e-3 {
            break;
        }
        if homed_at.is_none() {
            if rig.pipe.homed() {
                homed_at = Some(s.t_s);
                // Homed at the stop: the rod rests there, its switch closed.
                assert!(
                    s.home_switch && s.truth.a_m <= 2e-4,
                    "homed away from the stop: {s:?}"
                );
            } else {
                assert!(
                    m.status.has(Status::UNREFERENCED) && m.status.has(Status::NO_WEIGHT),
                    "{m:?}"
                );
                weights_before += m.p2_n.is_some() as u32;
            }
        }
        // Back at the balance, weights within 3 sigma of the truth.
        if s.t_s > 12.5 && m.status.has(Status::STABLE) {
            let (p, sd) = (m.gross_n.unwrap(), m.sigma_n.unwrap());
            assert!(
                (p - s.truth.p2_n).abs() <= 3.0 * sd,
                "t {}: {p} vs {}",
                s.t_s,
                s.truth.p2_n
            );
            assert!(
                (m.a_eq_m.unwrap() - s.truth.a_m).abs() < 3e-4,
                "{m:?} vs {}",
                s.truth.a_m
            );
        }
    }
    let t = homed_at.expect("homed at the end stop");
    // The hand pushes from 1 s at 5 cm/s from about 0.2 m: at the stop by 5 s.
    assert!((4.5..5.5).contains(&t), "homed at {t} s");
    assert_eq!(weights_before, 0);
}

/// Home (the request) refuses a rod that is not against the stop, and takes
/// one that is.
#[test]
fn home_checks_that_the_rod_is_at_the_stop() {
    let mut p = scenario("homing").unwrap().params;
    p.quad.incremental = true;
    let mut t = Timeline::default();
    t.push(
        1.0,
        EventKind::MoveRod {
            to_m: 0.0,
            speed_m_per_s: 0.05,
        },
    );
    let mut rig = Rig::new(p, t, 3);
    let (s, _) = rig.run_until(0.9);
    assert!(!rig.pipe.homed());
    assert!(rig.pipe.home((s.t_s * 1e3) as u32).is_err(), "mid-travel");
    assert!(!rig.pipe.homed());
    let (s, _) = rig.run_until(5.6);
    assert!(s.truth.a_m < 1e-9, "{}", s.truth.a_m);
    // The switch may have homed it already; the request must take it too.
    assert!(rig.pipe.home((s.t_s * 1e3) as u32).is_ok());
    assert!(rig.pipe.homed());
}

/// The guidance against the truth: the held force is the simulator's axial
/// force (within 3 sigma), the distance to balance that of the forward
/// model's a_eq for the true weight.
#[test]
fn guidance_is_the_true_held_force_and_distance_to_balance() {
    for rod in &elastica_tests::rods::RODS {
        let sc = scenario("weight-sequence").unwrap();
        let params = rod.apply(&sc.params);
        let s0 = scale(&params);
        let mut rig = Rig::with_counter(params, sc.timeline, 11, rod.counter);
        let mut checked = 0;
        for k in 0..10 {
            let (s, m) = rig.run_until(1.8 + k as f64);
            if !m.status.has(Status::STABLE) {
                continue;
            }
            let g = rig.pipe.guidance().expect("guidance with a weight");
            let truth = s.truth.axial_force_n;
            assert!(
                (g.held_n - truth).abs() <= 3.0 * g.held_sigma_n + 1e-3,
                "{} t {}: held {} +- {} vs {truth}",
                rod.name,
                s.t_s,
                g.held_n,
                g.held_sigma_n
            );
            let a_bal = equilibrium(&s0, s.truth.p2_n).unwrap().a_eq_m;
            let want = a_bal - s.truth.a_m;
            let got = g.to_balance_m.unwrap();
            // The weight's sigma moves the balance by S sigma, the length
            // one count.
            assert!(
                (got - want).abs() < 5e-4,
                "{} t {}: {got} vs {want}",
                rod.name,
                s.t_s
            );
            assert_eq!(g.limit_n, params.rod.friction_static_n);
            assert!(
                g.stiffness_n_per_m.unwrap() > 0.0,
                "unstable without a spring"
            );
            checked += 1;
        }
        assert!(checked >= 6, "{}: {checked}", rod.name);
    }
}

/// After a run-out the rod rests at the end stop, and the guidance points
/// to its balance; re-centred by hand it reads again.
#[test]
fn a_rod_that_ran_out_is_shown_the_way_back() {
    let sc = scenario("re-centre").unwrap();
    let mut rig = Rig::new(sc.params, sc.timeline, 5);
    let (s, m) = rig.run_until(4.8);
    assert_eq!(s.truth.motion, Motion::EndStop, "{s:?}");
    assert!(m.status.has(Status::END_STOP), "{m:?}");
    if let Some(g) = rig.pipe.guidance() {
        // From a = 0 the balance of 6.5 N lies toward a longer left arm.
        assert!(g.to_balance_m.is_some_and(|d| d > 0.1), "{g:?}");
    }
    let (s, m) = rig.run_until(11.5);
    assert_eq!(s.truth.motion, Motion::Stuck);
    assert!(m.status.has(Status::STABLE), "{m:?}");
    let (p, sd) = (m.gross_n.unwrap(), m.sigma_n.unwrap());
    assert!((p - 6.5).abs() <= 3.0 * sd, "{p}");
    let g = rig.pipe.guidance().unwrap();
    assert!(g.to_balance_m.unwrap().abs() < 2e-3, "re-centred: {g:?}");
}

/// A held force past 80 % of the breakaway friction is flagged before the
/// rod runs: a weight step the 0.6 N sleeve only just holds.
#[test]
fn a_rod_near_breakaway_is_flagged() {
    let mut p = SimParams::default();
    p.rod.friction_static_n = 0.6;
    p.rod.friction_kinetic_n = 0.4;
    let mut found = false;
    for step in 0..30 {
        let dp = 0.3 + 0.02 * step as f64;
        let mut t = Timeline::default();
        t.push(0.5, EventKind::SetWeight(6.0 + dp));
        let mut rig = Rig::new(p, t, 2);
        let (s, m) = rig.run_until(1.8);
        let f = s.truth.axial_force_n.abs();
        if s.truth.motion != Motion::Stuck {
            break; // it broke free: the steps beyond do too
        }
        let near = m.status.has(Status::NEAR_BREAKAWAY);
        let sure_near = f > NEAR_BREAKAWAY_FRACTION * 0.6 + 0.03;
        let sure_far = f < NEAR_BREAKAWAY_FRACTION * 0.6 - 0.03;
        assert!(
            !sure_near || near,
            "held {f} N of 0.6 without the flag: {m:?}"
        );
        assert!(!sure_far || !near, "held {f} N of 0.6 flagged: {m:?}");
        found |= sure_near && near;
        // The weight is still given and good.
        if near {
            assert!(
                m.p2_n.is_some() && !m.status.has(Status::INCONSISTENT),
                "{m:?}"
            );
        }
    }
    assert!(found, "some step is held near breakaway");
}

/// A spring-stabilised rod settles by itself at its spring balance: the
/// sleeve holds next to nothing and the guidance says it is at balance.
#[test]
fn a_spring_stabilised_rod_needs_no_guidance() {
    let sc = scenario("spring").unwrap();
    let mut rig = Rig::new(sc.params, sc.timeline, 9);
    for t in [1.9, 3.9, 5.9, 7.9, 9.9, 11.9] {
        let (s, m) = rig.run_until(t);
        assert!(m.status.has(Status::STABLE), "t {t}: {m:?}");
        let (p, sd) = (m.gross_n.unwrap(), m.sigma_n.unwrap());
        assert!(
            (p - s.truth.p2_n).abs() <= 3.0 * sd,
            "t {t}: {p} vs {}",
            s.truth.p2_n
        );
        let g = rig.pipe.guidance().unwrap();
        assert!(g.held_n.abs() < 0.1, "t {t}: {g:?}");
        let d = g.to_balance_m.unwrap();
        assert!(d.abs() < 1e-3, "t {t}: {d} m off its spring balance");
        assert!(
            g.stiffness_n_per_m.unwrap() < 0.0,
            "stable with the spring: {g:?}"
        );
    }
}

/// Core's spring equilibrium against the simulator's settled rod (a
/// dynamic integration, not a root find): within the band the sleeve's
/// 0.05 N holds it in, and the spring-aware modes read its weight from the
/// truth's readings.
#[test]
fn core_spring_equilibrium_is_where_the_simulated_rod_settles() {
    use elastica_core::spring::SpringScale;
    let sc = scenario("spring").unwrap();
    let r = sc.params.rod;
    let sp = SpringScale::new(scale(&sc.params), r.spring_n_per_m, r.spring_rest_m).unwrap();
    let mut rig = Rig::new(sc.params, sc.timeline, 4);
    for t in [1.9, 3.9, 5.9, 7.9, 9.9, 11.9] {
        let (s, _) = rig.run_until(t);
        let e = sp.equilibrium(s.truth.p2_n).unwrap();
        let band = r.friction_static_n / -e.stiffness_n_per_m;
        assert!(
            (s.truth.a_m - e.a_eq_m).abs() <= band + 1e-9,
            "t {t}: rests at {} m, core's balance {} m (band {band} m)",
            s.truth.a_m,
            e.a_eq_m
        );
        // Mode 2 with the spring from the true length: within what the
        // band allows in weight.
        let p2 = sp.length(s.truth.a_m).unwrap();
        assert!(
            (p2 - s.truth.p2_n).abs() <= band / -e.da_dp2 + 1e-9,
            "t {t}: {p2}"
        );
    }
}
