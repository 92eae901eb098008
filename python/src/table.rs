//! Results as columns: every element's report (the command line's keys
//! and values) gathered key by key into arrays, with a mask where an
//! element has no value (JSON's null), never a NaN.

use elastica_host::error::CliError;
use elastica_host::output::Value;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::collections::HashMap;

/// One value of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A finite number.
    Num(f64),
    /// An integer (a count, flags).
    Int(i64),
    /// A string.
    Str(String),
    /// No value.
    Null,
}

impl Cell {
    /// A report's value; a number that is not finite is no value.
    pub fn of_value(v: &Value) -> Cell {
        match v {
            Value::Num(x) | Value::Shown(x, _) => Cell::of_number(*x),
            Value::Int(i) => Cell::Int(*i),
            Value::Hex(h) => Cell::Int(i64::from(*h)),
            Value::Str(s) => Cell::Str(s.clone()),
            Value::Null => Cell::Null,
        }
    }

    /// A number, or no value when it is not finite.
    pub fn of_number(x: f64) -> Cell {
        if x.is_finite() {
            Cell::Num(x)
        } else {
            Cell::Null
        }
    }

    /// A JSON value of a flat object.
    pub fn of_json(v: &serde_json::Value) -> Cell {
        match v {
            serde_json::Value::Number(n) => match n.as_i64() {
                Some(i) if !n.is_f64() => Cell::Int(i),
                _ => n.as_f64().map_or(Cell::Null, Cell::of_number),
            },
            serde_json::Value::String(s) => Cell::Str(s.clone()),
            serde_json::Value::Bool(b) => Cell::Int(i64::from(*b)),
            _ => Cell::Null,
        }
    }
}

/// One element's row: keys in the report's order.
pub type Row = Vec<(String, Cell)>;

/// Runs `f` on every element `0..n` without the interpreter's lock; with
/// `raise`, stops at the first failure and returns it with its index.
/// Without, a failed element is a row of no values.
pub fn run<F>(
    py: Python<'_>,
    n: usize,
    raise: bool,
    f: F,
) -> Result<Vec<Option<Row>>, (usize, CliError)>
where
    F: Fn(usize) -> Result<Row, CliError> + Send + Sync,
{
    py.detach(|| {
        let mut rows = Vec::with_capacity(n);
        for i in 0..n {
            match f(i) {
                Ok(r) => rows.push(Some(r)),
                Err(e) if raise => return Err((i, e)),
                Err(_) => rows.push(None),
            }
        }
        Ok(rows)
    })
}

/// The columns as a Python list of `(key, kind, data, mask)`: kind `"f"`
/// (float64 array), `"i"` (int64 array) or `"s"` (list of str or None);
/// mask a bool array (True: no value) or None when every element has one.
pub fn columns<'py>(py: Python<'py>, rows: &[Option<Row>]) -> PyResult<Bound<'py, PyList>> {
    let mut keys: Vec<&str> = Vec::new();
    let mut at: HashMap<&str, usize> = HashMap::new();
    for (k, _) in rows.iter().flatten().flatten() {
        if !at.contains_key(k.as_str()) {
            at.insert(k, keys.len());
            keys.push(k);
        }
    }
    let mut cols: Vec<Vec<&Cell>> = vec![vec![&Cell::Null; rows.len()]; keys.len()];
    for (i, row) in rows.iter().enumerate() {
        for (k, c) in row.iter().flatten() {
            cols[at[k.as_str()]][i] = c;
        }
    }
    let out = PyList::empty(py);
    for (k, col) in keys.iter().zip(&cols) {
        let missing: Vec<bool> = col.iter().map(|c| matches!(c, Cell::Null)).collect();
        let mask = if missing.iter().any(|&m| m) {
            missing.into_pyarray(py).into_any()
        } else {
            py.None().into_bound(py)
        };
        let texts = col.iter().any(|c| matches!(c, Cell::Str(_)));
        let floats = col.iter().any(|c| matches!(c, Cell::Num(_)));
        if texts {
            let v: Vec<Option<String>> = col
                .iter()
                .map(|c| match c {
                    Cell::Str(s) => Some(s.clone()),
                    _ => None,
                })
                .collect();
            out.append((k, "s", v, mask))?;
        } else if floats {
            let v: Vec<f64> = col
                .iter()
                .map(|c| match c {
                    Cell::Num(x) => *x,
                    Cell::Int(i) => *i as f64,
                    _ => 0.0,
                })
                .collect();
            out.append((k, "f", v.into_pyarray(py), mask))?;
        } else {
            let v: Vec<i64> = col
                .iter()
                .map(|c| match c {
                    Cell::Int(i) => *i,
                    _ => 0,
                })
                .collect();
            out.append((k, "i", v.into_pyarray(py), mask))?;
        }
    }
    Ok(out)
}
