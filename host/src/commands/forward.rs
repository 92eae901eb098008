//! `elastica forward`: the equilibrium under a weight.

use crate::cli::ForwardArgs;
use crate::error::CliError;
use crate::output::Report;
use elastica_core::{
    Scale, derivatives, equilibrium, sliding_stiffness, steelyard_a_eq, steelyard_sensitivity,
};

/// The steelyard of the scale `s` under `p2_n` (N), the lever the
/// elastica is compared with: its sensitivity and its sliding length.
pub fn steelyard(r: &mut Report, s: &Scale, p2_n: f64) -> Result<(), CliError> {
    r.num(
        "steelyard_sensitivity_m_per_n",
        steelyard_sensitivity(s, p2_n)?,
        "m/N",
    )
    .num("steelyard_a_eq_m", steelyard_a_eq(s, p2_n)?, "m");
    Ok(())
}

/// Runs the forward model.
pub fn run(a: &ForwardArgs) -> Result<Report, CliError> {
    let s = super::scale(&a.scale, "forward")?;
    let e = equilibrium(&s, a.p2).map_err(|e| super::with_limit(&s, a.p2, e))?;
    let d = derivatives(&s, &e);
    let mut r = Report::default();
    r.num("p2_n", e.p2_n, "N")
        .num("psi0_deg", e.psi0_rad.to_degrees(), "deg")
        .num("psie_deg", e.psie_rad.to_degrees(), "deg")
        .num("theta0_deg", e.theta0_rad.to_degrees(), "deg")
        .num("theta_end_deg", e.theta_end_rad.to_degrees(), "deg")
        .num("a_eq_m", e.a_eq_m, "m")
        .num("m1_nm", e.m1_nm, "N m")
        .num("m2_nm", e.m2_nm, "N m")
        .num("sensitivity_m_per_n", d.da_dp2, "m/N");
    steelyard(&mut r, &s, a.p2)?;
    // dF/da > 0: the frictionless equilibrium is unstable in sliding.
    r.num(
        "sliding_stiffness_n_per_m",
        sliding_stiffness(&s, &e)?,
        "N/m",
    );
    Ok(r)
}
