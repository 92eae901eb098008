//! The trace format: CSV with `#` comment lines recording the scenario, the
//! seed and every parameter, then one header line naming every column with
//! its unit, then one row per sample. A trace alone is enough to replay and
//! check a run; a real instrument records the same columns (the `true_*`
//! ones empty).
//!
//! Version 2 adds what a homing board reads beside the encoders: the
//! end-stop switch, the hardware counter, and the counts its captures
//! latched at the index pulse's edges. [`Reader`] reads both versions (a
//! version 1 trace has no switch, counter or index: its length is taken
//! from the A/B lines alone).
//!
//! Writing goes through `core::fmt::Write` and reading splits borrowed
//! lines, so both run without allocation.

use crate::mechanics::Motion;
use crate::params::SimParams;
use crate::sensors::AngleReading;
use crate::simulator::{Sample, Truth};
use core::fmt::{Result, Write};

/// Format version, first line of every trace written.
pub const VERSION: &str = "# elastica-trace v2";

/// The first line of a version 1 trace (still read).
pub const VERSION_1: &str = "# elastica-trace v1";

/// The column names, in order.
pub const COLUMNS: [&str; 25] = [
    "t_s",
    "psi0_code",
    "psi0_valid",
    "psi0_fresh",
    "psie_code",
    "psie_valid",
    "psie_fresh",
    "quad_a",
    "quad_b",
    "home_switch",
    "quad_counter",
    "quad_counter_last",
    "quad_index_rise_count",
    "quad_index_fall_count",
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

/// The columns a trace must have, in either version.
const REQUIRED: [Col; 9] = [
    Col::T,
    Col::Psi0Code,
    Col::Psi0Valid,
    Col::Psi0Fresh,
    Col::PsieCode,
    Col::PsieValid,
    Col::PsieFresh,
    Col::QuadA,
    Col::QuadB,
];

/// The fields of a row that are looked at (a trace may carry more
/// columns of its own after them).
const MAX_FIELDS: usize = 64;

/// A field that is none of [`COLUMNS`].
const NOT_OURS: u8 = u8::MAX;

/// A column by its place in [`COLUMNS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
enum Col {
    T,
    Psi0Code,
    Psi0Valid,
    Psi0Fresh,
    PsieCode,
    PsieValid,
    PsieFresh,
    QuadA,
    QuadB,
    HomeSwitch,
    Counter,
    CounterLast,
    IndexRise,
    IndexFall,
    TrueP2,
    TrueP1,
    TrueA,
    TrueV,
    TruePsi0,
    TruePsie,
    TrueForce,
    TrueB,
    TrueTemp,
    TrueMotion,
    TrueCount,
}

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

/// An optional count: the number, or an empty field.
struct Opt(Option<i64>);

impl core::fmt::Display for Opt {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> Result {
        match self.0 {
            Some(c) => write!(f, "{c}"),
            None => Ok(()),
        }
    }
}

/// Writes one row.
pub fn write_row<W: Write>(w: &mut W, s: &Sample) -> Result {
    let t = &s.truth;
    writeln!(
        w,
        "{:?},{},{},{},{},{},{},{},{},{},{},{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{}",
        s.t_s,
        s.psi0.code,
        s.psi0.valid as u8,
        s.psi0.fresh as u8,
        s.psie.code,
        s.psie.valid as u8,
        s.psie.fresh as u8,
        s.quad_a as u8,
        s.quad_b as u8,
        s.home_switch as u8,
        s.quad_counter,
        s.quad_counter_last,
        Opt(s.quad_index),
        Opt(s.quad_index_fall),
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

/// Why a trace cannot be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceError {
    /// The header line lacks a column every trace has.
    MissingColumn(&'static str),
    /// A row's field is empty where a value is needed, or not a number of
    /// its kind (a 0-based row and the column's name).
    BadField {
        /// The row, counted from 0 after the header line.
        row: u64,
        /// The column.
        column: &'static str,
    },
}

impl core::fmt::Display for TraceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> Result {
        match self {
            TraceError::MissingColumn(c) => write!(f, "the trace has no column {c}"),
            TraceError::BadField { row, column } => {
                write!(f, "row {}: bad field {column}", row + 1)
            }
        }
    }
}

/// A parameter line of the comment block (`# name = value`), if the line
/// is one with a numeric value.
pub fn header_param(line: &str) -> Option<(&str, f64)> {
    let (k, v) = line.strip_prefix('#')?.split_once('=')?;
    Some((k.trim(), v.trim().parse().ok()?))
}

/// A trace's text in its three parts: the comment lines, the header line
/// naming the columns (`None` when the text has none) and the rows.
pub fn parts(
    text: &str,
) -> (
    impl Iterator<Item = &str>,
    Option<&str>,
    impl Iterator<Item = &str>,
) {
    let comments = text.lines().take_while(|l| l.starts_with('#'));
    let mut rest = text.lines().skip_while(|l| l.starts_with('#'));
    let header = rest.next();
    (comments, header, rest)
}

/// The simulated instrument a trace's comment lines record: the
/// reference instrument ([`SimParams::default`]) with every parameter line
/// set (the scenario's name, seed and duration are not parameters and are
/// passed over). A parameter whose value is outside its domain is the
/// error, with its name and value.
pub fn params_of<'a, I: IntoIterator<Item = &'a str>>(
    comments: I,
) -> core::result::Result<SimParams, (&'a str, f64)> {
    let mut p = SimParams::default();
    for (k, v) in comments.into_iter().filter_map(header_param) {
        if p.set(k, v) == Err(crate::params::ParamError::Invalid) {
            return Err((k, v));
        }
    }
    Ok(p)
}

/// Reads the rows of a trace whose header line has been seen.
#[derive(Debug, Clone)]
pub struct Reader {
    /// For each of [`COLUMNS`], its place in the trace's rows.
    place: [Option<u8>; COLUMNS.len()],
    /// For each of the trace's first [`MAX_FIELDS`] fields, which of
    /// [`COLUMNS`] it is ([`NOT_OURS`] for a column not ours).
    of_field: [u8; MAX_FIELDS],
    /// The counter at the row before (a version 1 trace, or a first row).
    last_counter: Option<i64>,
    rows: u64,
}

impl Reader {
    /// A reader for the rows under this header line (the column names):
    /// any order, unknown columns skipped.
    pub fn new(header: &str) -> core::result::Result<Self, TraceError> {
        let mut place = [None; COLUMNS.len()];
        let mut of_field = [NOT_OURS; MAX_FIELDS];
        for (i, name) in header.trim_end().split(',').enumerate().take(MAX_FIELDS) {
            if let Some(c) = COLUMNS.iter().position(|c| *c == name.trim()) {
                place[c] = u8::try_from(i).ok();
                of_field[i] = c as u8;
            }
        }
        for c in REQUIRED {
            if place[c as usize].is_none() {
                return Err(TraceError::MissingColumn(COLUMNS[c as usize]));
            }
        }
        Ok(Reader {
            place,
            of_field,
            last_counter: None,
            rows: 0,
        })
    }

    /// Whether the trace carries the board's counter, switch and index
    /// captures (version 2), so that a hardware counter can be replayed.
    pub fn has_counter(&self) -> bool {
        self.place[Col::Counter as usize].is_some()
    }

    /// The next row as a sample. Columns the trace lacks read as nothing
    /// happened: the switch open, no index capture, the counter from the
    /// recorded truth (else 0), the truth NaN where not recorded.
    pub fn row(&mut self, line: &str) -> core::result::Result<Sample, TraceError> {
        let mut fields: [&str; COLUMNS.len()] = [""; COLUMNS.len()];
        let mut seen = [false; COLUMNS.len()];
        for (i, v) in line.trim_end().split(',').enumerate().take(MAX_FIELDS) {
            let c = usize::from(self.of_field[i]);
            if c < COLUMNS.len() {
                fields[c] = v;
                seen[c] = true;
            }
        }
        let row = self.rows;
        let bad = |c: Col| TraceError::BadField {
            row,
            column: COLUMNS[c as usize],
        };
        let int = |c: Col| fields[c as usize].parse::<i64>().map_err(|_| bad(c));
        let opt_int = |c: Col| match fields[c as usize] {
            "" => Ok(None),
            v => v.parse::<i64>().map(Some).map_err(|_| bad(c)),
        };
        let flag = |c: Col| match fields[c as usize] {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(bad(c)),
        };
        let num = |c: Col| fields[c as usize].parse::<f64>().map_err(|_| bad(c));
        let truth = |c: Col| fields[c as usize].parse::<f64>().unwrap_or(f64::NAN);
        for c in REQUIRED {
            if !seen[c as usize] {
                return Err(bad(c));
            }
        }
        let t_s = num(Col::T)?;
        if !t_s.is_finite() {
            return Err(bad(Col::T));
        }
        let code = |c: Col| u16::try_from(int(c)?).map_err(|_| bad(c));
        let psi0 = AngleReading {
            code: code(Col::Psi0Code)?,
            valid: flag(Col::Psi0Valid)?,
            fresh: flag(Col::Psi0Fresh)?,
        };
        let psie = AngleReading {
            code: code(Col::PsieCode)?,
            valid: flag(Col::PsieValid)?,
            fresh: flag(Col::PsieFresh)?,
        };
        let true_count = opt_int(Col::TrueCount).ok().flatten();
        let counter = if self.has_counter() {
            int(Col::Counter)?
        } else {
            true_count.unwrap_or(0)
        };
        let counter_last = match self.place[Col::CounterLast as usize] {
            Some(_) => int(Col::CounterLast)?,
            None => self.last_counter.unwrap_or(counter),
        };
        let home_switch = match self.place[Col::HomeSwitch as usize] {
            Some(_) => flag(Col::HomeSwitch)?,
            None => false,
        };
        let motion = match fields[Col::TrueMotion as usize] {
            "sliding" => Motion::Sliding,
            "end_stop" => Motion::EndStop,
            _ => Motion::Stuck,
        };
        let s = Sample {
            t_s,
            psi0,
            psie,
            quad_a: flag(Col::QuadA)?,
            quad_b: flag(Col::QuadB)?,
            quad_counter: counter,
            home_switch,
            quad_index: opt_int(Col::IndexRise)?,
            quad_index_fall: opt_int(Col::IndexFall)?,
            quad_counter_last: counter_last,
            truth: Truth {
                p2_n: truth(Col::TrueP2),
                p1_n: truth(Col::TrueP1),
                a_m: truth(Col::TrueA),
                v_m_per_s: truth(Col::TrueV),
                psi0_rad: truth(Col::TruePsi0).to_radians(),
                psie_rad: truth(Col::TruePsie).to_radians(),
                axial_force_n: truth(Col::TrueForce),
                b_nm2: truth(Col::TrueB),
                temp_c: truth(Col::TrueTemp),
                motion,
                quad_count: true_count.unwrap_or(counter),
            },
        };
        self.last_counter = Some(counter);
        self.rows += 1;
        Ok(s)
    }
}
