//! The simulator as the sensor source (feature `sim`): what a board without
//! encoders (the emulated one, the desktop's virtual instrument) feeds the
//! application in place of its drivers.
//!
//! The sliding length is taken as a hardware timer in encoder mode would
//! count the A/B lines without faults (from 0 at power-up for an
//! incremental encoder, the simulator's `quad_counter`), with the
//! end-stop switch at the weight's end and the counts latched at the index
//! pulse's two edges (if the simulated encoder has a mark), taken as the
//! board takes them (`drivers::index::mark_count`); angle readings keep
//! their own rate, noise and faults.

use crate::pipeline::{AngleSample, RawSample};
use elastica_sim::Sample;
use elastica_sim::sensors::AngleReading;

fn angle(r: AngleReading) -> Option<AngleSample> {
    r.fresh.then_some(AngleSample {
        code: r.code,
        valid: r.valid,
    })
}

/// The raw sample the drivers would have produced for this simulator tick.
pub fn raw_sample(s: &Sample) -> RawSample {
    RawSample {
        psi0: angle(s.psi0),
        psie: angle(s.psie),
        quad_count: s.quad_counter as i32,
        quad_invalid: 0,
        home_switch: s.home_switch,
        // The board's two captures of the index pulse, to the mark's count.
        quad_index: crate::drivers::index::mark_count(
            s.quad_counter_last as i32,
            s.quad_counter as i32,
            s.quad_index.map(|c| c as i32),
            s.quad_index_fall.map(|c| c as i32),
        ),
    }
}

/// The simulator's time as the application's millisecond clock.
pub fn now_ms(s: &Sample) -> u32 {
    let ms = libm::round(s.t_s * 1000.0);
    if ms.is_finite() && ms >= 0.0 {
        ms as u32
    } else {
        0
    }
}

/// The configuration of an instrument calibrated exactly to the simulated
/// one: its rod and sleeve (the breakaway friction), its encoders'
/// resolution, offsets and noise, and its quadrature reference; the rest
/// as [`Config::default`](crate::pipeline::Config).
pub fn config_for(p: &elastica_sim::SimParams) -> crate::pipeline::Config {
    let mut c = crate::pipeline::Config::default();
    let r = &p.rod;
    c.alpha_rad = r.alpha_rad;
    c.p1_n = r.p1_n;
    c.b_nm2 = r.b_nm2;
    c.lbar_m = r.lbar_m;
    c.l_star_m = r.l_star_m;
    c.max_friction_n = r.friction_static_n.max(1e-3);
    for (cal, enc) in [(&mut c.psi0, &p.psi0), (&mut c.psie, &p.psie)] {
        cal.bits = enc.bits;
        cal.offset_rad = enc.offset_rad;
        cal.noise_rad = enc.noise_rad;
    }
    c.quad.counts_per_m = p.quad.counts_per_m;
    c.quad.zero_count = p.quad.offset_counts as i32;
    c.quad.a_at_zero_m = 0.0;
    c.quad.noise_m = 0.0;
    // An incremental encoder: home at the weight's end stop (its switch).
    c.homing = if p.quad.incremental { 1 } else { 0 };
    c.spring_n_per_m = r.spring_n_per_m;
    c.spring_rest_m = r.spring_rest_m;
    // An index mark learned before (the simulated one's true length).
    if p.quad.index_at_m >= 0.0 {
        c.quad_index = 1;
        let q = &p.quad;
        c.index_a_m =
            ((libm::floor(q.index_at_m * q.counts_per_m) + 0.5) / q.counts_per_m).min(r.lbar_m);
    }
    c
}
