//! `elastica sim-device`: the virtual instrument behind a pseudo-terminal.

use crate::cli::SimDeviceArgs;
use crate::device::flash::FileFlash;
use crate::device::virtual_device::{Clock, DeviceOptions, open_pty, run};
use crate::error::{CliError, EXIT_OTHER};
use crate::output::Report;
use std::io::Write;

/// `elastica sim-device`.
pub fn sim_device(a: &SimDeviceArgs) -> Result<Report, CliError> {
    // Bad input is refused before the port line.
    let sc = elastica_sim::scenario(&a.scenario).ok_or_else(|| {
        CliError::invalid(format!(
            "unknown scenario {:?} (see simulate --list)",
            a.scenario
        ))
    })?;
    let mut params = sc.params;
    if let Some(path) = &a.params {
        super::simulate::apply_params(&mut params, path)?;
    }
    // The flash file before the port line too: one that cannot be a flash
    // (a directory, no permission) is refused, not found out at the first
    // save.
    let flash = match &a.flash {
        Some(p) => FileFlash::open(p).map_err(CliError::invalid)?,
        None => FileFlash::in_memory(),
    };
    let pty = open_pty().map_err(|m| CliError {
        kind: "io",
        message: m,
        code: EXIT_OTHER,
    })?;
    // The link first: a client may open it as soon as the port line is out.
    if let Some(l) = &a.link {
        let _ = std::fs::remove_file(l);
        std::os::unix::fs::symlink(&pty.path, l)
            .map_err(|e| CliError::invalid(format!("cannot link {}: {e}", l.display())))?;
    }
    // `elastica ports` lists it while it runs.
    let _entry = crate::device::registry::register(&pty.path, &a.scenario);
    println!("port: {}", pty.path);
    std::io::stdout().flush().ok();
    let o = DeviceOptions {
        scenario: a.scenario.clone(),
        seed: a.seed,
        speed: a.speed,
        stop_after_s: a.duration_s,
        line_noise_every_s: a.line_noise_every_s,
        params: Some(params),
        clock: if a.clock_stdin {
            Clock::Stdin
        } else {
            Clock::Wall
        },
    };
    run(pty, &o, flash).map_err(CliError::invalid)?;
    Ok(Report::default())
}
