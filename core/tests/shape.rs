//! The drawn rod shape against an independent RK4 integration of the arm
//! equations `B psi'' = P1 sin psi` (left) and `B psi'' = -P2 sin psi` (right).

use elastica_core::shape::{Point, rod_shape};
use elastica_core::{Scale, equilibrium};

/// Integrates (psi, psi', x, y) along the arc length with RK4.
fn rk4(psi: f64, dpsi: f64, load: f64, len: f64, n: usize) -> [f64; 4] {
    let f = |s: [f64; 4]| [s[1], load * s[0].sin(), s[0].sin(), s[0].cos()];
    let mut s = [psi, dpsi, 0.0, 0.0];
    let h = len / n as f64;
    for _ in 0..n {
        let k1 = f(s);
        let k2 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
        let k3 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
        let k4 = f(std::array::from_fn(|i| s[i] + h * k3[i]));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    s
}

#[test]
fn shape_matches_ode_integration() {
    for (alpha, p2) in [
        (30.0, 8.0),
        (60.0, 4.0),
        (0.0, 6.0),
        (90.0, 2.0),
        (10.0, 20.0),
    ] {
        let s = Scale::new(f64::to_radians(alpha), 5.0, 0.1, 0.5, 0.08).unwrap();
        let e = equilibrium(&s, p2).unwrap();
        let mut pts = [Point::default(); 200];
        let n = rod_shape(&s, &e, &mut pts).unwrap();
        assert_eq!(n, 200);
        // Left arm from its tip: psi0, zero moment, to the sleeve.
        let l = rk4(e.psi0_rad, 0.0, 5.0 / 0.1, e.a_eq_m, 20_000);
        assert!(
            (l[0] - s.alpha_rad()).abs() < 1e-9,
            "alpha {alpha}: left arm ends at {}",
            l[0]
        );
        assert!(
            (pts[0].x_m + l[2]).abs() < 1e-9 && (pts[0].y_m + l[3]).abs() < 1e-9,
            "alpha {alpha}: left tip {:?} vs {:?}",
            pts[0],
            l
        );
        // Right arm from the sleeve exit: psi = alpha, psi' = M2/B, to the tip.
        let r = rk4(
            s.alpha_rad(),
            e.m2_nm / 0.1,
            -p2 / 0.1,
            0.5 - e.a_eq_m,
            20_000,
        );
        assert!(
            (r[0] - e.psie_rad).abs() < 1e-8 && r[1].abs() < 1e-6,
            "alpha {alpha}: right tip {:?}",
            r
        );
        let exit = (0.08 * s.alpha_rad().sin(), 0.08 * s.alpha_rad().cos());
        let tip = pts[199];
        assert!(
            (tip.x_m - exit.0 - r[2]).abs() < 1e-9 && (tip.y_m - exit.1 - r[3]).abs() < 1e-9,
            "alpha {alpha}: {tip:?} vs {r:?}"
        );
        // Consecutive points are never farther apart than the arc between them.
        let step: f64 = 0.5 / 40.0;
        for w in pts.windows(2) {
            let d = ((w[1].x_m - w[0].x_m).powi(2) + (w[1].y_m - w[0].y_m).powi(2)).sqrt();
            assert!(d < step.max(0.08 + 1e-12), "gap {d}");
        }
    }
}

#[test]
fn too_small_buffer_is_an_error() {
    let s = Scale::new(0.5, 5.0, 0.1, 0.5, 0.08).unwrap();
    let e = equilibrium(&s, 8.0).unwrap();
    assert!(rod_shape(&s, &e, &mut [Point::default(); 3]).is_err());
}
