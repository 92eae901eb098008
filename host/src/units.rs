//! The units the host shows weights in (`--unit`): proto's table of
//! units, the local gravity that turns a weight into a mass, and how many
//! decimals a person is shown. The instrument measures newtons; grams are
//! the default for display.

use clap::ValueEnum;
use elastica_proto::unit::{STANDARD_GRAVITY_MPS2, Unit};

/// `--unit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum UnitArg {
    /// Grams (the weight divided by the local gravity).
    #[default]
    #[value(name = "g")]
    Gram,
    /// Kilograms.
    #[value(name = "kg")]
    Kilogram,
    /// Milligrams.
    #[value(name = "mg")]
    Milligram,
    /// Newtons (the instrument's own unit).
    #[value(name = "N")]
    Newton,
    /// Millinewtons.
    #[value(name = "mN")]
    Millinewton,
}

impl UnitArg {
    /// The unit.
    pub fn unit(self) -> Unit {
        match self {
            UnitArg::Gram => Unit::Gram,
            UnitArg::Kilogram => Unit::Kilogram,
            UnitArg::Milligram => Unit::Milligram,
            UnitArg::Newton => Unit::Newton,
            UnitArg::Millinewton => Unit::Millinewton,
        }
    }
}

/// How weights are shown: a unit at a local gravity, rounded to the
/// display interval d that the scale interval e gives in that unit (the
/// rounding is proto's, the one MT-SICS replies use, so that every weight a
/// person reads is the same number).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown {
    /// The unit.
    pub unit: Unit,
    /// Local gravity (m/s^2).
    pub g_mps2: f64,
    /// The scale interval e (N).
    pub e_n: f64,
}

impl Shown {
    /// `unit` at `g_mps2` (m/s^2), rounded to the scale interval `e_n` (N).
    pub fn new(unit: UnitArg, g_mps2: f64, e_n: f64) -> Shown {
        Shown {
            unit: unit.unit(),
            g_mps2,
            e_n,
        }
    }

    /// `unit` at standard gravity, with the scale interval `e_n` (N).
    #[cfg(test)]
    pub fn standard(unit: UnitArg, e_n: f64) -> Shown {
        Shown::new(unit, STANDARD_GRAVITY_MPS2, e_n)
    }

    /// proto's rounding for this unit, gravity and interval (`None` for an
    /// interval that cannot be shown, e.g. not positive).
    fn sics(&self) -> Option<elastica_proto::sics::reply::Shown> {
        elastica_proto::sics::reply::Shown::new(self.e_n, self.unit, self.g_mps2)
    }

    /// The display interval d in the unit (e.g. 1 for 0.01 N in g); NaN
    /// when e cannot be shown.
    pub fn interval(&self) -> f64 {
        self.sics().map_or(f64::NAN, |s| s.interval.value())
    }

    /// `n` newtons as a balance shows it: rounded to d, without the unit
    /// (`612`, `-0.35`; never `-0`). A value that cannot be rounded (not
    /// finite, or an interval that cannot be shown) is written with the
    /// unit's decimals.
    pub fn text(&self, n: f64) -> String {
        match self.sics().and_then(|s| s.text(n)) {
            Some(r) => r.as_str().to_string(),
            None => format!("{:.d$}", self.value(n), d = self.decimals()),
        }
    }

    /// `n` newtons rounded to d with a sign (`+612`, `-3`, `0`).
    pub fn signed(&self, n: f64) -> String {
        let t = self.text(n);
        if t.starts_with('-') || t.trim_start_matches(['0', '.']).is_empty() {
            t
        } else {
            format!("+{t}")
        }
    }

    /// `n` newtons with the unit, rounded to d: `612 g`.
    pub fn with_unit(&self, n: f64) -> String {
        format!("{} {}", self.text(n), self.symbol())
    }

    /// A standard deviation `n` (N) for people: two significant digits in
    /// the unit, and never fewer decimals than d has (`0.35`).
    pub fn sigma_text(&self, n: f64) -> String {
        let v = self.value(n);
        if !v.is_finite() || v <= 0.0 {
            return format!("{v}");
        }
        let two = (1 - v.log10().floor() as i32).max(0) as usize;
        let d = self.sics().map_or(0, |s| s.interval.decimals() as usize);
        format!("{v:.p$}", p = two.max(d))
    }

    /// `n` newtons in the unit.
    pub fn value(&self, n: f64) -> f64 {
        self.unit.from_newtons(n, self.g_mps2)
    }

    /// The unit's symbol (`g`, `mN`).
    pub fn symbol(&self) -> &'static str {
        self.unit.symbol()
    }

    /// A key with the unit: `p2` becomes `p2_g` (`p2_n`, `p2_mn`: lower
    /// case, as every key of this tool).
    pub fn key(&self, base: &str) -> String {
        format!("{base}_{}", self.unit.symbol().to_ascii_lowercase())
    }

    /// Decimals for people: 0.1 mN or finer (0.01 g, 0.0001 N).
    pub fn decimals(&self) -> usize {
        match self.unit {
            Unit::Gram => 2,
            Unit::Kilogram => 5,
            Unit::Milligram => 0,
            Unit::Newton => 4,
            Unit::Millinewton => 1,
        }
    }
}

/// A load as a person gives it: a number with its unit (`200g`, `0.2 kg`,
/// `500mg`, `1.5N`, `20 mN`); a mass weighs its value times the local
/// gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// The value in `unit`.
    pub value: f64,
    /// Its unit.
    pub unit: Unit,
}

impl Load {
    /// Parses `text`; a bare number takes `bare` (`None`: a unit is
    /// required). Refused: no number, an unknown unit, a negative or
    /// non-finite value.
    pub fn parse(text: &str, bare: Option<Unit>) -> Result<Load, String> {
        let t = text.trim();
        let split = t
            .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            .unwrap_or(t.len());
        let (num, sym) = (t[..split].trim(), t[split..].trim());
        let value: f64 = num.parse().map_err(|_| {
            format!("{text:?} is not a number with a unit (e.g. 200g, 0.5kg, 500mg, 2N)")
        })?;
        if !(value.is_finite() && value >= 0.0) {
            return Err(format!("{text:?}: a load is a finite number, 0 or more"));
        }
        let unit = if sym.is_empty() {
            bare.ok_or_else(|| format!("{text:?} has no unit: give g, kg or mg (e.g. {value}g)"))?
        } else {
            Unit::from_symbol(sym).ok_or_else(|| {
                format!(
                    "{text:?}: unknown unit {sym:?} (g, kg, mg, N or mN; units are case-sensitive)"
                )
            })?
        };
        Ok(Load { value, unit })
    }

    /// The load's weight (N) at local gravity `g_mps2`.
    pub fn newtons(&self, g_mps2: f64) -> f64 {
        self.unit.to_newtons(self.value, g_mps2)
    }

    /// Whether the load is a mass (its weight depends on gravity).
    pub fn is_mass(&self) -> bool {
        matches!(self.unit, Unit::Gram | Unit::Kilogram | Unit::Milligram)
    }
}

impl std::fmt::Display for Load {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.value, self.unit.symbol())
    }
}

/// How an instrument shows weights in `unit`: its local gravity and its
/// scale interval (the default e, with a warning, from a device that does
/// not answer for it).
pub fn device_shown(
    link: &mut crate::link::Link,
    unit: Option<UnitArg>,
) -> Result<Shown, crate::error::CliError> {
    use elastica_proto::{Message, config_key};
    let g = device_gravity(link)?;
    // No unit asked for: the instrument's display unit (as MT-SICS shows).
    let unit = match unit {
        Some(u) => u.unit(),
        None => match link.request(
            Message::GetConfig {
                key: config_key::DISPLAY_UNIT,
            },
            crate::link::TIMEOUT,
        )? {
            Message::ConfigValue { value, .. } => Unit::from_key_value(value).unwrap_or(Unit::Gram),
            _ => Unit::Gram,
        },
    };
    let e = match link.request(
        Message::GetConfig {
            key: config_key::SCALE_INTERVAL_N,
        },
        crate::link::TIMEOUT,
    )? {
        Message::ConfigValue { value, .. } if value.is_finite() && value > 0.0 => value,
        _ => {
            let e = config_key::by_id(config_key::SCALE_INTERVAL_N).map_or(0.01, |k| k.default);
            eprintln!(
                "warning: the instrument does not say its scale interval: weights rounded to {e} N"
            );
            e
        }
    };
    Ok(Shown {
        unit,
        g_mps2: g,
        e_n: e,
    })
}

/// The local gravity an instrument is configured with (its
/// `gravity_mps2` key); standard gravity, with a warning, from a device
/// that does not know the key.
pub fn device_gravity(link: &mut crate::link::Link) -> Result<f64, crate::error::CliError> {
    use elastica_proto::{Message, config_key};
    match link.request(
        Message::GetConfig {
            key: config_key::GRAVITY_MPS2,
        },
        crate::link::TIMEOUT,
    )? {
        Message::ConfigValue { value, .. } if value.is_finite() && value > 0.0 => Ok(value),
        _ => {
            eprintln!(
                "warning: the instrument has no local gravity key (older firmware): masses at standard gravity {STANDARD_GRAVITY_MPS2} m/s^2"
            );
            Ok(STANDARD_GRAVITY_MPS2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_values_carry_the_unit() {
        let g = Shown::standard(UnitArg::Gram, 0.01);
        assert_eq!(g.key("p2"), "p2_g");
        assert!((g.value(STANDARD_GRAVITY_MPS2) - 1000.0).abs() < 1e-9);
        let n = Shown::standard(UnitArg::Newton, 0.01);
        assert_eq!(n.key("sigma"), "sigma_n");
        assert_eq!(
            Shown::standard(UnitArg::Millinewton, 0.01).key("p2"),
            "p2_mn"
        );
        assert_eq!(Shown::new(UnitArg::Kilogram, 9.78, 0.01).value(9.78), 1.0);
    }

    proptest::proptest! {
        /// No text panics the parser, and what it takes is a finite
        /// load of 0 or more.
        #[test]
        fn any_text_is_a_load_or_a_refusal(t in "\\PC{0,12}") {
            if let Ok(l) = Load::parse(&t, Some(Unit::Newton)) {
                proptest::prop_assert!(l.value.is_finite() && l.value >= 0.0);
            }
        }

        /// A load written back with its unit parses to itself.
        #[test]
        fn loads_round_trip(v in 0.0f64..1e9, u in 0usize..5) {
            let unit = Unit::ALL[u];
            let l = Load::parse(&format!("{v}{}", unit.symbol()), None).unwrap();
            proptest::prop_assert_eq!(l, Load { value: v, unit });
        }
    }

    #[test]
    fn loads_parse_with_their_units() {
        let g = STANDARD_GRAVITY_MPS2;
        let l = Load::parse("200g", None).unwrap();
        assert_eq!((l.value, l.unit, l.is_mass()), (200.0, Unit::Gram, true));
        assert!((l.newtons(g) - 0.2 * g).abs() < 1e-15);
        assert_eq!(Load::parse(" 0.5 kg", None).unwrap().unit, Unit::Kilogram);
        assert_eq!(Load::parse("1e2mg", None).unwrap().value, 100.0);
        assert_eq!(Load::parse("2N", None).unwrap().newtons(g), 2.0);
        assert_eq!(
            Load::parse("3", Some(Unit::Newton)).unwrap().newtons(9.0),
            3.0
        );
        assert!(Load::parse("3", None).unwrap_err().contains("no unit"));
        assert!(
            Load::parse("3 lb", None)
                .unwrap_err()
                .contains("unknown unit")
        );
        assert!(Load::parse("-3g", None).is_err());
        assert!(Load::parse("g", None).is_err());
        assert!(Load::parse("nan g", None).is_err());
    }

    #[test]
    fn weights_are_rounded_to_the_display_interval() {
        // The load: 611.7076 g at e = 0.01 N is shown in 1 g.
        let g = Shown::standard(UnitArg::Gram, 0.01);
        let n = 0.611_707_633_3 * STANDARD_GRAVITY_MPS2;
        assert_eq!(g.interval(), 1.0);
        assert_eq!(g.with_unit(n), "612 g");
        assert_eq!(g.signed(n), "+612");
        assert_eq!(g.signed(-0.001), "0", "no -0");
        assert_eq!(g.signed(-0.03), "-3");
        let newton = Shown::standard(UnitArg::Newton, 0.01);
        assert_eq!(newton.with_unit(6.004), "6.00 N");
        assert_eq!(newton.text(-0.004), "0.00");
        assert_eq!(newton.sigma_text(0.00346), "0.0035");
        assert_eq!(g.sigma_text(0.0035), "0.36");
        assert_eq!(g.sigma_text(0.35), "36");
        // 0.002 N in mg is 203.9 mg: shown in 200 mg.
        let mg = Shown::standard(UnitArg::Milligram, 0.002);
        assert_eq!(mg.interval(), 200.0);
        assert_eq!(mg.text(0.0101), "1000");
    }
}
