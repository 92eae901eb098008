//! The weighing: core's friction-aware fit on the readings, and the
//! guidance back to balance from it.

use super::{Guidance, Pipeline, State};
use crate::pipeline::config::Config;
use core::borrow::BorrowMut;
use elastica_core::Error;
use elastica_core::invert::{FrictionFit, FrictionInverter, Observation, Readings};

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// Guidance back to balance from the latest weighing (`None` without
    /// a weight in range): the held force and its limit, and the distance
    /// to the balance of the weight read, found on the weighing tables
    /// (about as costly as a weighing: ask for it at the stream's rate,
    /// not every sample).
    pub fn guidance(&self) -> Option<Guidance> {
        let st = &self.st;
        st.last_gross?;
        let f = st.weighing.as_ref()?.fit.as_ref().ok()?;
        let spring = (st.cfg.spring_n_per_m, st.cfg.spring_rest_m);
        let psie = st.psie.reading(&st.d.psie).map(|o| o.value);
        let balance = self
            .fit
            .borrow()
            .balance_from(f.p2_n, f.a_eq_m, spring, psie);
        Some(Guidance {
            held_n: held_force(&st.cfg, f),
            held_sigma_n: f.friction_sigma_n,
            limit_n: st.cfg.max_friction_n,
            to_balance_m: balance.map(|(a, _)| a - f.a_eq_m),
            stiffness_n_per_m: balance.map(|(_, k)| k),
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
/// length. Without the right tip or a referenced length no weight is
/// given: the modes that do without one of them rest on the axial
/// balance, which the sleeve's friction breaks by up to its breakaway
/// force (hundreds of sigma).
pub(super) fn weigh(
    inv: &FrictionInverter,
    st: &mut State,
    r0: Option<Observation>,
    re: Option<Observation>,
    a: Option<f64>,
) -> Result<FrictionFit, Error> {
    let (Some(e), Some(a)) = (re, a) else {
        st.last_a_fit = None;
        return Err(Error::NoReadings);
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
    let readings = Readings {
        psi0_rad: r0,
        psie_rad: Some(e),
        a_eq_m: Some(Observation {
            value: elastica_core::clamp(a, 0.0, st.cfg.lbar_m),
            sigma: st.d.sigma_a_m,
        }),
    };
    let f = inv.fit_near(&readings, st.last_a_fit.take());
    st.last_a_fit = f.as_ref().ok().map(|f| f.a_eq_m);
    f
}
