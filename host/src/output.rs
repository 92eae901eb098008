//! Output: flat JSON objects with every number at full f64 precision
//! (17 significant digits), and aligned text tables for people.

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
    rows: Vec<(&'static str, Value, &'static str)>,
}

impl Report {
    /// Adds a number with its display unit.
    pub fn num(&mut self, key: &'static str, v: f64, unit: &'static str) -> &mut Self {
        self.rows.push((key, Value::Num(v), unit));
        self
    }
    /// Adds an optional number (null when absent).
    pub fn opt(&mut self, key: &'static str, v: Option<f64>, unit: &'static str) -> &mut Self {
        self.rows
            .push((key, v.map_or(Value::Null, Value::Num), unit));
        self
    }
    /// Adds a string.
    pub fn text(&mut self, key: &'static str, v: &str) -> &mut Self {
        self.rows.push((key, Value::Str(v.to_string()), ""));
        self
    }
    /// Adds an integer.
    pub fn int(&mut self, key: &'static str, v: i64) -> &mut Self {
        self.rows.push((key, Value::Int(v), ""));
        self
    }

    /// The report as one JSON object.
    pub fn to_json(&self) -> String {
        let body: Vec<String> = self
            .rows
            .iter()
            .map(|(k, v, _)| format!("\"{k}\": {}", json_value(v)))
            .collect();
        format!("{{{}}}", body.join(", "))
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

/// One JSON value; numbers with 17 significant digits.
pub fn json_value(v: &Value) -> String {
    match v {
        Value::Num(x) if x.is_finite() => json_number(*x),
        Value::Num(_) | Value::Null => "null".to_string(),
        Value::Int(i) => i.to_string(),
        Value::Str(s) => json_string(s),
    }
}

/// A finite f64 with 17 significant digits (round-trips exactly).
pub fn json_number(x: f64) -> String {
    format!("{x:.16e}")
}

/// A JSON string literal.
pub fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `{"error": {"kind": ..., "message": ...}}`.
pub fn json_error(kind: &str, message: &str) -> String {
    format!(
        "{{\"error\": {{\"kind\": {}, \"message\": {}}}}}",
        json_string(kind),
        json_string(message)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_with_17_digits() {
        for x in [0.1, 1.0 / 3.0, 131.810_314_895_779_2, 1e-300, -2.5e17] {
            let s = json_number(x);
            assert_eq!(s.parse::<f64>().unwrap(), x);
            let mantissa = s.split('e').next().unwrap().replace(['-', '.'], "");
            assert_eq!(mantissa.len(), 17, "{s}");
        }
    }

    #[test]
    fn report_json_is_flat_and_escaped() {
        let mut r = Report::default();
        r.num("a_m", 1.5, "m")
            .opt("b_n", None, "N")
            .text("mode", "a\"b");
        assert_eq!(
            r.to_json(),
            "{\"a_m\": 1.5000000000000000e0, \"b_n\": null, \"mode\": \"a\\\"b\"}"
        );
    }
}
