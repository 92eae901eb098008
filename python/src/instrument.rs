//! The instrument over the host's link (`elastica_host::link::Link`): the
//! same pairing, retry and error rules as every `elastica` command, and
//! the commands' own functions for zero, tare, home, status and the
//! configuration.

use crate::errors::{choice, to_py};
use elastica_host::commands::{at_rest, config, monitor, status};
use elastica_host::error::{CliError, EXIT_DEVICE};
use elastica_host::link::{DEFAULT_BAUD, Link, TIMEOUT};
use elastica_host::units::{Shown, UnitArg, device_shown};
use elastica_proto::Message;
use pyo3::prelude::*;
use std::sync::Mutex;

/// An open link and what the stream needs.
struct Open {
    link: Link,
    /// The port's name, for the commands the messages suggest.
    port: String,
    unit: Option<UnitArg>,
    /// The unit the stream's rows are in, once the stream started.
    stream: Option<(Shown, monitor::Pairing)>,
}

/// `Instrument(port=None, via=None, baud=115200, unit=None)`: a link to
/// an instrument on the serial `port` (or the gateway holding it), or
/// through the gateway at the URL `via`.
#[pyclass(module = "elastica_scale._elastica")]
pub struct Instrument {
    open: Mutex<Option<Open>>,
}

fn closed() -> CliError {
    CliError {
        kind: "io",
        message: "the instrument is closed".into(),
        code: EXIT_DEVICE,
    }
}

impl Instrument {
    /// Runs `f` on the open link without the interpreter's lock.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Open) -> Result<T, CliError> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut g = self.open.lock().map_err(|_| closed())?;
            let o = g.as_mut().ok_or_else(closed)?;
            f(o)
        })
        .map_err(|e| to_py(py, &e, None))
    }
}

fn unit_of(unit: Option<&str>) -> Result<Option<UnitArg>, CliError> {
    unit.map(|u| choice::<UnitArg>("unit", u)).transpose()
}

#[pymethods]
impl Instrument {
    #[new]
    #[pyo3(signature = (port=None, via=None, baud=DEFAULT_BAUD, unit=None))]
    fn new(
        py: Python<'_>,
        port: Option<String>,
        via: Option<String>,
        baud: u32,
        unit: Option<&str>,
    ) -> PyResult<Self> {
        let unit = unit_of(unit).map_err(|e| to_py(py, &e, None))?;
        let args = elastica_host::cli::PortArgs {
            port: port.clone().unwrap_or_default(),
            via: via.clone(),
            baud,
            json: true,
        };
        if port.is_none() && via.is_none() {
            return Err(to_py(
                py,
                &CliError::invalid("give the port (a serial device path) or via (a gateway URL)"),
                None,
            ));
        }
        let link = py
            .detach(|| Link::for_args(&args))
            .map_err(|e| to_py(py, &e, None))?;
        Ok(Instrument {
            open: Mutex::new(Some(Open {
                link,
                port: port.or(via).unwrap_or_default(),
                unit,
                stream: None,
            })),
        })
    }

    /// Stops a running stream and closes the port (again: nothing).
    fn close(&self, py: Python<'_>) {
        py.detach(|| {
            if let Ok(mut g) = self.open.lock() {
                if let Some(mut o) = g.take() {
                    if o.stream.is_some() {
                        let _ = o.link.request(Message::StreamStop, TIMEOUT);
                    }
                }
            }
        })
    }

    /// Whether the link is open.
    #[getter]
    fn is_open(&self) -> bool {
        self.open.lock().map(|g| g.is_some()).unwrap_or(false)
    }

    /// `elastica status --json`, as its JSON text.
    fn status(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |o| {
            status::on_link(&mut o.link, o.unit).map(|r| r.to_json())
        })
    }

    /// `elastica zero|tare|home --json` (`which`: "zero", "tare", "home"),
    /// as its JSON text.
    fn at_rest(&self, py: Python<'_>, which: &str) -> PyResult<String> {
        let w = match which {
            "zero" => at_rest::Which::Zero,
            "tare" => at_rest::Which::Tare,
            "home" => at_rest::Which::Home,
            other => {
                return Err(to_py(
                    py,
                    &CliError::invalid(format!("{other:?} is not zero, tare or home")),
                    None,
                ));
            }
        };
        self.with(py, |o| {
            at_rest::on_link(&mut o.link, w, &o.port, o.unit).map(|r| r.to_json())
        })
    }

    /// `elastica config get KEY`: the key's value.
    fn config_get(&self, py: Python<'_>, key: &str) -> PyResult<f64> {
        self.with(py, |o| {
            let k = config::key_of(key)?;
            let r = config::get_on(&mut o.link, &k)?;
            value_of(&r)
        })
    }

    /// `elastica config set KEY VALUE` (the value as the command line
    /// takes it): the value in force and the notes the command line
    /// prints (warnings, a cleared zero and tare).
    fn config_set(&self, py: Python<'_>, key: &str, value: &str) -> PyResult<(f64, Vec<String>)> {
        self.with(py, |o| {
            let k = config::key_of(key)?;
            let v = config::parse_value(&k, value)?;
            let (r, notes) = config::set_on(&mut o.link, &k, v)?;
            Ok((value_of(&r)?, notes))
        })
    }

    /// Every key's value, in the keys' order.
    fn config_all(&self, py: Python<'_>) -> PyResult<Vec<(String, f64)>> {
        self.with(py, |o| {
            Ok(config::read_all(&mut o.link)?
                .into_iter()
                .map(|(k, v)| (k.name.to_string(), v))
                .collect())
        })
    }

    /// Starts the stream at `rate_hz` (with guidance, as `monitor`).
    fn stream_start(&self, py: Python<'_>, rate_hz: u16) -> PyResult<()> {
        self.with(py, |o| {
            if !(1..=1000).contains(&rate_hz) {
                return Err(CliError::invalid(format!(
                    "the rate ({rate_hz} Hz) must be 1 to 1000 Hz"
                )));
            }
            monitor::start_on(&mut o.link, rate_hz)?;
            let shown = device_shown(&mut o.link, o.unit)?;
            o.stream = Some((shown, monitor::Pairing::default()));
            Ok(())
        })
    }

    /// The stream's next reading as `monitor --json` writes it (its JSON
    /// text); a device silent for the link's timeout raises DeviceError.
    fn stream_next(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |o| {
            let (shown, pairing) = o
                .stream
                .as_mut()
                .ok_or_else(|| CliError::invalid("the stream is not running"))?;
            loop {
                let f = o.link.next_frame(TIMEOUT)?;
                if let Some(row) = pairing.push(f) {
                    let now = monitor::wall_clock();
                    return Ok(
                        serde_json::Value::Object(monitor::json_row(&row, shown, &now)).to_string(),
                    );
                }
            }
        })
    }

    /// Stops the stream.
    fn stream_stop(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |o| {
            if o.stream.take().is_some() {
                o.link.request(Message::StreamStop, TIMEOUT)?;
            }
            Ok(())
        })
    }
}

/// The `value` of a `config get`/`set` report.
fn value_of(r: &elastica_host::output::Report) -> Result<f64, CliError> {
    r.rows()
        .find_map(|(k, v)| match (k, v) {
            ("value", elastica_host::output::Value::Num(x)) if x.is_finite() => Some(*x),
            _ => None,
        })
        .ok_or_else(|| CliError {
            kind: "device",
            message: "the device answered no finite value".into(),
            code: EXIT_DEVICE,
        })
}
