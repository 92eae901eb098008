//! The smallest stabilising spring over a range of weights:
//! on random rods and ranges it is at least the sliding stiffness dF/da
//! at any weight of the range, and it is dF/da somewhere in the range.

use elastica_core::Scale;
use elastica_core::design::{sliding_stiffness, spring_min_over_range};
use elastica_core::range::p2_min;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn the_spring_over_the_range_bounds_every_weight_of_it(
        alpha_deg in 0.0f64..90.0,
        log_flex in -3.0f64..1.0,
        top in 1.2f64..8.0,
        probes in prop::collection::vec(0.0f64..1.0, 8),
    ) {
        let (p1, lbar) = (5.0, 0.5);
        let b = libm::pow(10.0, log_flex) * p1 * lbar * lbar;
        let s = Scale::new(alpha_deg.to_radians(), p1, b, lbar, 0.1).unwrap();
        let lo = p2_min(&s).unwrap().map_or(1e-3 * p1, |p| p * (1.0 + 1e-9));
        let hi = top * lo.max(0.1 * p1);
        let r = spring_min_over_range(&s, lo, hi).unwrap();
        prop_assert!(r.at_p2_n >= lo && r.at_p2_n <= hi, "{r:?}");
        let k_at = sliding_stiffness(&s, r.at_p2_n).unwrap();
        prop_assert!((k_at - r.spring_min_n_per_m).abs() <= 1e-12 * k_at.abs(), "{r:?}");
        for u in probes {
            let p = lo * libm::pow(hi / lo, u);
            let k = sliding_stiffness(&s, p).unwrap();
            prop_assert!(
                k <= r.spring_min_n_per_m * (1.0 + 1e-9),
                "dF/da {k} at {p} N above the range's {r:?}"
            );
        }
    }
}
