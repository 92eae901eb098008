//! Shared helpers of the core integration tests.
#![allow(dead_code)]

use elastica_core::Scale;

/// One row of `data/scale_reference.csv` (see tools/reference/scale_table.py).
#[derive(Debug, Clone)]
pub struct RefRow {
    pub kind: String,
    pub alpha_deg: f64,
    pub alpha_rad: f64,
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
        Scale::new(self.alpha_rad, self.p1, self.b, self.lbar, 0.1).unwrap()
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
                alpha_rad: p(2),
                p1: p(3),
                b: p(4),
                lbar: p(5),
                p2: p(6),
                psi0_deg: p(7),
                psie_deg: p(8),
                a_eq: p(9),
                m1: p(10),
                m2: p(11),
                s: p(12),
            }
        })
        .collect()
}

/// Relative difference |a - b| / |b| (absolute when b = 0).
pub fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        a.abs()
    } else {
        ((a - b) / b).abs()
    }
}
