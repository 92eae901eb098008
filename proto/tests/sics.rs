//! MT-SICS's splitter, parser and formatter on random input: every CR LF
//! closes exactly one line, a printable line comes back as it was sent,
//! nothing panics, and every reply is one well-formed line.

use elastica_proto::sics::{Line, LineSplitter, MAX_LINE, MAX_REPLY, Shown, parse};
use elastica_proto::unit::Unit;
use proptest::prelude::*;

/// A line's bytes: anything but CR and LF.
fn body() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(
        prop_oneof![4 => 0x20u8..0x7F, 1 => any::<u8>().prop_filter("no CR or LF", |b| *b != b'\r' && *b != b'\n')],
        0..100,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn every_cr_lf_closes_one_line(lines in prop::collection::vec(body(), 1..20)) {
        let mut s = LineSplitter::new();
        let mut events = Vec::new();
        for l in &lines {
            for &b in l.iter().chain(b"\r\n") {
                if let Some(e) = s.push(b) {
                    events.push(match e {
                        Line::Text(t) => Some(t.to_string()),
                        Line::Garbled => None,
                    });
                }
            }
        }
        prop_assert_eq!(events.len(), lines.len());
        for (l, e) in lines.iter().zip(&events) {
            // What counts is the part after the line's last 0x00.
            let tail = l.rsplit(|&b| b == 0).next().unwrap_or(&[]);
            let printable = tail.iter().all(|c| (0x20..0x7F).contains(c)) && tail.len() <= MAX_LINE;
            match e {
                Some(t) => {
                    prop_assert!(printable);
                    prop_assert_eq!(t.as_bytes(), tail);
                    let _ = parse(t);
                }
                None => prop_assert!(!printable),
            }
        }
    }

    #[test]
    fn every_weight_reply_is_one_line(e in 1e-9f64..1e6, v in any::<f64>(), g in 1.0f64..30.0, code in 0u8..5) {
        let unit = Unit::from_code(code).unwrap();
        if let Some(sh) = Shown::new(e, unit, g) {
            if let Some(r) = sh.weight("S", 'S', v) {
                let b = r.as_bytes();
                prop_assert!(b.len() <= MAX_REPLY && b.ends_with(b"\r\n"));
                prop_assert_eq!(b.iter().filter(|&&c| c == b'\n').count(), 1);
                // The value reads back as the shown value.
                let text = r.as_str();
                let field = &text[4..text.len() - 3 - unit.symbol().len()];
                prop_assert!(field.len() >= 10);
                let back: f64 = field.trim().parse().unwrap();
                let shown = sh.shown_value(v).unwrap();
                prop_assert!((back - shown).abs() <= 1e-9 * shown.abs().max(1.0));
                // Within half a display interval of the value, up to the
                // double-precision rounding of the value itself (a value of
                // 1e18 is known to 128 only: the quotient by the interval
                // that decides the rounding carries that error).
                let d = sh.interval.value();
                let x = unit.from_newtons(v, g);
                prop_assert!((shown - x).abs() <= 0.5 * d * (1.0 + 1e-9) + 8.0 * f64::EPSILON * x.abs());
            }
        }
    }
}

/// The case proptest found (1.7e18 kg at 5,000 kg intervals): shown within
/// half an interval, up to the value's own double-precision rounding.
#[test]
fn a_huge_weight_is_shown_to_its_precision() {
    let (e, v, g) = (7379.681326679954, 1.7434855599783224e18, 1.0);
    let sh = Shown::new(e, Unit::Kilogram, g).unwrap();
    let shown = sh.shown_value(v).unwrap();
    let x = Unit::Kilogram.from_newtons(v, g);
    assert_eq!(sh.interval.value(), 5000.0);
    assert!((shown - x).abs() <= 2500.0 + 8.0 * f64::EPSILON * x.abs());
}
