//! The physics on arrays: each element goes through the command line's
//! own command (`forward`, `invert`, `range`, the design's rows), built
//! from the element's inputs as the command line builds it from flags.

use crate::errors::{choice, to_py};
use crate::table::{Cell, Row, columns, run};
use elastica_host::cli::{
    DEFAULT_L_STAR_M, DESIGN_POINTS, DesignArgs, ForwardArgs, InvertArgs, Mode, RangeArgs,
    ScaleArgs,
};
use elastica_host::commands::{design as design_cmd, forward, invert, range, scale};
use elastica_host::error::CliError;
use elastica_host::output::Report;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::collections::HashMap;

/// The inputs of a call: named columns of equal length (broadcast by the
/// Python side), an absent name being an option not given.
struct Inputs {
    cols: HashMap<String, Vec<f64>>,
}

impl Inputs {
    fn get(&self, name: &str, i: usize) -> Option<f64> {
        self.cols.get(name).and_then(|c| c.get(i).copied())
    }

    fn need(&self, name: &str, i: usize) -> Result<f64, CliError> {
        self.get(name, i)
            .ok_or_else(|| CliError::invalid(format!("{name} is required")))
    }

    fn scale(&self, i: usize) -> Result<ScaleArgs, CliError> {
        Ok(ScaleArgs {
            alpha_deg: self.need("alpha_deg", i)?,
            p1: self.need("p1", i)?,
            b: self.get("b", i),
            lbar: self.get("lbar", i),
            l_star: self.get("l_star", i).unwrap_or(DEFAULT_L_STAR_M),
            json: true,
        })
    }
}

fn report_row(r: &Report) -> Row {
    r.rows()
        .map(|(k, v)| (k.to_string(), Cell::of_value(v)))
        .collect()
}

fn json_row(v: &serde_json::Value) -> Row {
    v.as_object()
        .map(|o| {
            o.iter()
                .map(|(k, v)| (k.clone(), Cell::of_json(v)))
                .collect()
        })
        .unwrap_or_default()
}

/// `table(command, n, inputs, options, raise_errors)`: runs `command`
/// (`forward`, `invert`, `range`, `steelyard`, `design_point`) on `n` elements and
/// returns its columns (`table::columns`). With `raise_errors`, the first
/// element that fails raises the command line's error, its flat index in
/// the exception's `index`; without, its row is masked.
#[pyfunction]
#[pyo3(signature = (command, n, inputs, options, raise_errors))]
pub fn table<'py>(
    py: Python<'py>,
    command: &str,
    n: usize,
    inputs: HashMap<String, PyReadonlyArray1<'py, f64>>,
    options: HashMap<String, String>,
    raise_errors: bool,
) -> PyResult<Bound<'py, PyList>> {
    let mut cols = HashMap::new();
    for (k, a) in &inputs {
        let v = a.as_slice()?.to_vec();
        if v.len() != n {
            return Err(to_py(
                py,
                &CliError::invalid(format!("{k}: {} values where {n} were expected", v.len())),
                None,
            ));
        }
        cols.insert(k.clone(), v);
    }
    let inp = Inputs { cols };
    let rows = match command {
        "forward" => run(py, n, raise_errors, |i| {
            let a = ForwardArgs {
                scale: inp.scale(i)?,
                p2: inp.need("p2", i)?,
            };
            forward::run(&a).map(|r| report_row(&r))
        }),
        "invert" => {
            let mode = choice::<Mode>("mode", options.get("mode").map_or("fused", String::as_str))
                .map_err(|e| to_py(py, &e, None))?;
            run(py, n, raise_errors, |i| {
                let a = InvertArgs {
                    scale: inp.scale(i)?,
                    psi0_deg: inp.get("psi0_deg", i),
                    psie_deg: inp.get("psie_deg", i),
                    a_eq: inp.get("a_eq", i),
                    sigma_psi_deg: inp.get("sigma_psi_deg", i),
                    sigma_a_eq: inp.get("sigma_a_eq", i),
                    mode,
                    spring_n_per_m: inp.get("spring_n_per_m", i),
                    spring_rest_m: inp.get("spring_rest_m", i),
                };
                invert::run(&a).map(|r| report_row(&r))
            })
        }
        "range" => run(py, n, raise_errors, |i| {
            let a = RangeArgs {
                scale: inp.scale(i)?,
                s_min: inp.get("s_min", i),
            };
            range::run(&a).map(|r| report_row(&r))
        }),
        "steelyard" => run(py, n, raise_errors, |i| {
            let s = scale(&inp.scale(i)?, "the steelyard")?;
            let p2 = inp.need("p2", i)?;
            let mut r = Report::default();
            r.num("p2_n", p2, "N");
            forward::steelyard(&mut r, &s, p2)?;
            Ok(report_row(&r))
        }),
        "design_point" => run(py, n, raise_errors, |i| {
            let sa = inp.scale(i)?;
            let s = scale(&sa, "design")?;
            let p = elastica_core::design::design_point(
                &s,
                inp.need("p2", i)?,
                inp.need("friction_n", i)?,
                inp.get("spring_n_per_m", i),
            )?;
            Ok(json_row(&design_cmd::point_json(&p)))
        }),
        other => {
            return Err(to_py(
                py,
                &CliError::invalid(format!("unknown command {other:?}")),
                None,
            ));
        }
    };
    match rows {
        Ok(rows) => columns(py, &rows),
        Err((i, e)) => Err(to_py(py, &e, Some(i))),
    }
}

/// The scale's arguments as the command line takes them, B and lbar given.
fn scale_args(alpha_deg: f64, p1: f64, b: f64, lbar: f64, l_star: Option<f64>) -> ScaleArgs {
    ScaleArgs {
        alpha_deg,
        p1,
        b: Some(b),
        lbar: Some(lbar),
        l_star: l_star.unwrap_or(DEFAULT_L_STAR_M),
        json: true,
    }
}

/// `shape(alpha_deg, p1, b, lbar, p2, l_star, points)`: the deformed rod
/// as `(x_m, y_m)` arrays of `points` points (4 to 100000), the left tip
/// first, the sleeve's entry at the origin, as `elastica plot shape`
/// draws it.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn shape<'py>(
    py: Python<'py>,
    alpha_deg: f64,
    p1: f64,
    b: f64,
    lbar: f64,
    p2: f64,
    l_star: Option<f64>,
    points: i64,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let sa = scale_args(alpha_deg, p1, b, lbar, l_star);
    let pts = py
        .detach(|| elastica_host::plot::shape::points(&sa, p2, points))
        .map_err(|e| to_py(py, &e, None))?;
    let x: Vec<f64> = pts.iter().map(|p| p.x_m).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.y_m).collect();
    Ok((x.into_pyarray(py).into_any(), y.into_pyarray(py).into_any()))
}

/// `design(alpha_deg, p1, b, lbar, friction_n, spring_n_per_m, p2_max,
/// points, rest_at_n, l_star)`: `elastica design --json`, as its JSON text.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn design(
    py: Python<'_>,
    alpha_deg: f64,
    p1: f64,
    b: f64,
    lbar: f64,
    friction_n: f64,
    spring_n_per_m: Option<f64>,
    p2_max: Option<f64>,
    points: i64,
    rest_at_n: Option<f64>,
    l_star: Option<f64>,
) -> PyResult<String> {
    let rows = u16::try_from(points)
        .ok()
        .filter(|p| DESIGN_POINTS.contains(&i64::from(*p)))
        .ok_or_else(|| {
            to_py(
                py,
                &CliError::invalid(format!(
                    "invalid value '{points}' for '--points <POINTS>': {points} is not in {}..={}",
                    DESIGN_POINTS.start(),
                    DESIGN_POINTS.end()
                )),
                None,
            )
        })?;
    let a = DesignArgs {
        scale: scale_args(alpha_deg, p1, b, lbar, l_star),
        friction_n,
        spring_n_per_m,
        p2_max,
        points: rows,
        rest_at_n,
    };
    py.detach(|| design_cmd::design_json(&a))
        .map(|v| v.to_string())
        .map_err(|e| to_py(py, &e, None))
}
