//! Shared helpers of the core integration tests.
#![allow(dead_code)]

use elastica_core::Scale;

/// One row of `data/scale_reference.csv` (see tools/reference/scale_table.py).
#[derive(Debug, Clone)]
pub struct RefRow {
    pub kind: String,
    pub alpha_deg: f64,
    pub p1: f64,
    pub b: f64,
    pub lbar: f64,
    pub p2: f64,
    pub psi0_deg: f64,
    pub psie_deg: f64,
    pub a_eq: f64,
    pub m1: f64,
    pub m2: f64,
    pub s: f64,
}

impl RefRow {
    pub fn scale(&self) -> Scale {
        Scale::new(self.alpha_deg.to_radians(), self.p1, self.b, self.lbar, 0.1).unwrap()
    }
}

pub fn scale_reference() -> Vec<RefRow> {
    include_str!("../data/scale_reference.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("kind"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let p = |i: usize| f[i].parse::<f64>().unwrap();
            RefRow {
                kind: f[0].to_string(),
                alpha_deg: p(1),
                p1: p(2),
                b: p(3),
                lbar: p(4),
                p2: p(5),
                psi0_deg: p(6),
                psie_deg: p(7),
                a_eq: p(8),
                m1: p(9),
                m2: p(10),
                s: p(11),
            }
        })
        .collect()
}

/// Relative difference |a - b| / |b| (absolute when b = 0).
pub fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 { a.abs() } else { ((a - b) / b).abs() }
}
