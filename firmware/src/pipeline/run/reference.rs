//! The reference of the sliding length: homing at a stop (the `Home`
//! request, the end-stop switch), the index mark (learned, then a
//! reference wherever the rod passes it), and the weight's end stop told
//! by the readings when the count was lost.

use super::{CommandError, Pipeline, State};

/// The search for the end stop's probe length ([`Pipeline::try_reference_at_stop`]):
/// its exponent `k` (the probe is `2^k` counts), to try next or found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Probe {
    /// Try `k` next.
    Search(u8),
    /// `k` holds and `k - 1` does not: fit there next.
    Found(u8),
}

/// `2^k` (exact).
fn pow2(k: u8) -> f64 {
    f64::from(1u32 << k.min(31))
}
use crate::pipeline::length::Stop;
use core::borrow::BorrowMut;
use elastica_core::invert::{FrictionInverter, Observation, Readings, Start};

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// With the length unreferenced and the rod at rest, whether it rests
    /// against the weight's end stop (a = 0), and if so references the
    /// count there. Two conditions, each ruling out what the other cannot:
    /// the left tip reads closer to the sleeve angle than it would at a
    /// probe length `a_p` (so a < a_p), and the axial force at `a_p` pulls
    /// toward the stop harder than the sleeve's friction can hold (the
    /// force grows with a, so no length below `a_p` can hold the rod
    /// either). The counterweight's end needs no reference: no weight is
    /// read there. The probe length is searched over `a_p = 2^k` counts,
    /// two left-table evaluations a sample at most from the last sample's
    /// `k`, and the fit at `a_p` waits for the next sample once found (the
    /// whole used to take up to 13 evaluations, 85,000 instructions, in one
    /// tick). Whether it evaluated (about a weighing's work: the sample
    /// then leaves its own weighing to the next).
    pub(super) fn try_reference_at_stop(
        &mut self,
        t_ms: u32,
        r0: Option<Observation>,
        re: Option<Observation>,
    ) -> bool {
        let st = &mut self.st;
        let (Some(l), Some(e)) = (r0, re) else {
            return false;
        };
        let w = st.d.window_ms;
        let settled = |since: u32| t_ms.wrapping_sub(since) >= w;
        if !(settled(st.length.since_ms())
            && settled(st.psi0.since_ms())
            && settled(st.psie.since_ms()))
            || st.length.fault()
        {
            return false;
        }
        let inv = self.fit.borrow();
        let c = &st.cfg;
        if c.alpha_rad - l.value > 4.0 * l.sigma {
            st.probe = Probe::Search(0);
            return false;
        }
        let q = 1.0 / c.quad.counts_per_m;
        let top = 0.25 * c.lbar_m;
        let k = match st.probe {
            Probe::Found(k) => k,
            Probe::Search(k) => {
                // Whether the left tip reads beyond 4 sigma below its
                // angle at 2^k counts (`None` past a quarter of the rod or
                // the table).
                let beyond = |k: u8| {
                    let a = q * pow2(k);
                    let p = inv.psi0_at(a).filter(|_| a < top)?;
                    Some(l.value - p > 4.0 * l.sigma)
                };
                st.probe = match beyond(k) {
                    None => Probe::Search(k.saturating_sub(1)),
                    Some(false) => Probe::Search(k + 1),
                    Some(true) if k == 0 => Probe::Found(0),
                    Some(true) => match beyond(k - 1) {
                        Some(false) | None => Probe::Found(k),
                        Some(true) => Probe::Search(k - 1),
                    },
                };
                return true;
            }
        };
        // Found at the last sample: the fit there, the search then starts
        // from it again.
        st.probe = Probe::Search(k);
        let a_p = q * pow2(k);
        let r = Readings {
            psi0_rad: None,
            psie_rad: Some(e),
            a_eq_m: Some(Observation {
                value: a_p,
                sigma: st.d.sigma_a_m,
            }),
        };
        // The fit without the left tip: mode 3 at a_p, and the axial force
        // of both arms there.
        let Ok(f) = inv.fit(&r) else {
            return true;
        };
        if f.friction_n < -c.max_friction_n {
            st.length.reference_at(Stop::Weight, c.lbar_m, &c.quad);
            st.fit_start = Start::Cold;
        }
        true
    }

    /// Homes the sliding length (the `Home` request): the rod rests
    /// against the configured home stop now, so its count is referenced
    /// there. Needs a configuration that homes (`homing` 1 or 2), a count
    /// that has stood still for the stability window on a quiet encoder;
    /// `NotStable` otherwise.
    pub fn home(&mut self, t_ms: u32) -> core::result::Result<(), CommandError> {
        // The check below needs the weighing tables.
        if self.building() {
            return Err(CommandError::NotStable);
        }
        let st = &mut self.st;
        let settled = t_ms.wrapping_sub(st.length.since_ms()) >= st.d.window_ms;
        if st.cfg.homing == 0 {
            return Err(CommandError::NotAtStop);
        }
        if !settled || st.length.fault() || !st.length.has_count() {
            return Err(CommandError::NotStable);
        }
        // At the weight's end stop the left arm is gone and its tip reads
        // alpha: a healthy left encoder that reads clearly less (more than
        // at 2 mm of arm, with 4 sigma to spare) says the rod is elsewhere.
        if home_stop(st.cfg.homing) == Stop::Weight {
            let reading = st.psi0.reading(&st.d.psi0);
            let at_2mm = self.fit.borrow().psi0_at(2e-3);
            if let (Some(r), Some(p)) = (reading, at_2mm) {
                if st.cfg.alpha_rad - r.value > (st.cfg.alpha_rad - p) + 4.0 * r.sigma {
                    return Err(CommandError::NotAtStop);
                }
            }
        }
        st.length
            .reference_at(home_stop(st.cfg.homing), st.cfg.lbar_m, &st.cfg.quad);
        st.fit_start = Start::Cold;
        st.restart_stability();
        Ok(())
    }

    /// The index mark's length (m) once it has been learned (homed, then
    /// over the mark) and the rod rests again: the application stores the
    /// configuration, which holds it as `index_a_m`. Once per learning.
    pub fn take_learned_index(&mut self, t_ms: u32) -> Option<f64> {
        let st = &mut self.st;
        if st.index_learned && !st.length.moving(t_ms) {
            st.index_learned = false;
            Some(st.cfg.index_a_m)
        } else {
            None
        }
    }

    /// The sliding length (m) a count stands for under the reference in
    /// force; `None` while not homed.
    pub fn length_of(&self, count: i32) -> Option<f64> {
        self.st.length.length_of(count)
    }

    /// Whether the sliding length is referenced (homed, or counting right
    /// from start).
    pub fn homed(&self) -> bool {
        self.st.length.referenced()
    }
}

/// The rod passed the length encoder's index mark, the hardware latching
/// `count` there. With the mark's length known the count is referenced
/// there (a reference lost to missed counts comes back; one that has
/// drifted by more than half a count is put right); homed and not known,
/// the mark's length is learned, for the application to store.
///
/// Only with an index configured (`quad_index` 1): without one the input
/// may float and its noise edges mean nothing. Referenced, a capture is
/// taken only within [`INDEX_WINDOW_COUNTS`] of where the mark is
/// expected (a count or two of drift is put right; further off it is a
/// noise edge, ignored).
pub(super) fn index_mark(st: &mut State, count: i32) {
    if st.cfg.quad_index == 0 || st.length.fault() {
        return;
    }
    let known = st.cfg.index_a_m;
    let q = 1.0 / st.cfg.quad.counts_per_m;
    if known >= 0.0 {
        let take = match st.length.length_of(count) {
            // Lost: the mark references it again.
            None => true,
            Some(a) => {
                let off = (a - known).abs();
                off > 0.5 * q && off <= INDEX_WINDOW_COUNTS * q
            }
        };
        if take {
            st.length.reference_count(count, known, &st.cfg.quad);
            st.fit_start = Start::Cold;
            st.restart_stability();
        }
    } else if let Some(a) = st.length.length_of(count) {
        if (0.0..=st.cfg.lbar_m).contains(&a) {
            st.cfg.index_a_m = a;
            st.index_learned = true;
        }
    }
}

/// How far (counts) from where a referenced length expects it an index
/// capture is still the mark.
pub const INDEX_WINDOW_COUNTS: f64 = 4.0;

/// How many samples in a row the end-stop switch must read closed before
/// it homes (a single noisy sample does not).
pub const HOME_SWITCH_SAMPLES: u16 = 20;

/// The end-stop switch at the home stop, this sample: closed for
/// [`HOME_SWITCH_SAMPLES`] in a row with the rod at rest, it references
/// the count at the stop; while the length is referenced, only when it
/// reads the rod near that stop (within twice the end margin and 8
/// counts), so that a stray closure elsewhere moves nothing.
pub(super) fn home_switch(st: &mut State, closed: bool, moving: bool, t_ms: u32) {
    st.switch_run = if closed {
        st.switch_run.saturating_add(1)
    } else {
        0
    };
    // At rest against the stop: the count has not moved at all for as
    // long as the switch has been closed (a count still creeping toward
    // the stop is not yet there).
    let settled = st.length.still_ms(t_ms) >= u32::from(HOME_SWITCH_SAMPLES);
    if st.switch_run < HOME_SWITCH_SAMPLES || st.cfg.homing == 0 || moving || !settled {
        return;
    }
    let stop = home_stop(st.cfg.homing);
    let at = match stop {
        Stop::Weight => 0.0,
        Stop::Counterweight => st.cfg.lbar_m,
    };
    let near = 2.0 * st.cfg.end_margin_m + 8.0 / st.cfg.quad.counts_per_m;
    if st.length.length().is_none_or(|a| (a - at).abs() <= near) {
        st.length.reference_at(stop, st.cfg.lbar_m, &st.cfg.quad);
    }
}

/// The end stop a `homing` key value homes at.
pub(super) fn home_stop(homing: u8) -> Stop {
    if homing == 2 {
        Stop::Counterweight
    } else {
        Stop::Weight
    }
}
