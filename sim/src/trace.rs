//! The trace format: CSV with `#` comment lines recording the scenario, the
//! seed and every parameter, then one header line naming every column with
//! its unit, then one row per sample. A trace alone is enough to replay and
//! check a run; a real instrument records the same columns (the `true_*`
//! ones empty).
//!
//! Writing goes through `core::fmt::Write`, so it runs without allocation.

use crate::params::SimParams;
use crate::simulator::Sample;
use core::fmt::{Result, Write};

/// Format version, first line of every trace.
pub const VERSION: &str = "# elastica-trace v1";

/// The column names, in order.
pub const COLUMNS: [&str; 20] = [
    "t_s",
    "psi0_code",
    "psi0_valid",
    "psi0_fresh",
    "psie_code",
    "psie_valid",
    "psie_fresh",
    "quad_a",
    "quad_b",
    "true_p2_n",
    "true_p1_n",
    "true_a_eq_m",
    "true_v_m_per_s",
    "true_psi0_deg",
    "true_psie_deg",
    "true_axial_force_n",
    "true_b_nm2",
    "true_temp_c",
    "true_motion",
    "true_quad_count",
];

/// Writes the comment block and the header line.
pub fn write_header<W: Write>(
    w: &mut W,
    scenario: &str,
    seed: u64,
    duration_s: f64,
    p: &SimParams,
) -> Result {
    writeln!(w, "{VERSION}")?;
    writeln!(w, "# scenario = {scenario}")?;
    writeln!(w, "# seed = {seed}")?;
    writeln!(w, "# duration_s = {duration_s}")?;
    let rows = p.entries();
    for (k, v) in rows {
        writeln!(w, "# {k} = {v:?}")?;
    }
    for (i, c) in COLUMNS.iter().enumerate() {
        if i > 0 {
            w.write_char(',')?;
        }
        w.write_str(c)?;
    }
    w.write_char('\n')
}

/// Writes one row.
pub fn write_row<W: Write>(w: &mut W, s: &Sample) -> Result {
    let t = &s.truth;
    writeln!(
        w,
        "{:?},{},{},{},{},{},{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{}",
        s.t_s,
        s.psi0.code,
        s.psi0.valid as u8,
        s.psi0.fresh as u8,
        s.psie.code,
        s.psie.valid as u8,
        s.psie.fresh as u8,
        s.quad_a as u8,
        s.quad_b as u8,
        t.p2_n,
        t.p1_n,
        t.a_m,
        t.v_m_per_s,
        t.psi0_rad.to_degrees(),
        t.psie_rad.to_degrees(),
        t.axial_force_n,
        t.b_nm2,
        t.temp_c,
        t.motion.name(),
        t.quad_count
    )
}
