//! `elastica config get|set|pull|push`: the instrument's configuration,
//! one key or a whole TOML file (written with the `toml` serializer).

use crate::cli::{ConfigCommand, ConfigFileArgs, ConfigGetArgs, ConfigSetArgs, PortArgs};
use crate::error::CliError;
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::Report;
use elastica_firmware::pipeline::Config;
use elastica_proto::unit::Unit;
use elastica_proto::{Message, config_key, error_code};
use std::path::Path;

/// The key of a name; an unknown one is refused with the names nearest
/// to it (`elastica config --help` lists them all).
pub fn key_of(name: &str) -> Result<config_key::ConfigKey, CliError> {
    config_key::by_name(name).ok_or_else(|| {
        let near = nearest_keys(name);
        let hint = if near.is_empty() {
            String::new()
        } else {
            format!(": did you mean {}?", near.join(" or "))
        };
        CliError::invalid(format!(
            "unknown key {name:?}{hint} (every key: elastica config --help)"
        ))
    })
}

/// The keys whose names are closest to `name` (Jaro-Winkler similarity
/// above 0.8, best first, at most three), or that contain it.
fn nearest_keys(name: &str) -> Vec<&'static str> {
    let lower = name.to_ascii_lowercase();
    let mut scored: Vec<(f64, &'static str)> = config_key::KEYS
        .iter()
        .map(|k| {
            let s = strsim::jaro_winkler(&lower, k.name);
            let s = if lower.len() >= 3 && k.name.contains(&lower) {
                s.max(0.9)
            } else {
                s
            };
            (s, k.name)
        })
        .filter(|(s, _)| *s > 0.8)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored.into_iter().take(3).map(|(_, n)| n).collect()
}

/// The warnings a configuration deserves though it is valid (the
/// firmware's `Config::warnings`), in words: those `new` has and `now`
/// has not.
pub fn config_warnings(now: &Config, new: &Config) -> Vec<String> {
    use elastica_firmware::pipeline::config::Warning;
    let had: Vec<Warning> = now.warnings().collect();
    new.warnings()
        .filter(|w| !had.contains(w))
        .map(|w| match w {
            Warning::FrozenCheckSlow {
                tip,
                readings,
                noise_codes,
            } => {
                let after = if readings == u32::MAX {
                    "never".to_string()
                } else {
                    format!("only after {readings} identical readings")
                };
                format!(
                    "warning: {tip}_noise_rad is {noise_codes:.2} code of its encoder: too little to tell a frozen encoder from a still one by its codes (a healthy one repeats a code for long), so a frozen {tip} encoder shows {after}; the encoder's own error flag and diagnostics (read by the board) are then what catch it (METROLOGY.md, frozen encoders)"
                )
            }
        })
        .collect()
}

/// The warning for a local gravity that is not the one the calibration
/// weighed its masses at (`None` when they agree or none is recorded).
pub fn gravity_warning(now: &Config, new: &Config) -> Option<String> {
    let cal = new.calibration_gravity_mps2;
    (new.gravity_mps2 != now.gravity_mps2 && cal > 0.0 && (new.gravity_mps2 - cal).abs() > 1e-9)
        .then(|| {
            format!(
                "warning: the calibration was made with masses weighed at {cal} m/s^2; at {} m/s^2 the same masses weigh {:+.4} % differently, so B and the weights read are off by as much: recalibrate here (elastica calibrate), or set gravity_mps2 back to {cal}",
                new.gravity_mps2,
                100.0 * (new.gravity_mps2 / cal - 1.0)
            )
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
    Link::for_args(p)
}

/// The instrument's configuration, read key by key (a key its firmware
/// does not know keeps this build's default).
pub fn read_config(link: &mut Link) -> Result<Config, CliError> {
    let mut c = Config::default();
    for k in config_key::KEYS {
        match link.request(Message::GetConfig { key: k.id }, TIMEOUT)? {
            Message::ConfigValue { value, .. } => {
                let _ = c.set_key(k.id, value);
            }
            Message::Error { .. } => {}
            m => return Err(reply_error("config get", m)),
        }
    }
    Ok(c)
}

/// `now` with `values` set, checked as the instrument checks it (the
/// firmware's own `Config::validate`, cross-key checks included) before
/// anything is sent.
pub fn with_values(now: &Config, values: &[(u8, f64)]) -> Result<Config, CliError> {
    let mut c = *now;
    for &(id, v) in values {
        let name = config_key::by_id(id).map_or("?", |k| k.name);
        c.set_key(id, v)
            .ok_or_else(|| CliError::invalid(format!("{name} = {v} is out of its domain")))?;
    }
    c.validate().map_err(|e| {
        CliError::invalid(format!(
            "the instrument would refuse this configuration: {e} (with the values it holds now for the other keys); nothing was sent"
        ))
    })?;
    Ok(c)
}

/// Sets `values` on the instrument all at once: staged (ConfigBegin,
/// ConfigStage) and applied by one ConfigCommit, which the device
/// validates whole and stores as one batch, or refuses with nothing
/// applied.
pub fn commit(link: &mut Link, values: &[(u8, f64)]) -> Result<(), CliError> {
    let unsupported = |m: Message| match m {
        Message::Error { code, .. } if code == error_code::UNKNOWN_KIND => CliError::invalid(
            "the instrument's firmware sets one key at a time only (no ConfigBegin): update it, or set the keys one by one with elastica config set",
        ),
        m => reply_error("config begin", m),
    };
    match link.request(Message::ConfigBegin, TIMEOUT)? {
        Message::Ack { .. } => {}
        m => return Err(unsupported(m)),
    }
    for &(key, value) in values {
        match link.request(Message::ConfigStage { key, value }, TIMEOUT)? {
            Message::ConfigValue { .. } => {}
            m => {
                let name = config_key::by_id(key).map_or("?", |k| k.name);
                let e = reply_error(&format!("{name} = {value}"), m);
                return Err(CliError {
                    message: format!("{}; nothing was applied", e.message),
                    ..e
                });
            }
        }
    }
    let count = values.len() as u8;
    match link.request(Message::ConfigCommit { count }, TIMEOUT)? {
        Message::Ack { .. } => Ok(()),
        m => {
            let e = reply_error("the configuration", m);
            Err(CliError {
                message: format!("{}; nothing was applied", e.message),
                ..e
            })
        }
    }
}

/// `config get`.
fn get(a: &ConfigGetArgs) -> Result<Report, CliError> {
    let k = key_of(&a.key)?;
    let mut link = open(&a.port)?;
    get_on(&mut link, &k)
}

/// `config get` on an open link: the key's value.
pub fn get_on(link: &mut Link, k: &config_key::ConfigKey) -> Result<Report, CliError> {
    match link.request(Message::GetConfig { key: k.id }, TIMEOUT)? {
        Message::ConfigValue { value, .. } => Ok(value_report(k, value)),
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
    let (r, notes) = set_on(&mut link, &k, value)?;
    for n in notes {
        eprintln!("{n}");
    }
    Ok(r)
}

/// `config set` on an open link: the value applied, and the warnings and
/// notes a person should read (a gravity far from the calibration's, a
/// cleared zero and tare, a baud rate taken at the next start), in order.
pub fn set_on(
    link: &mut Link,
    k: &config_key::ConfigKey,
    value: f64,
) -> Result<(Report, Vec<String>), CliError> {
    let now = read_config(link)?;
    let new = with_values(&now, &[(k.id, value)])?;
    let mut notes: Vec<String> = gravity_warning(&now, &new).into_iter().collect();
    notes.extend(config_warnings(&now, &new));
    // Whether a zero or tare is in force that this key would clear.
    let had_zero_tare = k.clears_zero_tare && zero_or_tare_in_force(link);
    let applied = match link.request(Message::SetConfig { key: k.id, value }, TIMEOUT) {
        Ok(Message::ConfigValue { value, .. }) => value,
        Ok(m) => return Err(reply_error("config set", m)),
        Err(e) if e.kind == "timeout" => read_back_after_timeout(link, k, value, e)?,
        Err(e) => return Err(e),
    };
    if k.id == config_key::BAUD {
        notes.push(format!(
            "note: the board takes the new baud rate at its next start (power-up or `elastica` Reset); open it then with --baud {applied}"
        ));
    }
    if had_zero_tare {
        notes.push(cleared_note(k.name));
    }
    Ok((value_report(k, applied), notes))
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

/// Every key's value on the device, in the keys' order.
pub fn read_all(link: &mut Link) -> Result<Vec<(config_key::ConfigKey, f64)>, CliError> {
    config_key::KEYS
        .iter()
        .map(
            |k| match link.request(Message::GetConfig { key: k.id }, TIMEOUT)? {
                Message::ConfigValue { value, .. } => Ok((*k, value)),
                m => Err(reply_error("config get", m)),
            },
        )
        .collect()
}

/// `config pull FILE`: every key into a TOML file.
fn pull(a: &ConfigFileArgs) -> Result<Report, CliError> {
    let mut link = open(&a.port)?;
    let mut header = String::from(
        "# elastica instrument configuration (elastica config pull); `elastica config push` sets it again, all at once.\n",
    );
    let mut table = toml::Table::new();
    for (k, value) in read_all(&mut link)? {
        header.push_str(&format!("# {}: {}\n", k.name, k.about));
        table.insert(k.name.into(), shown_value(&k, value));
    }
    let body = toml::to_string(&table)
        .map_err(|e| CliError::invalid(format!("cannot write TOML: {e}")))?;
    std::fs::write(&a.file, format!("{header}\n{body}"))
        .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", a.file.display())))?;
    let mut r = Report::default();
    r.text("out", &a.file.display().to_string())
        .int("values", config_key::KEYS.len() as i64);
    Ok(r)
}

/// Every (key, value) of a push file, each checked against its key's
/// domain before anything is sent.
fn read_push_file(path: &Path) -> Result<Vec<(u8, f64)>, CliError> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::invalid(format!("cannot read {shown}: {e}")))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| CliError::invalid(format!("{shown}: {}", e.message())))?;
    let mut values = Vec::new();
    for (name, value) in &table {
        let k = key_of(name).map_err(|e| CliError::invalid(format!("{shown}: {}", e.message)))?;
        let text = match value {
            toml::Value::String(s) => s.clone(),
            v => match v.as_float().or_else(|| v.as_integer().map(|i| i as f64)) {
                Some(x) => x.to_string(),
                None => {
                    return Err(CliError::invalid(format!(
                        "{shown}: {name} must be a number"
                    )));
                }
            },
        };
        let v = parse_value(&k, &text)
            .map_err(|e| CliError::invalid(format!("{shown}: {}", e.message)))?;
        values.push((k.id, v));
    }
    Ok(values)
}

/// `config push FILE`: every key the file names, all or nothing: checked
/// whole against the instrument's other values first (the firmware's own
/// validation), then staged and committed as one change.
fn push(a: &ConfigFileArgs) -> Result<Report, CliError> {
    let values = read_push_file(&a.file)?;
    let mut link = open(&a.port)?;
    let now = read_config(&mut link)?;
    let new = with_values(&now, &values)
        .map_err(|e| CliError::invalid(format!("{}: {}", a.file.display(), e.message)))?;
    if let Some(w) = gravity_warning(&now, &new) {
        eprintln!("{w}");
    }
    for w in config_warnings(&now, &new) {
        eprintln!("{w}");
    }
    let clears = !now.keeps_zero_tare(&new);
    let had_zero_tare = clears && zero_or_tare_in_force(&mut link);
    commit(&mut link, &values)?;
    if had_zero_tare {
        eprintln!("{}", cleared_note(&a.file.display().to_string()));
    }
    let mut r = Report::default();
    r.text("file", &a.file.display().to_string())
        .int("values_set", values.len() as i64);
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

    #[test]
    fn a_mistyped_key_gets_the_nearest_names() {
        assert_eq!(nearest_keys("psi0_ofset_rad")[0], "psi0_offset_rad");
        assert_eq!(nearest_keys("gravity")[0], "gravity_mps2");
        assert!(nearest_keys("zzzz").is_empty());
        let e = key_of("capacity").unwrap_err().message;
        assert!(
            e.contains("did you mean \"capacity_n\"") || e.contains("did you mean capacity_n"),
            "{e}"
        );
    }

    #[test]
    fn a_tip_encoder_too_quiet_for_the_frozen_check_is_warned_of() {
        let now = Config::default();
        let mut new = now;
        new.psie.noise_rad = 0.1 * elastica_firmware::pipeline::config::code_rad(new.psie.bits);
        let w = config_warnings(&now, &new);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("warning: psie_noise_rad is 0.10 code"),
            "{}",
            w[0]
        );
        assert!(
            config_warnings(&new, &new).is_empty(),
            "said once, when it comes"
        );
    }

    #[test]
    fn a_new_gravity_warns_against_the_calibrations() {
        let now = Config {
            gravity_mps2: 9.80665,
            calibration_gravity_mps2: 9.80665,
            ..Config::default()
        };
        let new = Config {
            gravity_mps2: 9.7803,
            ..now
        };
        assert!(gravity_warning(&now, &new).unwrap().contains("-0.2687 %"));
        assert_eq!(gravity_warning(&now, &now), None);
        let forces = Config {
            calibration_gravity_mps2: 0.0,
            ..new
        };
        assert_eq!(
            gravity_warning(&now, &forces),
            None,
            "forces do not depend on g"
        );
    }
}
