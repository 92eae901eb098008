//! `elastica range`: where the scale can weigh.

use crate::cli::RangeArgs;
use crate::error::CliError;
use crate::output::Report;
use elastica_core::range::{
    Crossing, p2_max_for_sensitivity, p2_min, steelyard_crossings, steelyard_crossover,
};

/// Computes the measuring range.
pub fn run(a: &RangeArgs) -> Result<Report, CliError> {
    let s = super::scale(&a.scale, "range")?;
    let mut r = Report::default();
    // At the horizontal every positive weight has an equilibrium: the
    // minimum is 0 (not attained).
    r.num("p2_min_n", p2_min(&s)?.unwrap_or(0.0), "N");
    r.opt("steelyard_crossover_n", steelyard_crossover(&s)?, "N");
    // Every crossing: S can fall below the steelyard's and rise above it
    // again at larger weights.
    let mut crossings = [Crossing {
        p2_n: 0.0,
        steelyard_above: false,
    }; 16];
    let n = steelyard_crossings(&s, &mut crossings)?;
    r.int("steelyard_crossings", n as i64);
    for (i, c) in crossings[..n].iter().enumerate() {
        r.num(&format!("steelyard_crossing_{}_n", i + 1), c.p2_n, "N");
        r.text(
            &format!("steelyard_crossing_{}_above", i + 1),
            if c.steelyard_above {
                "steelyard more sensitive above"
            } else {
                "elastica more sensitive above"
            },
        );
    }
    if let Some(smin) = a.s_min {
        r.num("s_min_m_per_n", smin, "m/N");
        r.num("p2_max_n", p2_max_for_sensitivity(&s, smin)?, "N");
    }
    Ok(r)
}
