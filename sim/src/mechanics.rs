//! The sliding of the rod: `m a'' = F(a) - c a' - friction`, with F the
//! axial force of core's quasi-static arms (`elastica_core::axial_state`),
//! Coulomb friction with stick-slip (static above kinetic) and end stops.
//!
//! Time step: the sliding motion's fastest time scale is the instability
//! time `1/sqrt(k/m)` with `k = dF/da` (about 60 N/m against about 1.2 kg
//! for the reference scale: 0.14 s) and the damping time `m/c`; RK4 with
//! dt = 1 ms resolves both by two orders of magnitude (local error
//! O((dt/tau)^5) ~ 1e-11 per step), and the stick test at every step keeps
//! the friction switching to within one step.

use crate::params::{G, RodParams};
use elastica_core::{AxialState, Error, Result, Scale, axial_state};

/// How the rod is moving.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Held by static friction.
    Stuck,
    /// Sliding, against kinetic friction.
    Sliding,
    /// Against an end stop (a = 0: the rod has slid out toward the weight;
    /// a = lbar: toward the counterweight).
    EndStop,
}

impl Motion {
    /// The name used in traces.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Stuck => "stuck",
            Motion::Sliding => "sliding",
            Motion::EndStop => "end_stop",
        }
    }
}

/// The rod's sliding state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rod {
    /// Sliding length a = left arm length (m).
    pub a_m: f64,
    /// da/dt (m/s).
    pub v_m_per_s: f64,
    /// Friction state.
    pub motion: Motion,
}

/// The loads and stiffness acting now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// Counterweight (N).
    pub p1_n: f64,
    /// Weight on the pan (N).
    pub p2_n: f64,
    /// Bending stiffness now (N m^2).
    pub b_nm2: f64,
}

/// The scale seen by core for these loads.
pub fn scale_for(r: &RodParams, l: &Loads) -> Result<Scale> {
    Scale::new(r.alpha_rad, l.p1_n, l.b_nm2, r.lbar_m, r.l_star_m)
}

/// Moving mass (kg): the lamina plus the two hanging loads.
pub fn moving_mass(r: &RodParams, l: &Loads) -> f64 {
    r.mass_per_length_kg_per_m * (r.lbar_m + r.l_star_m) + (l.p1_n + l.p2_n) / G
}

/// The axial state at `a`, clamped into the rod, with the centring
/// spring's force and stiffness (if any) in `force_n` and
/// `stiffness_n_per_m`: the net force friction has to hold.
pub fn force_at(r: &RodParams, s: &Scale, p2: f64, a: f64) -> Result<AxialState> {
    let a = a.clamp(0.0, s.lbar_m());
    let mut x = axial_state(s, p2, a)?;
    x.force_n -= r.spring_n_per_m * (a - r.spring_rest_m);
    x.stiffness_n_per_m -= r.spring_n_per_m;
    Ok(x)
}

/// The balance nearest `a_m` (m): a length where the net axial force
/// ([`force_at`], spring included) is zero, found by scanning the rod in
/// 200 steps for a change of sign and bisecting it to 1e-12 m. `None` when
/// the force keeps one sign over the whole rod (the rod rests on a stop).
pub fn balance_near(r: &RodParams, l: &Loads, a_m: f64) -> Option<f64> {
    let s = scale_for(r, l).ok()?;
    let f = |a: f64| force_at(r, &s, l.p2_n, a).ok().map(|x| x.force_n);
    const STEPS: usize = 200;
    let lbar = r.lbar_m;
    let mut best: Option<f64> = None;
    let mut lo = f(0.0).map(|f0| (0.0, f0));
    for i in 1..=STEPS {
        let a = lbar * i as f64 / STEPS as f64;
        let hi = f(a).map(|fa| (a, fa));
        if let (Some((mut x0, mut f0)), Some((mut x1, f1))) = (lo, hi) {
            if f0 == 0.0 || f0.signum() != f1.signum() {
                while x1 - x0 > 1e-12 {
                    let m = 0.5 * (x0 + x1);
                    let Some(fm) = f(m) else { break };
                    if fm == 0.0 {
                        (x0, x1) = (m, m);
                    } else if fm.signum() == f0.signum() {
                        (x0, f0) = (m, fm);
                    } else {
                        x1 = m;
                    }
                }
                let root = 0.5 * (x0 + x1);
                if best.is_none_or(|b| (root - a_m).abs() < (b - a_m).abs()) {
                    best = Some(root);
                }
            }
        }
        lo = hi;
    }
    best
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Advances the rod by `dt` (s) and returns the axial state at its new
/// position.
pub fn step(rod: &mut Rod, r: &RodParams, l: &Loads, dt: f64) -> Result<AxialState> {
    let s = scale_for(r, l)?;
    let lbar = r.lbar_m;
    let here = force_at(r, &s, l.p2_n, rod.a_m)?;
    if rod.motion != Motion::Sliding {
        let f = here.force_n;
        let pushing_out = (rod.a_m <= 0.0 && f < 0.0) || (rod.a_m >= lbar && f > 0.0);
        if rod.motion == Motion::EndStop && pushing_out {
            rod.v_m_per_s = 0.0;
            return Ok(here);
        }
        if f.abs() <= r.friction_static_n && rod.v_m_per_s == 0.0 {
            rod.motion = Motion::Stuck;
            return Ok(here);
        }
        rod.motion = Motion::Sliding;
    }
    let m = moving_mass(r, l);
    // Kinetic friction opposes the motion; from rest, it opposes the force.
    let dir = if rod.v_m_per_s != 0.0 {
        sign(rod.v_m_per_s)
    } else {
        sign(here.force_n)
    };
    let fk = r.friction_kinetic_n * dir;
    let c = r.damping_n_s_per_m;
    let acc = |a: f64, v: f64| -> Result<f64> {
        Ok((force_at(r, &s, l.p2_n, a)?.force_n - c * v - fk) / m)
    };
    let (a0, v0) = (rod.a_m, rod.v_m_per_s);
    let k1 = (v0, acc(a0, v0)?);
    let k2 = (
        v0 + 0.5 * dt * k1.1,
        acc(a0 + 0.5 * dt * k1.0, v0 + 0.5 * dt * k1.1)?,
    );
    let k3 = (
        v0 + 0.5 * dt * k2.1,
        acc(a0 + 0.5 * dt * k2.0, v0 + 0.5 * dt * k2.1)?,
    );
    let k4 = (v0 + dt * k3.1, acc(a0 + dt * k3.0, v0 + dt * k3.1)?);
    let mut a = a0 + dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
    let mut v = v0 + dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    if !(a.is_finite() && v.is_finite()) {
        return Err(Error::NoConvergence);
    }
    let mut motion = Motion::Sliding;
    if a <= 0.0 || a >= lbar {
        a = a.clamp(0.0, lbar);
        v = 0.0;
        motion = Motion::EndStop;
    } else if sign(v) != dir && dir != 0.0 {
        // The velocity reached zero within the step: stop there, and stick
        // if static friction can hold the rod.
        v = 0.0;
    }
    let there = force_at(r, &s, l.p2_n, a)?;
    if v == 0.0 && motion == Motion::Sliding && there.force_n.abs() <= r.friction_static_n {
        motion = Motion::Stuck;
    }
    *rod = Rod {
        a_m: a,
        v_m_per_s: v,
        motion,
    };
    Ok(there)
}
