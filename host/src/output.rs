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
    /// JSON null ("none" in text).
    Null,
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
    /// Adds an integer.
    pub fn int(&mut self, key: &str, v: i64) -> &mut Self {
        self.rows.push((key.into(), Value::Int(v), String::new()));
        self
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
                Value::Str(s) => s.clone(),
                Value::Int(i) => i.to_string(),
                Value::Null => "none".to_string(),
            };
            out.push_str(&format!("{k:<w$}  {shown} {unit}\n"));
        }
        out
    }
}

/// A number as a person reads it: ten significant digits, `inf` and
/// `NaN` as such (JSON writes them as null).
pub fn shown_number(x: f64) -> String {
    format!("{}", Sig(x))
}

/// Ten significant digits for people.
struct Sig(f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
            let digits = if v == 0.0 {
                0
            } else {
                (9 - v.abs().log10().floor() as i32).max(0) as usize
            };
            write!(f, "{v:.digits$}")
        } else {
            write!(f, "{v:.9e}")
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
        Value::Num(x) => json_number(*x),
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
}
