//! `elastica config get|set|pull|push`: the instrument's configuration,
//! one key or a whole TOML file (written with the `toml` serializer).

use crate::cli::{ConfigCommand, ConfigFileArgs, ConfigGetArgs, ConfigSetArgs, PortArgs};
use crate::error::CliError;
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use elastica_proto::unit::Unit;
use elastica_proto::{Message, config_key};
use std::path::Path;

/// Calibration fields in push/pull files, with their units.
const CAL_FIELDS: [(&str, &str); 3] = [
    (
        "psi0_offset_rad",
        "zero offset of the left-tip encoder (rad)",
    ),
    (
        "psie_offset_rad",
        "zero offset of the right-tip encoder (rad)",
    ),
    (
        "quad_counts_per_m",
        "scale of the sliding-length encoder (counts/m)",
    ),
];

/// The key of a name, or the list of names.
fn key_of(name: &str) -> Result<config_key::ConfigKey, CliError> {
    config_key::by_name(name).ok_or_else(|| {
        let names: Vec<&str> = config_key::KEYS.iter().map(|k| k.name).collect();
        CliError::invalid(format!("unknown key {name}; one of: {}", names.join(", ")))
    })
}

/// A value for `key` as a person writes it: a number in the key's unit,
/// or for `display_unit` also the unit's symbol (`g`, `kg`, `mg`, `N`,
/// `mN`). Checked against the key's domain before anything is sent (the
/// device checks the whole configuration besides).
pub fn parse_value(k: &config_key::ConfigKey, text: &str) -> Result<f64, CliError> {
    let v = match (k.id, Unit::from_symbol(text)) {
        (config_key::DISPLAY_UNIT, Some(u)) => u.code() as f64,
        _ => text.trim().parse::<f64>().map_err(|_| {
            CliError::invalid(format!(
                "{} = {text:?} is not a number ({})",
                k.name, k.about
            ))
        })?,
    };
    if !k.accepts(v) {
        let domain = if k.values.is_empty() {
            format!("{} to {}", k.min, k.max)
        } else {
            let vs: Vec<String> = k.values.iter().map(|v| v.to_string()).collect();
            format!("one of {}", vs.join(", "))
        };
        return Err(CliError::invalid(format!(
            "{} = {text} is out of its domain ({domain}: {})",
            k.name, k.about
        )));
    }
    Ok(v)
}

/// A value as a person reads it: `display_unit` as its symbol.
fn shown_value(k: &config_key::ConfigKey, v: f64) -> toml::Value {
    match (k.id, Unit::from_key_value(v)) {
        (config_key::DISPLAY_UNIT, Some(u)) => toml::Value::String(u.symbol().into()),
        (config_key::BAUD, _) => toml::Value::Integer(v as i64),
        _ => toml::Value::Float(v),
    }
}

fn open(p: &PortArgs) -> Result<Link, CliError> {
    Link::open_at(&p.port, p.baud)
}

fn read_cal(link: &mut Link) -> Result<elastica_proto::Calibration, CliError> {
    match link.request(Message::ReadCalibration, TIMEOUT)? {
        Message::CalibrationReply(c) => Ok(c),
        m => Err(reply_error("read calibration", m)),
    }
}

/// `config get`.
fn get(a: &ConfigGetArgs) -> Result<Report, CliError> {
    let k = key_of(&a.key)?;
    let mut link = open(&a.port)?;
    match link.request(Message::GetConfig { key: k.id }, TIMEOUT)? {
        Message::ConfigValue { value, .. } => Ok(value_report(&k, value)),
        m => Err(reply_error("config get", m)),
    }
}

fn value_report(k: &config_key::ConfigKey, value: f64) -> Report {
    let mut r = Report::default();
    r.text("key", k.name).num("value", value, "");
    if k.id == config_key::DISPLAY_UNIT {
        if let Some(u) = Unit::from_key_value(value) {
            r.text("unit", u.symbol());
        }
    }
    r
}

/// `config set`.
fn set(a: &ConfigSetArgs) -> Result<Report, CliError> {
    let k = key_of(&a.key)?;
    let value = parse_value(&k, &a.value)?;
    let mut link = open(&a.port)?;
    // Whether a zero or tare is in force that this key would clear.
    let had_zero_tare = k.clears_zero_tare && zero_or_tare_in_force(&mut link);
    let applied = match link.request(Message::SetConfig { key: k.id, value }, TIMEOUT) {
        Ok(Message::ConfigValue { value, .. }) => value,
        Ok(m) => return Err(reply_error("config set", m)),
        Err(e) if e.kind == "timeout" => read_back_after_timeout(&mut link, &k, value, e)?,
        Err(e) => return Err(e),
    };
    if k.id == config_key::BAUD {
        eprintln!(
            "note: the board takes the new baud rate at its next start (power-up or `elastica` Reset); open it then with --baud {applied}"
        );
    }
    if had_zero_tare {
        eprintln!("{}", cleared_note(k.name));
    }
    Ok(value_report(&k, applied))
}

/// What to tell the user when a change cleared the zero and tare.
pub fn cleared_note(what: &str) -> String {
    format!(
        "note: zero and tare cleared ({what} changes the weighing): zero again with the pan empty (elastica zero), then tare"
    )
}

/// Whether the instrument has a zero or a tare in force (false when it
/// cannot tell).
pub fn zero_or_tare_in_force(link: &mut Link) -> bool {
    use elastica_proto::status::{TARED, ZEROED};
    matches!(
        link.request(Message::Status, TIMEOUT),
        Ok(Message::StatusReply { flags, .. }) if flags & (ZEROED | TARED) != 0
    )
}

/// A SetConfig that got no answer may still have been applied by a device
/// that resumed: once it answers again (within 10 s), the key is read back
/// and the user told whether `value` is in force. In force: the value; not,
/// or no answer: the error, saying which.
fn read_back_after_timeout(
    link: &mut Link,
    k: &config_key::ConfigKey,
    value: f64,
    e: CliError,
) -> Result<f64, CliError> {
    let t0 = std::time::Instant::now();
    while t0.elapsed() < std::time::Duration::from_secs(10) {
        if let Ok(Message::ConfigValue { value: now, .. }) =
            link.request(Message::GetConfig { key: k.id }, TIMEOUT)
        {
            if now == value {
                eprintln!(
                    "note: the device answered late; read back, {} = {now} is in force",
                    k.name
                );
                return Ok(now);
            }
            return Err(CliError {
                message: format!(
                    "{}; read back once the device answered again: {} = {now}, the value {value} is not in force",
                    e.message, k.name
                ),
                ..e
            });
        }
    }
    Err(CliError {
        message: format!(
            "{}; the device did not answer a read-back either, so whether {} = {value} is in force is unknown (elastica config get {} once it answers)",
            e.message, k.name, k.name
        ),
        ..e
    })
}

/// `config pull FILE`: every key and calibration field into a TOML file.
fn pull(a: &ConfigFileArgs) -> Result<Report, CliError> {
    let mut link = open(&a.port)?;
    let mut header = String::from(
        "# elastica instrument configuration (elastica config pull); `elastica config push` sets it again.\n",
    );
    let mut table = toml::Table::new();
    for k in config_key::KEYS {
        match link.request(Message::GetConfig { key: k.id }, TIMEOUT)? {
            Message::ConfigValue { value, .. } => {
                header.push_str(&format!("# {}: {}\n", k.name, k.about));
                table.insert(k.name.into(), shown_value(&k, value));
            }
            m => return Err(reply_error("config get", m)),
        }
    }
    let c = read_cal(&mut link)?;
    let vals = [
        c.psi0_offset_rad as f64,
        c.psie_offset_rad as f64,
        c.quad_counts_per_m as f64,
    ];
    for ((name, doc), v) in CAL_FIELDS.iter().zip(vals) {
        header.push_str(&format!("# {name}: {doc}\n"));
        table.insert((*name).into(), toml::Value::Float(v));
    }
    let body = toml::to_string(&table)
        .map_err(|e| CliError::invalid(format!("cannot write TOML: {e}")))?;
    std::fs::write(&a.file, format!("{header}\n{body}"))
        .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", a.file.display())))?;
    let mut r = Report::default();
    r.text("out", &a.file.display().to_string())
        .int("values", (config_key::KEYS.len() + CAL_FIELDS.len()) as i64);
    Ok(r)
}

/// Every (name, value) of a push file, checked before anything is sent:
/// a file with one bad value changes nothing.
fn read_push_file(path: &Path) -> Result<Vec<(String, f64)>, CliError> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::invalid(format!("cannot read {shown}: {e}")))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| CliError::invalid(format!("{shown}: {}", e.message())))?;
    let mut values = Vec::new();
    for (name, value) in &table {
        let v = match (config_key::by_name(name), value) {
            (Some(k), toml::Value::String(s)) => parse_value(&k, s)
                .map_err(|e| CliError::invalid(format!("{shown}: {}", e.message)))?,
            (k, _) => {
                let v = value
                    .as_float()
                    .or_else(|| value.as_integer().map(|i| i as f64))
                    .ok_or_else(|| {
                        CliError::invalid(format!("{shown}: {name} must be a number"))
                    })?;
                let ok = match k {
                    Some(k) => k.accepts(v),
                    None if CAL_FIELDS.iter().any(|(c, _)| c == name) => v.is_finite(),
                    None => {
                        return Err(CliError::invalid(format!("{shown}: unknown key {name}")));
                    }
                };
                if !ok {
                    return Err(CliError::invalid(format!(
                        "{shown}: {name} = {v} is out of its domain"
                    )));
                }
                v
            }
        };
        values.push((name.clone(), v));
    }
    Ok(values)
}

/// `config push FILE`: set every key the file names.
fn push(a: &ConfigFileArgs) -> Result<Report, CliError> {
    let values = read_push_file(&a.file)?;
    let mut link = open(&a.port)?;
    let mut cal = None;
    let mut n = 0;
    for (name, v) in values {
        if let Some(k) = config_key::by_name(&name) {
            match link.request(
                Message::SetConfig {
                    key: k.id,
                    value: v,
                },
                TIMEOUT,
            )? {
                Message::ConfigValue { .. } => n += 1,
                m => return Err(reply_error(&format!("config set {name}"), m)),
            }
        } else {
            let mut c = match cal.take() {
                Some(c) => c,
                None => read_cal(&mut link)?,
            };
            match name.as_str() {
                "psi0_offset_rad" => c.psi0_offset_rad = v as f32,
                "psie_offset_rad" => c.psie_offset_rad = v as f32,
                _ => c.quad_counts_per_m = v as f32,
            }
            cal = Some(c);
            n += 1;
        }
    }
    if let Some(c) = cal {
        // The calibration carries the scale's parameters too: keep the
        // values just set.
        let now = read_cal(&mut link)?;
        let c = elastica_proto::Calibration {
            alpha_rad: now.alpha_rad,
            p1_n: now.p1_n,
            b_nm2: now.b_nm2,
            lbar_m: now.lbar_m,
            ..c
        };
        match link.request(Message::WriteCalibration(c), TIMEOUT)? {
            Message::Ack { .. } => {}
            m => return Err(reply_error("write calibration", m)),
        }
    }
    let mut r = Report::default();
    r.text("file", &a.file.display().to_string())
        .int("values_set", n);
    Ok(r)
}

/// `elastica config ...`.
pub fn run(c: &ConfigCommand) -> Result<Report, CliError> {
    match c {
        ConfigCommand::Get(a) => get(a),
        ConfigCommand::Set(a) => set(a),
        ConfigCommand::Pull(a) => pull(a),
        ConfigCommand::Push(a) => push(a),
    }
}

/// Whether a config command asked for JSON.
pub fn wants_json(c: &ConfigCommand) -> bool {
    match c {
        ConfigCommand::Get(a) => a.port.json,
        ConfigCommand::Set(a) => a.port.json,
        ConfigCommand::Pull(a) | ConfigCommand::Push(a) => a.port.json,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_checked_against_their_key() {
        let unit = config_key::by_name("display_unit").unwrap();
        assert_eq!(parse_value(&unit, "kg").unwrap(), 1.0);
        assert_eq!(parse_value(&unit, "4").unwrap(), 4.0);
        assert!(parse_value(&unit, "lb").is_err());
        assert!(parse_value(&unit, "5").is_err());
        let baud = config_key::by_name("baud").unwrap();
        assert_eq!(parse_value(&baud, "9600").unwrap(), 9600.0);
        let e = parse_value(&baud, "9601").unwrap_err();
        assert!(e.message.contains("one of"), "{}", e.message);
        let g = config_key::by_name("gravity_mps2").unwrap();
        assert_eq!(parse_value(&g, "9.7803").unwrap(), 9.7803);
        assert!(parse_value(&g, "0").is_err());
        assert!(parse_value(&g, "NaN").is_err());
    }
}
