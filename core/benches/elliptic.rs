//! Speed and worst error of core's elliptic functions beside the `ellip`
//! crate (1.2, parameter convention m = k^2) on the same inputs: the rows of
//! the mpmath reference table. Compares against ellip's best calls (the
//! Bulirsch routines fed the complementary modulus) as well as its
//! Legendre-form ones. Run: `cargo bench -p elastica-core --bench elliptic`.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// criterion_group! makes a public function without documentation.
#![allow(missing_docs)]

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use elastica_core::elliptic::{ellip_e_inc, ellip_f, ellip_k, k_minus_f};
use std::f64::consts::FRAC_PI_2;

#[path = "../tests/common/elliptic_table.rs"]
mod elliptic_table;
use elliptic_table::{Row, table, ulps};

fn kc(k: f64) -> f64 {
    ((1.0 - k) * (1.0 + k)).sqrt()
}

type Fun = Box<dyn Fn(f64, f64) -> f64>;

/// (name, rows used, candidates).
/// Inputs (x, k) with their reference (hi, lo).
type Points = Vec<(f64, f64, f64, f64)>;

/// A function, the rows used, and the candidate implementations.
type Suite = (&'static str, Points, Vec<(&'static str, Fun)>);

fn suites(t: &[Row]) -> Vec<Suite> {
    let pick = |f: &str, keep: &dyn Fn(&Row) -> bool| -> Points {
        t.iter()
            .filter(|r| r.func == f && keep(r))
            .map(|r| (r.x, r.k, r.hi, r.lo))
            .collect()
    };
    // ellip's routines take 0 <= k < 1 and (el1) |phi| < pi/2: use those rows.
    let k_rows = pick("K", &|r| r.k >= 0.0 && r.k < 1.0);
    let f_rows = pick("F", &|r| r.k < 1.0 && r.x > 0.0 && r.x < FRAC_PI_2);
    let e_rows = pick("Einc", &|r| r.k < 1.0 && r.x > 0.0 && r.x < FRAC_PI_2);
    let kf_rows = pick("KmF", &|r| {
        r.k > 0.0 && r.k < 1.0 && r.x > 0.0 && r.x < FRAC_PI_2
    });
    vec![
        (
            "K(k)",
            k_rows,
            vec![
                ("core ellip_k", Box::new(|_, k| ellip_k(k).unwrap()) as Fun),
                (
                    "ellip cel1(kc)",
                    Box::new(|_, k| ellip::cel1(kc(k)).unwrap_or(f64::NAN)),
                ),
                (
                    "ellip ellipk(k^2)",
                    Box::new(|_, k| ellip::ellipk(k * k).unwrap_or(f64::NAN)),
                ),
            ],
        ),
        (
            "F(phi,k)",
            f_rows,
            vec![
                (
                    "core ellip_f",
                    Box::new(|x, k| ellip_f(x, k).unwrap()) as Fun,
                ),
                (
                    "ellip el1(tan phi, kc)",
                    Box::new(|x, k| ellip::el1(x.tan(), kc(k)).unwrap_or(f64::NAN)),
                ),
                (
                    "ellip ellipf(phi, k^2)",
                    Box::new(|x, k| ellip::ellipf(x, k * k).unwrap_or(f64::NAN)),
                ),
            ],
        ),
        (
            "E(phi,k)",
            e_rows,
            vec![
                (
                    "core ellip_e_inc",
                    Box::new(|x, k| ellip_e_inc(x, k).unwrap()) as Fun,
                ),
                (
                    "ellip ellipeinc(phi, k^2)",
                    Box::new(|x, k| ellip::ellipeinc(x, k * k).unwrap_or(f64::NAN)),
                ),
            ],
        ),
        (
            "K-F(m,k)",
            kf_rows,
            vec![
                (
                    "core k_minus_f",
                    Box::new(|x, k| k_minus_f(x, k).unwrap()) as Fun,
                ),
                (
                    "ellip el1(cot m / kc, kc)",
                    Box::new(|x, k| ellip::el1(1.0 / (x.tan() * kc(k)), kc(k)).unwrap_or(f64::NAN)),
                ),
                (
                    "ellip ellipk - ellipf",
                    Box::new(|x, k| {
                        ellip::ellipk(k * k).unwrap_or(f64::NAN)
                            - ellip::ellipf(x, k * k).unwrap_or(f64::NAN)
                    }),
                ),
            ],
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let t = table();
    println!("\nworst error against mpmath (ulp) on the same inputs:");
    for (name, rows, cands) in suites(&t) {
        for (label, f) in &cands {
            let worst = rows
                .iter()
                .map(|&(x, k, hi, lo)| ulps(f(x, k), hi, lo))
                .fold(0.0, f64::max);
            println!(
                "  {name:10} {label:28} {:>6} points  worst {worst:.3e} ulp",
                rows.len()
            );
        }
        let mut g = c.benchmark_group(name);
        for (label, f) in cands {
            g.bench_function(label, |b| {
                b.iter(|| {
                    let mut s = 0.0;
                    for &(x, k, _, _) in &rows {
                        s += f(black_box(x), black_box(k));
                    }
                    s
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
