//! ns per call of the forward model, every inversion and the fused
//! estimate, beside a straightforward mode-2 baseline measured in the same
//! run: bisection to 1e-12 over the naive `ellipk - ellipf` of the `ellip`
//! crate (the Rust twin of tools/bench/mode2_scipy.py).
//! Run: `cargo bench -p elastica-core --bench model`.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// criterion_group! makes a public function without documentation.
#![allow(missing_docs)]

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use elastica_core::invert::{self, Observation, Readings};
use elastica_core::range::p2_min;
use elastica_core::{Equilibrium, Scale, equilibrium};

/// A spread of weights over the range of three scales.
fn cases() -> Vec<(Scale, Equilibrium)> {
    let mut v = Vec::new();
    for alpha in [10.0f64, 30.0, 60.0, 89.0] {
        let s = Scale::new(alpha.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
        let pmin = p2_min(&s).unwrap().unwrap();
        for f in [1.05, 1.3, 2.0, 4.0] {
            v.push((s, equilibrium(&s, pmin * f).unwrap()));
        }
    }
    v
}

/// Section 7.1 steps i-iii, done the plain way: bisection on psi0 and on
/// P2 over `ellipk(m) - ellipf(phi, m)`.
fn naive_mode2(alpha: f64, p1: f64, b: f64, lbar: f64, a: f64) -> f64 {
    let arm = |t: f64, s: f64| {
        let k = (t / 2.0).cos();
        let m = ((s / 2.0).cos() / k).min(1.0).asin();
        ellip::ellipk(k * k).unwrap_or(f64::NAN) - ellip::ellipf(m, k * k).unwrap_or(f64::NAN)
    };
    let bisect = |f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64| {
        let flo = f(lo) > 0.0;
        while hi - lo > 1e-12 * hi.abs().max(1e-300) {
            let mid = 0.5 * (lo + hi);
            if (f(mid) > 0.0) == flo {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    };
    let target = a * (p1 / b).sqrt();
    let psi0 = bisect(&|p| arm(p, alpha) - target, 1e-12, alpha);
    let t1 = p1 * psi0.cos();
    let g = |p2: f64| {
        let psie = (-t1 / p2).acos();
        (lbar - a) * (p2 / b).sqrt()
            - arm(std::f64::consts::PI - psie, std::f64::consts::PI - alpha)
    };
    bisect(&g, t1 * (1.0 + 1e-12), 1e4 * p1)
}

fn bench(c: &mut Criterion) {
    let cs = cases();
    let n = cs.len();
    let mut g = c.benchmark_group(format!("model ({n} cases per iteration)"));
    g.bench_function("forward equilibrium", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| equilibrium(s, black_box(e.p2_n)).unwrap().a_eq_m)
                .sum::<f64>()
        })
    });
    g.bench_function("mode 1 angles", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| {
                    invert::angles(s.p1_n(), black_box(e.psi0_rad), e.psie_rad)
                        .unwrap()
                        .value
                })
                .sum::<f64>()
        })
    });
    g.bench_function("mode 2 length_p2", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| invert::length_p2(s, black_box(e.a_eq_m)).unwrap())
                .sum::<f64>()
        })
    });
    let tables: Vec<_> = cs
        .iter()
        .map(|(s, _)| invert::LengthInverter::new(s))
        .collect();
    g.bench_function("mode 2 LengthInverter::p2 (tables built once)", |b| {
        b.iter(|| {
            cs.iter()
                .zip(&tables)
                .map(|((_, e), t)| t.p2(black_box(e.a_eq_m)).unwrap())
                .sum::<f64>()
        })
    });
    g.bench_function("LengthInverter::new (once per scale)", |b| {
        b.iter(|| invert::LengthInverter::new(black_box(&cs[0].0)))
    });
    g.bench_function("mode 2 length (with S, condition)", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| invert::length(s, black_box(e.a_eq_m)).unwrap().value)
                .sum::<f64>()
        })
    });
    g.bench_function("mode 2 naive bisection baseline", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| {
                    naive_mode2(
                        s.alpha_rad(),
                        s.p1_n(),
                        s.b_nm2(),
                        s.lbar_m(),
                        black_box(e.a_eq_m),
                    )
                })
                .sum::<f64>()
        })
    });
    g.bench_function("mode 3 right arm", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| {
                    invert::right_arm(s, black_box(e.a_eq_m), e.psie_rad)
                        .unwrap()
                        .value
                })
                .sum::<f64>()
        })
    });
    g.bench_function("mode 4 stiffness", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| {
                    invert::stiffness(s, black_box(e.a_eq_m), e.psi0_rad)
                        .unwrap()
                        .value
                })
                .sum::<f64>()
        })
    });
    g.bench_function("fused (3 readings)", |b| {
        b.iter(|| {
            cs.iter()
                .map(|(s, e)| {
                    let o = |v: f64, sd: f64| {
                        Some(Observation {
                            value: v,
                            sigma: sd,
                        })
                    };
                    let r = Readings {
                        psi0_rad: o(black_box(e.psi0_rad), 1e-3),
                        psie_rad: o(e.psie_rad, 1e-3),
                        a_eq_m: o(e.a_eq_m, 1e-4),
                    };
                    invert::fused(s, &r).unwrap().p2_n
                })
                .sum::<f64>()
        })
    });
    // The friction-aware fit: exact, and from per-scale tables (one
    // inverter per scale of the cases, built outside the timing).
    let held = |s: &Scale, e: &Equilibrium| {
        let x = elastica_core::axial_state(s, e.p2_n, e.a_eq_m * 0.98).unwrap();
        let o = |v: f64, sd: f64| {
            Some(Observation {
                value: v,
                sigma: sd,
            })
        };
        Readings {
            psi0_rad: o(x.psi0_rad + 3e-4, 1e-3),
            psie_rad: o(x.psie_rad - 2e-4, 1e-3),
            a_eq_m: o(e.a_eq_m * 0.98 + 5e-5, 1e-4),
        }
    };
    let fast: Vec<_> = cs
        .iter()
        .map(|(s, e)| (invert::FrictionInverter::new(s), held(s, e)))
        .collect();
    g.bench_function("fused_with_friction (exact, 3 readings)", |b| {
        b.iter(|| {
            fast.iter()
                .map(|(f, r)| {
                    invert::fused_with_friction(f.scale(), black_box(r))
                        .unwrap()
                        .p2_n
                })
                .sum::<f64>()
        })
    });
    g.bench_function("FrictionInverter::fit (tables, 3 readings)", |b| {
        b.iter(|| {
            fast.iter()
                .map(|(f, r)| f.fit(black_box(r)).unwrap().p2_n)
                .sum::<f64>()
        })
    });
    g.bench_function("FrictionInverter::new (once per scale)", |b| {
        b.iter(|| invert::FrictionInverter::new(black_box(&cs[0].0)))
    });
    g.finish();
    // Accuracy of the baseline, for the record.
    let worst = cs
        .iter()
        .map(|(s, e)| {
            let p = naive_mode2(s.alpha_rad(), s.p1_n(), s.b_nm2(), s.lbar_m(), e.a_eq_m);
            ((p - e.p2_n) / e.p2_n).abs()
        })
        .fold(0.0, f64::max);
    println!("naive baseline worst relative error on these cases: {worst:.2e}");
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
