//! `elastica`: the host tool of the elastica arm scale.

use elastica_host::{commands, error, gateway, output};

use clap::Parser;
use clap::error::ErrorKind;
use commands::at_rest::Which;
use elastica_host::cli::{Cli, Command};
use error::{CliError, EXIT_INVALID};

fn wants_json() -> bool {
    std::env::args().any(|a| a == "--json")
}

/// Prints a failure: one line on stderr, and the JSON error on stdout when
/// `--json` was asked for.
fn fail(e: &CliError) -> ! {
    eprintln!("error: {}", e.message);
    if wants_json() {
        println!("{}", output::json_error(e.kind, &e.message));
    }
    std::process::exit(e.code)
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) =>
        {
            e.exit()
        }
        Err(e) => {
            let text = e.render().to_string();
            // clap's first paragraph, on one line (a missing argument's
            // name is on the lines after the first).
            let line = text
                .lines()
                .take_while(|l| !l.trim().is_empty() && !l.starts_with("Usage:"))
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" ")
                .trim_start_matches("error: ")
                .to_string();
            let line = if line.is_empty() {
                "invalid arguments".to_string()
            } else {
                line
            };
            // clap's "did you mean" (a similar subcommand or option).
            let tips: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| l.starts_with("tip: a similar"))
                .map(|l| l.trim_start_matches("tip: "))
                .collect();
            let line = if tips.is_empty() {
                line
            } else {
                format!("{line}: {}", tips.join("; "))
            };
            fail(&CliError {
                kind: "invalid_input",
                message: format!("{line} (see --help)"),
                code: EXIT_INVALID,
            })
        }
    };
    let (result, json) = match &cli.command {
        Command::Forward(a) => (commands::forward::run(a), a.scale.json),
        Command::Invert(a) => (commands::invert::run(a), a.scale.json),
        Command::Range(a) => (commands::range::run(a), a.scale.json),
        Command::Design(a) => (commands::design::run(a), false),
        Command::Simulate(a) => (commands::simulate::run(a), false),
        Command::SimDevice(a) => (commands::sim_device::sim_device(a), false),
        Command::Monitor(a) => (commands::monitor::monitor(a), false),
        Command::Status(a) => (commands::status::run(a), a.port.json),
        Command::Sics(a) => (commands::sics::run(a), false),
        Command::Ports => (commands::ports::ports(), false),
        Command::Plot(c) => (commands::plot::run(c), commands::plot::wants_json(c)),
        Command::Replay(a) => (commands::replay::run(a), a.json),
        Command::Calibrate(a) => (commands::calibrate::run(a), a.port.json),
        Command::Config(c) => (commands::config::run(c), commands::config::wants_json(c)),
        Command::Zero(a) => (
            commands::at_rest::run(Which::Zero, &a.port, a.unit),
            a.port.json,
        ),
        Command::Tare(a) => (
            commands::at_rest::run(Which::Tare, &a.port, a.unit),
            a.port.json,
        ),
        Command::Home(a) => (commands::at_rest::run(Which::Home, a, None), a.json),
        Command::Demo(a) => (commands::demo::run_demo(a), false),
        Command::Check(a) => (commands::check::run(a), a.port.json),
        Command::Serve(a) => (gateway::serve(a), false),
    };
    match result {
        Ok(r) if json => println!("{}", r.to_json()),
        Ok(r) => print!("{}", r.to_text()),
        Err(e) => fail(&e),
    }
}
