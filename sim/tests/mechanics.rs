//! The sliding dynamics against what the force law predicts independently
//! of the integrator (core's axial_state, root finding, linear theory).

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_core::{Scale, axial_state, equilibrium, sliding_stiffness};
use elastica_sim::mechanics::{Loads, Motion, Rod, moving_mass, step};
use elastica_sim::{SimParams, Simulator, Timeline};

fn frictionless() -> SimParams {
    let mut p = SimParams::default();
    p.rod.friction_static_n = 0.0;
    p.rod.friction_kinetic_n = 0.0;
    p
}

fn scale(p: &SimParams) -> Scale {
    let r = p.rod;
    Scale::new(r.alpha_rad, r.p1_n, r.b_nm2, r.lbar_m, r.l_star_m).unwrap()
}

fn loads(p: &SimParams) -> Loads {
    Loads {
        p1_n: p.rod.p1_n,
        p2_n: p.p2_start_n,
        b_nm2: p.rod.b_nm2,
    }
}

/// Without friction the forward model's equilibrium is a fixed point of the
/// dynamics: started there, the rod stays within 1e-9 relative for 2 s
/// (it is unstable, so rounding grows like cosh(omega t), from ~1e-17 m).
#[test]
fn frictionless_equilibrium_is_a_fixed_point() {
    let p = frictionless();
    let e = equilibrium(&scale(&p), p.p2_start_n).unwrap();
    let mut sim = Simulator::new(p, Timeline::default(), 1).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let s = sim.next_sample().unwrap();
        worst = worst.max((s.truth.a_m - e.a_eq_m).abs() / e.a_eq_m);
    }
    assert!(worst < 1e-9, "drifted by {worst:e}");
}

/// ... and it is unstable: a small displacement grows like cosh(omega t),
/// omega = sqrt(k/m) with k = dF/da from core and m the moving mass.
#[test]
fn perturbation_grows_at_the_predicted_rate() {
    let mut p = frictionless();
    p.rod.damping_n_s_per_m = 0.0;
    let s = scale(&p);
    let e = equilibrium(&s, p.p2_start_n).unwrap();
    let k = sliding_stiffness(&s, &e).unwrap();
    let m = moving_mass(&p.rod, &loads(&p));
    let omega = (k / m).sqrt();
    let x0 = 1e-7;
    let mut rod = Rod {
        a_m: e.a_eq_m + x0,
        v_m_per_s: 0.0,
        motion: Motion::Sliding,
    };
    let t_end = 0.5;
    for _ in 0..(t_end / p.dt_s) as usize {
        step(&mut rod, &p.rod, &loads(&p), p.dt_s).unwrap();
    }
    let predicted = x0 * (omega * t_end).cosh();
    let got = rod.a_m - e.a_eq_m;
    assert!(
        (got / predicted - 1.0).abs() < 1e-3,
        "grew to {got:e}, linear theory {predicted:e} (omega {omega})"
    );
}

/// Energy: with neither friction nor damping, H = m v^2 / 2 - int F da is
/// conserved by the integrator; with damping it only decreases.
#[test]
fn energy_is_conserved_without_dissipation_and_decreases_with_it() {
    for damping in [0.0, 2.0] {
        let mut p = frictionless();
        p.rod.damping_n_s_per_m = damping;
        let s = scale(&p);
        let l = loads(&p);
        let m = moving_mass(&p.rod, &l);
        let e = equilibrium(&s, p.p2_start_n).unwrap();
        // Start left of the equilibrium moving right fast enough to cross it.
        let a0 = e.a_eq_m - 0.01;
        let mut rod = Rod {
            a_m: a0,
            v_m_per_s: 0.2,
            motion: Motion::Sliding,
        };
        let f = |a: f64| axial_state(&s, p.p2_start_n, a).unwrap().force_n;
        // Work of F from a0 to a by Simpson's rule (independent of the stepper).
        let work = |a: f64| {
            let n = 200;
            let h = (a - a0) / n as f64;
            (0..=n)
                .map(|i| {
                    let w = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * f(a0 + i as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        let h0 = 0.5 * m * 0.04;
        let mut prev = h0;
        for i in 0..300 {
            step(&mut rod, &p.rod, &l, p.dt_s).unwrap();
            if i % 30 == 29 {
                let h = 0.5 * m * rod.v_m_per_s * rod.v_m_per_s - work(rod.a_m);
                if damping == 0.0 {
                    assert!((h - h0).abs() < 1e-9 * h0, "energy drift {:e}", h - h0);
                } else {
                    assert!(h <= prev + 1e-12, "energy grew with damping: {prev} -> {h}");
                }
                prev = h;
            }
        }
    }
}

/// The edges of the friction band, |F(a)| = F_static, by bisection on the
/// force law alone.
fn band(s: &Scale, p2: f64, fs: f64, a_eq: f64) -> (f64, f64) {
    let f = |a: f64| axial_state(s, p2, a).unwrap().force_n;
    let root = |target: f64, mut lo: f64, mut hi: f64| {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < target { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    };
    (root(-fs, 0.0, a_eq), root(fs, a_eq, s.lbar_m()))
}

/// With friction the rod comes to rest inside the band the axial balance
/// predicts; coming from opposite sides it rests on opposite sides of the
/// frictionless equilibrium. (It can only approach the unstable
/// equilibrium with momentum; friction and the outward force stop it.)
#[test]
fn friction_band_and_rest_points_on_either_side() {
    let p = SimParams::default();
    let s = scale(&p);
    let l = loads(&p);
    let e = equilibrium(&s, p.p2_start_n).unwrap();
    let (lo, hi) = band(&s, p.p2_start_n, p.rod.friction_static_n, e.a_eq_m);
    assert!(lo < e.a_eq_m && e.a_eq_m < hi);
    for (start, v0) in [
        (lo + 0.2 * (e.a_eq_m - lo), 0.03),
        (hi - 0.2 * (hi - e.a_eq_m), -0.03),
    ] {
        let mut rod = Rod {
            a_m: start,
            v_m_per_s: v0,
            motion: Motion::Sliding,
        };
        for _ in 0..5000 {
            step(&mut rod, &p.rod, &l, p.dt_s).unwrap();
            if rod.motion == Motion::Stuck {
                break;
            }
        }
        assert_eq!(rod.motion, Motion::Stuck, "from {start}: {rod:?}");
        assert!(
            rod.a_m >= lo && rod.a_m <= hi,
            "rest {} outside band [{lo}, {hi}]",
            rod.a_m
        );
        assert_eq!(
            (rod.a_m - e.a_eq_m).signum(),
            (start - e.a_eq_m).signum(),
            "from {start}: rest {}",
            rod.a_m
        );
        assert!(
            axial_state(&s, p.p2_start_n, rod.a_m)
                .unwrap()
                .force_n
                .abs()
                <= p.rod.friction_static_n
        );
    }
    // Started at rest outside the band, it runs away to an end stop.
    let mut rod = Rod {
        a_m: hi + 0.005,
        v_m_per_s: 0.0,
        motion: Motion::Stuck,
    };
    for _ in 0..20_000 {
        step(&mut rod, &p.rod, &l, p.dt_s).unwrap();
    }
    assert_eq!((rod.motion, rod.a_m), (Motion::EndStop, p.rod.lbar_m));
}

/// Below the minimum measurable weight the rod runs to an end stop (the
/// counterweight side), and says so.
#[test]
fn below_range_runs_to_the_end_stop() {
    let p = SimParams {
        p2_start_n: 6.0,
        ..SimParams::default()
    };
    let mut t = Timeline::default();
    t.push(0.5, elastica_sim::EventKind::SetWeight(2.0));
    let mut sim = Simulator::new(p, t, 3).unwrap();
    let mut last = None;
    for _ in 0..3000 {
        last = Some(sim.next_sample().unwrap());
    }
    let s = last.unwrap();
    assert_eq!(s.truth.motion, Motion::EndStop);
    assert_eq!(s.truth.a_m, p.rod.lbar_m);
    assert!(s.truth.axial_force_n > 0.0);
}

/// The instrument's case: the sleeve holds the rod off its equilibrium
/// after a weight is placed; the friction-aware fit of core reads the true
/// weight and the held force from the true tip angles and sliding length.
#[test]
fn friction_aware_fit_reads_a_friction_held_rod() {
    use elastica_core::invert::{Observation, Readings, fused_with_friction};
    let sc = elastica_sim::scenario("step-load").unwrap();
    let mut sim = Simulator::new(sc.params, sc.timeline, 9).unwrap();
    let mut last = None;
    for _ in 0..4000 {
        last = Some(sim.next_sample().unwrap());
    }
    let t = last.unwrap().truth;
    assert_eq!(t.motion, Motion::Stuck);
    assert!(
        t.axial_force_n.abs() > 0.3,
        "the sleeve should be holding a force: {}",
        t.axial_force_n
    );
    let o = |v: f64, sd: f64| {
        Some(Observation {
            value: v,
            sigma: sd,
        })
    };
    let r = Readings {
        psi0_rad: o(t.psi0_rad, 1e-3),
        psie_rad: o(t.psie_rad, 1e-3),
        a_eq_m: o(t.a_m, 1e-4),
    };
    let fit = fused_with_friction(&scale(&sc.params), &r).unwrap();
    assert!(
        (fit.p2_n - t.p2_n).abs() < 1e-9 * t.p2_n,
        "{fit:?} vs {t:?}"
    );
    assert!(
        (fit.friction_n - t.axial_force_n).abs() < 1e-9,
        "{fit:?} vs {t:?}"
    );
}

/// The root of F(a, P2) - k (a - a_rest) by bisection on core's axial
/// force: the spring-stabilised static equilibrium, found independently of
/// the integrator.
fn spring_balance(s: &Scale, p2: f64, k: f64, rest: f64, lo: f64, hi: f64) -> f64 {
    let g = |a: f64| axial_state(s, p2, a).unwrap().force_n - k * (a - rest);
    let (mut lo, mut hi) = (lo, hi);
    // g falls through a stable root.
    assert!(g(lo) > 0.0 && g(hi) < 0.0, "{} {}", g(lo), g(hi));
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if g(m) > 0.0 { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// With a centring spring stiffer than dF/da (and no friction, damping on)
/// the balance is stable: after a step load the rod settles to the static
/// equilibrium F(a) = k (a - a_rest) within 1e-9 relative (noise-free).
/// The test first asked of the bare rod, which cannot pass it (PHYSICS.md:
/// its balance is unstable), holds for a spring-stabilised one.
#[test]
fn a_spring_stabilised_rod_settles_to_its_static_equilibrium() {
    let mut p = frictionless();
    let s = scale(&p);
    let e = equilibrium(&s, p.p2_start_n).unwrap();
    let k_free = sliding_stiffness(&s, &e).unwrap();
    // The spring rests at the free balance of the start load; 1.5 N more
    // moves the balance toward a shorter left arm.
    p.rod.spring_n_per_m =
        4.0 * k_free.max(sliding_stiffness(&s, &equilibrium(&s, 7.5).unwrap()).unwrap());
    p.rod.spring_rest_m = e.a_eq_m;
    p.rod.damping_n_s_per_m = 20.0;
    let mut t = Timeline::default();
    t.push(0.5, elastica_sim::EventKind::SetWeight(7.5));
    let mut sim = Simulator::new(p, t, 1).unwrap();
    // At the start the rod rests at the spring's rest, the free balance.
    let first = sim.next_sample().unwrap();
    assert!(
        (first.truth.a_m - e.a_eq_m).abs() < 1e-12,
        "{}",
        first.truth.a_m
    );
    let want = spring_balance(
        &s,
        7.5,
        p.rod.spring_n_per_m,
        p.rod.spring_rest_m,
        0.01,
        e.a_eq_m,
    );
    let mut last = first;
    for _ in 0..20_000 {
        last = sim.next_sample().unwrap();
    }
    assert!(
        (last.truth.a_m - want).abs() <= 1e-9 * want,
        "settled at {} m, the static equilibrium is {want} m",
        last.truth.a_m
    );
    assert!(
        last.truth.v_m_per_s.abs() < 1e-9,
        "{}",
        last.truth.v_m_per_s
    );
    assert!(
        last.truth.a_m < e.a_eq_m,
        "a heavier weight shortens the left arm"
    );
}

/// The hand moves the rod at its speed and lets go; an incremental
/// counter reads from 0 at power-up; the weight's end-stop switch closes at
/// the stop.
#[test]
fn a_hand_an_incremental_counter_and_the_end_stop_switch() {
    let mut p = SimParams::default();
    p.quad.incremental = true;
    let mut t = Timeline::default();
    t.push(
        0.1,
        elastica_sim::EventKind::MoveRod {
            to_m: 0.0,
            speed_m_per_s: 0.1,
        },
    );
    let mut sim = Simulator::new(p, t, 1).unwrap();
    let s0 = sim.next_sample().unwrap();
    assert_eq!(s0.quad_counter, 0, "counts from 0 at power-up");
    assert!(!s0.home_switch);
    let a0 = s0.truth.a_m;
    let mut at_stop = None;
    for i in 1..5000 {
        let s = sim.next_sample().unwrap();
        assert_eq!(s.quad_counter, s.truth.quad_count - s0.truth.quad_count);
        if s.home_switch && at_stop.is_none() {
            at_stop = Some((i, s));
        }
    }
    let (i, s) = at_stop.expect("the rod reaches the weight's end stop");
    // a0 / 0.1 m/s after the event at 0.1 s (one sample per ms).
    let expect_ms = 100.0 + a0 / 0.1 * 1000.0;
    assert!(
        (i as f64 - expect_ms).abs() < 5.0,
        "{i} ms, expected {expect_ms:.0}"
    );
    assert!(s.truth.a_m <= 2e-4);
    assert!(
        s.quad_counter < 0,
        "the count runs down toward the weight's end"
    );
}

/// A rod that broke free and ran to a stop is slid back by hand
/// (`Recentre`) to the balance of the load on it then, on rods other than
/// the default, and friction holds it there: the forward model's a_eq for
/// the new weight (core's `equilibrium`, found independently of the scan).
#[test]
fn recentre_slides_the_rod_back_to_the_balance_of_its_load() {
    for b_factor in [0.6, 1.0, 2.0] {
        let mut p = SimParams::default();
        p.rod.b_nm2 *= b_factor;
        p.rod.friction_static_n = 0.6;
        p.rod.friction_kinetic_n = 0.4;
        let mut t = Timeline::default();
        t.push(0.5, elastica_sim::EventKind::SetWeight(6.5));
        t.push(
            4.0,
            elastica_sim::EventKind::Recentre {
                speed_m_per_s: 0.05,
            },
        );
        let mut sim = Simulator::new(p, t, 1).unwrap();
        let mut ran_out = false;
        let mut last = sim.next_sample().unwrap();
        while last.t_s < 14.0 {
            last = sim.next_sample().unwrap();
            if (3.9..4.0).contains(&last.t_s) {
                ran_out |= last.truth.motion == Motion::EndStop;
            }
        }
        assert!(ran_out, "B x{b_factor}: 0.5 N breaks the rod free");
        let mut q = p;
        q.rod.p1_n = last.truth.p1_n;
        let a_eq = equilibrium(&scale(&q), 6.5).unwrap().a_eq_m;
        assert_eq!(last.truth.motion, Motion::Stuck, "B x{b_factor}");
        assert!(
            (last.truth.a_m - a_eq).abs() < 1e-9,
            "B x{b_factor}: at {} m, a_eq {a_eq} m",
            last.truth.a_m
        );
        assert!(last.truth.axial_force_n.abs() < 1e-6, "B x{b_factor}");
    }
}

/// With a centring spring the hand's target is the spring's balance,
/// F(a) = k (a - a_rest), not the free one.
#[test]
fn recentre_on_a_spring_rod_finds_the_spring_balance() {
    let mut p = SimParams::default();
    p.rod.spring_n_per_m = 150.0;
    p.rod.spring_rest_m = 0.15;
    let l = Loads {
        p1_n: p.rod.p1_n,
        p2_n: 6.3,
        b_nm2: p.rod.b_nm2,
    };
    let a = elastica_sim::mechanics::balance_near(&p.rod, &l, 0.4).unwrap();
    let f = axial_state(&scale(&p), 6.3, a).unwrap().force_n;
    assert!((f - 150.0 * (a - 0.15)).abs() < 1e-9, "F {f} at {a}");
    let free = equilibrium(&scale(&p), 6.3).unwrap().a_eq_m;
    assert!((a - free).abs() > 1e-3, "the spring moves the balance");
}
