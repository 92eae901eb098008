//! Output: flat JSON objects through serde_json (every number written
//! so that it reads back exactly; a non-finite one as null, so the JSON is
//! always valid), and aligned text tables for people.

use serde_json::{Map, Value as Json};

/// A value in a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number; non-finite numbers are written as null.
    Num(f64),
    /// A string.
    Str(String),
    /// An integer.
    Int(i64),
    /// JSON null ("none" in text, without a unit).
    Null,
    /// A number written in full in JSON and as given in text (a weight
    /// rounded to the display interval).
    Shown(f64, String),
    /// Flags: an integer in JSON, hexadecimal in text (`0x1800`), as the
    /// docs write them.
    Hex(u16),
}

/// An ordered list of (key, value, unit for the text table).
#[derive(Debug, Default)]
pub struct Report {
    rows: Vec<(String, Value, String)>,
}

impl Report {
    /// Adds a number with its display unit.
    pub fn num(&mut self, key: &str, v: f64, unit: &str) -> &mut Self {
        self.rows.push((key.into(), Value::Num(v), unit.into()));
        self
    }
    /// Adds an optional number (null when absent).
    pub fn opt(&mut self, key: &str, v: Option<f64>, unit: &str) -> &mut Self {
        self.rows
            .push((key.into(), v.map_or(Value::Null, Value::Num), unit.into()));
        self
    }
    /// Adds a string.
    pub fn text(&mut self, key: &str, v: &str) -> &mut Self {
        self.rows
            .push((key.into(), Value::Str(v.to_string()), String::new()));
        self
    }
    /// Adds a weight in a unit: `n` newtons in full in JSON, rounded to
    /// the display interval in text; `None` is null (no weight).
    pub fn weight(&mut self, key: &str, shown: &crate::units::Shown, n: Option<f64>) -> &mut Self {
        let v = n.map_or(Value::Null, |n| Value::Shown(shown.value(n), shown.text(n)));
        self.rows.push((key.into(), v, shown.symbol().into()));
        self
    }
    /// Adds a standard deviation of a weight in a unit: in full in JSON,
    /// two significant digits in text.
    pub fn sigma(&mut self, key: &str, shown: &crate::units::Shown, n: Option<f64>) -> &mut Self {
        let v = n.map_or(Value::Null, |n| {
            Value::Shown(shown.value(n), shown.sigma_text(n))
        });
        self.rows.push((key.into(), v, shown.symbol().into()));
        self
    }
    /// Adds a number written in full in JSON and as `text` for people
    /// (a statistic with the decimals that carry meaning).
    pub fn stat(&mut self, key: &str, v: f64, text: String, unit: &str) -> &mut Self {
        self.rows
            .push((key.into(), Value::Shown(v, text), unit.into()));
        self
    }
    /// Adds flags (hexadecimal in text).
    pub fn hex(&mut self, key: &str, v: u16) -> &mut Self {
        self.rows.push((key.into(), Value::Hex(v), String::new()));
        self
    }
    /// Adds an integer.
    pub fn int(&mut self, key: &str, v: i64) -> &mut Self {
        self.rows.push((key.into(), Value::Int(v), String::new()));
        self
    }

    /// The rows in order: key and value.
    pub fn rows(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.rows.iter().map(|(k, v, _)| (k.as_str(), v))
    }

    /// The report as one JSON object, keys in order.
    pub fn to_json(&self) -> String {
        let mut m = Map::new();
        for (k, v, _) in &self.rows {
            m.insert(k.clone(), json_value(v));
        }
        Json::Object(m).to_string()
    }

    /// The report as an aligned table.
    pub fn to_text(&self) -> String {
        let w = self.rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
        let mut out = String::new();
        for (k, v, unit) in &self.rows {
            let shown = match v {
                Value::Num(x) => format!("{}", Sig(*x)),
                Value::Str(s) | Value::Shown(_, s) => s.clone(),
                Value::Int(i) => i.to_string(),
                Value::Hex(h) => format!("{h:#06x}"),
                Value::Null => "none".to_string(),
            };
            let unit = if matches!(v, Value::Null) { "" } else { unit };
            out.push_str(format!("{k:<w$}  {shown} {unit}").trim_end());
            out.push('\n');
        }
        out
    }
}

/// A number as a person reads it: ten significant digits, `inf` and
/// `NaN` as such (JSON writes them as null).
pub fn shown_number(x: f64) -> String {
    format!("{}", Sig(x))
}

/// Ten significant digits for people, without trailing zeros (`0.068`,
/// not `0.06800000000`) and without a negative zero.
struct Sig(f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = if self.0 == 0.0 { 0.0 } else { self.0 };
        if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
            let digits = if v == 0.0 {
                0
            } else {
                (9 - v.abs().log10().floor() as i32).max(0) as usize
            };
            let s = format!("{v:.digits$}");
            let s = if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.')
            } else {
                &s
            };
            f.write_str(if s == "-0" { "0" } else { s })
        } else if v.is_finite() {
            let s = format!("{v:.9e}");
            // 1.500000000e-7 as 1.5e-7.
            match s.split_once('e') {
                Some((m, e)) if m.contains('.') => {
                    write!(f, "{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
                }
                _ => f.write_str(&s),
            }
        } else {
            write!(f, "{v}")
        }
    }
}

/// A number as JSON: null when not finite.
pub fn json_number(x: f64) -> Json {
    serde_json::Number::from_f64(x).map_or(Json::Null, Json::Number)
}

/// One JSON value.
pub fn json_value(v: &Value) -> Json {
    match v {
        Value::Num(x) | Value::Shown(x, _) => json_number(*x),
        Value::Hex(h) => Json::from(*h),
        Value::Null => Json::Null,
        Value::Int(i) => Json::from(*i),
        Value::Str(s) => Json::from(s.as_str()),
    }
}

/// `{"error": {"kind": ..., "message": ...}}`.
pub fn json_error(kind: &str, message: &str) -> String {
    serde_json::json!({"error": {"kind": kind, "message": message}}).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_non_finite_ones_are_null() {
        for x in [0.1, 1.0 / 3.0, 131.810_314_895_779_2, 1e-300, -2.5e17] {
            let s = json_number(x).to_string();
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(json_number(x), Json::Null);
        }
    }

    #[test]
    fn report_json_is_flat_ordered_and_escaped() {
        let mut r = Report::default();
        r.num("a_m", 1.5, "m")
            .opt("b_n", None, "N")
            .num("c_n", f64::INFINITY, "N")
            .text("mode", "a\"b\n");
        assert_eq!(
            r.to_json(),
            "{\"a_m\":1.5,\"b_n\":null,\"c_n\":null,\"mode\":\"a\\\"b\\n\"}"
        );
        let back: Json = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(back["mode"], "a\"b\n");
    }

    #[test]
    fn text_is_for_people() {
        let g = crate::units::Shown::standard(crate::units::UnitArg::Gram, 0.01);
        let mut r = Report::default();
        r.num("uptime_s", 0.068, "s")
            .opt("friction_n", None, "N")
            .hex("flags", 6144)
            .num("x", -0.0, "m")
            .num("y", 1.5e-7, "m")
            .weight("weight_g", &g, Some(6.0));
        assert_eq!(
            r.to_text(),
            "uptime_s    0.068 s\nfriction_n  none\nflags       0x1800\nx           0 m\ny           1.5e-7 m\nweight_g    612 g\n"
        );
        let back: Json = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(back["flags"], 6144);
        assert!((back["weight_g"].as_f64().unwrap() - 611.829_727_375).abs() < 1e-6);
    }
}
