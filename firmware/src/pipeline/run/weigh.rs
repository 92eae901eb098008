//! The weighing: core's friction-aware fit on the readings, and the
//! guidance back to balance from it.

use super::{Guidance, Pipeline, State};
use crate::pipeline::config::Config;
use core::borrow::BorrowMut;
use elastica_core::Error;
use elastica_core::invert::{
    BalanceSearch, Bounded, FrictionFit, FrictionInverter, Observation, Readings, Start,
    fused_with_friction,
};

/// The left-table evaluations a weighing takes at most in one sample
/// (about 7,000 instructions each on a Cortex-M4F): a sliding sample
/// needs one or two; a fit from far off (the first after a reference, a
/// jump at an end stop) needed up to 13 in one tick and now goes on over
/// the next samples ([`FrictionInverter::fit_bounded`]).
pub(super) const FIT_EVALUATIONS: u16 = 2;

/// A guidance under way ([`Pipeline::start_guidance`]): the held force of
/// the weighing it started from, and the search for that weight's balance
/// on the weighing tables, advanced one table evaluation per
/// [`Pipeline::step_guidance`] (what a board does in its idle time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceSearch {
    /// The guidance without the balance.
    pub held: Guidance,
    /// The fitted sliding length it started from (m).
    a_fit_m: f64,
    search: BalanceSearch,
}

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// Guidance back to balance from the latest weighing (`None` without
    /// a weight in range): the held force and its limit, and the distance
    /// to the balance of the weight read, found on the weighing tables.
    /// The whole of a [`GuidanceSearch`] (a dozen table evaluations: a
    /// board runs it a step at a time, [`Pipeline::step_guidance`]).
    pub fn guidance(&self) -> Option<Guidance> {
        let mut g = self.start_guidance()?;
        loop {
            if let Some(done) = self.step_guidance(&mut g) {
                return Some(done);
            }
        }
    }

    /// Starts the guidance of the latest weighing (no table evaluation
    /// yet); `None` without a weight in range.
    pub fn start_guidance(&self) -> Option<GuidanceSearch> {
        let st = &self.st;
        st.last_gross?;
        let f = st.weighing.as_ref()?.fit.as_ref().ok()?;
        let spring = (st.cfg.spring_n_per_m, st.cfg.spring_rest_m);
        let psie = st.psie.reading(&st.d.psie).map(|o| o.value);
        Some(GuidanceSearch {
            held: Guidance {
                held_n: held_force(&st.cfg, f),
                held_sigma_n: f.friction_sigma_n,
                limit_n: st.cfg.max_friction_n,
                to_balance_m: None,
                stiffness_n_per_m: None,
            },
            a_fit_m: f.a_eq_m,
            search: BalanceSearch::new(self.fit.borrow(), f.p2_n, f.a_eq_m, spring, psie),
        })
    }

    /// One table evaluation of a guidance under way; the guidance once
    /// its search has ended. (Under tables rebuilt meanwhile the search
    /// ends without a balance.)
    pub fn step_guidance(&self, g: &mut GuidanceSearch) -> Option<Guidance> {
        let inv = self.fit.borrow();
        let balance = if inv.building() {
            None
        } else {
            g.search.step(inv)?
        };
        Some(Guidance {
            to_balance_m: balance.map(|(a, _)| a - g.a_fit_m),
            stiffness_n_per_m: balance.map(|(_, k)| k),
            ..g.held
        })
    }
}

/// The axial force the sleeve holds (N): the arms' net force less the
/// centring spring's, `F(a) - k (a - a_rest)`.
pub(super) fn held_force(c: &Config, f: &FrictionFit) -> f64 {
    f.friction_n - c.spring_n_per_m * (f.a_eq_m - c.spring_rest_m)
}

/// The weight from the right tip and the sliding length (and the left tip
/// when it works): core's friction-aware fit, started at the last fitted
/// length or where an unfinished one stopped. Without the right tip or a
/// referenced length no weight is given: the modes that do without one of
/// them rest on the axial balance, which the sleeve's friction breaks by
/// up to its breakaway force (hundreds of sigma). `None` while the fit is
/// unfinished after [`FIT_EVALUATIONS`] (it goes on at the next sample,
/// which weighs whether or not a reading moved).
pub(super) fn weigh(
    inv: &FrictionInverter,
    st: &mut State,
    r0: Option<Observation>,
    re: Option<Observation>,
    a: Option<f64>,
) -> Option<Result<FrictionFit, Error>> {
    let (Some(e), Some(a)) = (re, a) else {
        st.fit_start = Start::Cold;
        return Some(Err(Error::NoReadings));
    };
    // B's uncertainty is the left-arm model's: the bend alpha - psi0
    // scales with 1/B (exactly for a small bend, less for a large one), so
    // the model's psi0 carries (alpha - psi0) b_rel_sigma beside the
    // reading's own sigma, and chi-square does not call a drifted B an
    // inconsistency the sigma already allows for.
    let r0 = r0.map(|o| {
        let m = (st.cfg.alpha_rad - o.value) * st.cfg.b_rel_sigma;
        Observation {
            value: o.value,
            sigma: libm::sqrt(o.sigma * o.sigma + m * m),
        }
    });
    let a = elastica_core::clamp(a, 0.0, st.cfg.lbar_m);
    let readings = Readings {
        psi0_rad: r0,
        psie_rad: Some(e),
        a_eq_m: Some(Observation {
            value: a,
            sigma: st.d.sigma_a_m,
        }),
    };
    // A fit near the last starts where the length reading moved it: the
    // last fit's offset from its reading carried to this reading (a
    // sliding rod's fit then takes one table evaluation, not two).
    let start = match core::mem::replace(&mut st.fit_start, Start::Cold) {
        Start::Near(offset) => Start::Near(a + offset),
        other => other,
    };
    let f = match inv.fit_bounded(&readings, start, FIT_EVALUATIONS) {
        Ok(Some(Bounded::Fit(f))) => Ok(f),
        Ok(Some(Bounded::Unfinished(p))) => {
            st.fit_start = Start::Resume(p);
            st.weigh_next = true;
            return None;
        }
        // Beyond the tables: the exact fit.
        Ok(None) => fused_with_friction(inv.scale(), &readings),
        Err(e) => Err(e),
    };
    if let Ok(f) = &f {
        st.fit_start = Start::Near(f.a_eq_m - a);
    }
    Some(f)
}
