//! Command-line definitions (clap derive).

use crate::units::UnitArg;
use clap::{Args, Parser, Subcommand, ValueEnum};

/// Host tool for the elastica arm scale: offline computation with the
/// physics core (and, in later releases, the instrument link).
///
/// Units: angles in degrees on the command line, everything else SI
/// (N, m, N m^2). psi is the tangent angle from the upward vertical: psi0
/// at the counterweight tip in [0, alpha], psie at the weight tip in
/// [90, 180] deg.
#[derive(Debug, Parser)]
#[command(name = "elastica", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Equilibrium of the scale under a weight P2 (forward model).
    #[command(
        after_help = "Example (Fig. 39 of the notes):\n  elastica forward --alpha-deg 0 --p1 2 --b 0.1 --lbar 0.5 --p2 3\n  elastica forward --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --p2 8 --json"
    )]
    Forward(ForwardArgs),
    /// Weight P2 from measured angles and/or the sliding length a_eq.
    #[command(
        after_help = "Examples:\n  elastica invert --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --a-eq 0.27824\n  elastica invert --alpha-deg 30 --p1 5 --psi0-deg 8.2921 --psie-deg 128.2042 --mode angles\n  elastica invert --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --psi0-deg 8.29 --psie-deg 128.2 \\\n      --a-eq 0.2782 --sigma-psi-deg 0.05 --sigma-a-eq 1e-4 --json"
    )]
    Invert(InvertArgs),
    /// Simulated instrument: run a named scenario and write its sensor trace (CSV).
    #[command(
        after_help = "Examples:\n  elastica simulate --list\n  elastica simulate --scenario step-load --seed 1 --out step.csv\n  elastica simulate --scenario friction --seed 3 --duration-s 10 --params config/sim-params.example.toml --out f.csv"
    )]
    Simulate(SimulateArgs),
    /// The virtual instrument: the firmware on simulated sensors behind a pseudo-terminal.
    #[command(
        name = "sim-device",
        after_help = "Prints `port: /dev/pts/N` first, then serves until killed. The device comes calibrated\nto the simulated scale (its --params included) until a configuration is stored, except in\nthe calibration scenario, which starts from the nominal instrument for `elastica calibrate`.\nExample:\n  elastica sim-device --scenario weight-sequence --seed 2 --flash /tmp/scale.flash &\n  elastica monitor --port /dev/pts/N --count 20"
    )]
    SimDevice(SimDeviceArgs),
    /// Live readings from an instrument (weight, sigma, status), optionally logged to CSV.
    #[command(after_help = crate::status_words::status_help())]
    Monitor(MonitorArgs),
    /// Serial ports with what is known of them.
    #[command(after_help = "Example:\n  elastica ports")]
    Ports,
    /// Read or change the configuration of an instrument (persisted on the device).
    #[command(subcommand, after_help = config_keys_help())]
    Config(ConfigCommand),
    /// Status of an instrument, with its present weight.
    #[command(
        after_help = "Examples:\n  elastica status --port /dev/pts/3\n  elastica status --port /dev/pts/3 --unit N --json"
    )]
    Status(StatusArgs),
    /// Send one MT-SICS command (or a session typed on stdin) and print the replies, as lab software sees them.
    #[command(
        after_help = "The instrument answers MT-SICS (Mettler-Toledo Standard Interface Command Set) on the same\nserial line as its binary protocol: S (stable weight), SI (now), SIR (repeated), Z, ZI, T, TI,\nTA, TA <value> <unit>, TAC, I0-I5, @. Weights are in the instrument's display_unit key (g by\ndefault). PROTOCOL.md has every command with an example.\nExamples:\n  elastica sics --port /dev/pts/3 S\n  elastica sics --port /dev/pts/3 TA 10.5 g\n  elastica sics --port /dev/pts/3 SIR --count 20\n  elastica sics --port /dev/pts/3            (a session: type commands, Ctrl-D ends it)"
    )]
    Sics(SicsArgs),
    /// Set zero (the instrument must be stable).
    #[command(
        after_help = "The zero is set only within the zero-setting range: 4 % of Max either side of the adjusted\nzero (the first zero after the instrument's calibration or scale was set); beyond it the\nzero is refused with the distance (OIML R76). Prints the zero it set.\nExamples:\n  elastica zero --port /dev/pts/3\n  elastica zero --port /dev/pts/3 --unit N --json"
    )]
    Zero(AtRestArgs),
    /// Tare the present load (the instrument must be stable).
    #[command(
        after_help = "Prints the tare it took. A negative net weight cannot be tared: zero instead.\nExamples:\n  elastica tare --port /dev/pts/3\n  elastica tare --port /dev/pts/3 --unit kg"
    )]
    Tare(AtRestArgs),
    /// Home the sliding length: with the rod pushed against its home stop and held still.
    #[command(
        after_help = "An incremental length encoder counts from 0 at power-up, so an instrument configured to\nhome (the homing key: 1 at the weight's end stop, 2 at the counterweight's) gives no weight\nuntil it is homed: push the rod against the home stop, hold it still, run this (or close the\nboard's end-stop switch), then slide the rod back toward its balance. An encoder with an index\nmark learns the mark's position at the first pass after homing and stores it (index_a_m):\nafter later starts, sliding the rod over the mark homes it.\nExample:\n  elastica config set --port /dev/ttyUSB0 homing 1\n  elastica home --port /dev/ttyUSB0"
    )]
    Home(PortArgs),
    /// The README's main job: a virtual instrument weighing a sequence of weights, over a real pty.
    #[command(after_help = "Example:\n  elastica demo\n  elastica demo --speed 10 --seed 3")]
    Demo(DemoArgs),
    /// The gateway: holds the serial port and shares the instrument (HTTP API, live stream, MT-SICS over TCP).
    #[command(
        after_help = "One process holds the port; every elastica command given that port then goes through the\ngateway (zero and tare while monitor logs), lab scripts use the JSON API and its live stream,\nand lab software speaks MT-SICS over TCP as to a balance with an Ethernet interface. Loopback\nonly, unless --listen adds an address whose every request needs a token (Authorization: Bearer\nTOKEN) of a role: read (GETs), operate (zero, tare, home), configure (configuration, calibration,\nReset); --public-read opens its GETs. A change carries Content-Type: application/json, and no\nother web page may make one. A reading is served only while fresh (two stream periods or 250 ms):\nelse 503 instrument_lost, MT-SICS S I. Port 0 picks a free one.\n  GET /api/config/KEY, PUT /api/config/KEY {\"value\": 0.02}\n  GET /api/reading, GET /api/status, GET /api/stream (Server-Sent Events, one JSON per reading),\n  POST /api/zero, /api/tare, /api/clear-tare, /api/home\nExamples:\n  elastica serve --port /dev/ttyUSB0 &\n  elastica monitor --port /dev/ttyUSB0 --csv day.csv &    # through the gateway\n  elastica zero --port /dev/ttyUSB0                       # while monitor logs\n  curl http://127.0.0.1:8421/api/reading\n  curl -X POST -H 'Content-Type: application/json' -d '{}' http://127.0.0.1:8421/api/tare\n  printf 'S\\r\\n' | nc 127.0.0.1 8422"
    )]
    Serve(ServeArgs),
    /// A routine test a lab files: repeatability, accuracy, minimum weight (USP <41>), with a report.
    #[command(
        after_help = "Asks for each weight in turn (place it, wait for stable, read, remove) and writes, in\n--out-dir, a dated Markdown report (instrument, firmware, configuration, calibration, each\ntest with its verdict), an SVG plot and every reading as CSV. Test weights are masses (g, kg,\nmg, weighed at the instrument's gravity_mps2), optionally with their class and certificate:\nMASS[:CLASS[:CERTIFICATE]]. Repeatability: s of n weighings; the minimum weight is 2000 s with\ns at least 0.41 d (USP <41>: 2 s / m <= 0.10 %). Accuracy: the error against the conventional\nmass, within --tolerance (USP <41>: 0.10 %). Exit 0 pass, 1 fail (the report says why).\nExamples:\n  elastica check --port /dev/ttyUSB0 --repeat 200g:F1:CAL-0417 --weights 100g,200g:F1:CAL-0417,500g\n  elastica check --port /dev/ttyUSB0 --repeat 50g -n 6 --weights 50g --tolerance 0.5g --smallest-net 400g\n  elastica sim-device --scenario routine-test &\n  elastica check --port /dev/pts/N --repeat 50g --weights 20g,50g,100g --tolerance 1g"
    )]
    Check(CheckArgs),
    /// Calibrate B and the encoder offsets from known weights (least squares over the plateaus).
    #[command(
        after_help = "The rod is held still (clamped) while the weights are placed; the empty pan's\nweight is part of P2 and must be given (--pan). Masses are weighed at the instrument's\ngravity_mps2, which the calibration records: changing it later warns. Beside --out go a dated\nreport (weights, plateaus, residuals, B and offsets before and after, with sigma) and a history\nthat is only ever appended to.\nExamples:\n  elastica sim-device --scenario calibration &\n  elastica calibrate --port /dev/pts/N --weights 0,1,2,5 --pan 6N --auto --fit b,offsets\n  elastica calibrate --port /dev/ttyUSB0 --weights 0g,100g,200g,500g --pan 611.8g\n  elastica calibrate --port /dev/pts/N --weights 0,1,2,5 --pan 6 --auto --fit b,offsets,alpha"
    )]
    Calibrate(CalibrateArgs),
    /// The firmware's pipeline run offline over a recorded or simulated trace.
    #[command(
        after_help = "Example:\n  elastica simulate --scenario step-load --out step.csv\n  elastica replay --trace step.csv --csv weights.csv"
    )]
    Replay(ReplayArgs),
    /// Plots as SVG or PNG: the scale's curves beside the steelyard, the design numbers, or the deformed rod to scale.
    #[command(subcommand)]
    Plot(PlotCommand),
    /// Design numbers over the range: sliding stiffness, the band friction holds the rod in, the centring spring a stable build needs.
    #[command(
        after_help = "Without a spring the rod's balance is unstable (PHYSICS.md): it rests where the sleeve's\nfriction holds it and runs to an end stop once it breaks free. The table says how wide that\nresting band is for --friction-n, and how stiff a centring spring must be to make the balance\nstable (stiffer than dF/da), with the sensitivity it leaves.\nExamples:\n  elastica design --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --friction-n 2\n  elastica design --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --friction-n 2 --spring-n-per-m 400 --json\n  elastica plot design --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --friction-n 2 --out design.svg"
    )]
    Design(DesignArgs),
    /// Measuring range: minimum measurable weight, sensitivity limit, steelyard crossover.
    #[command(
        after_help = "Example:\n  elastica range --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --s-min 0.01"
    )]
    Range(RangeArgs),
}

/// The scale's parameters.
#[derive(Debug, Args, Clone)]
pub struct ScaleArgs {
    /// Sleeve inclination from the vertical alpha (deg), 0 to 90.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub alpha_deg: f64,
    /// Counterweight P1 (N).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub p1: f64,
    /// Bending stiffness of the lamina B = E I (N m^2).
    #[arg(long, value_name = "NM2", allow_negative_numbers = true)]
    pub b: Option<f64>,
    /// Free length of the rod outside the sleeve lbar (m).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub lbar: Option<f64>,
    /// Sleeve length l* (m); only drawn shapes use it.
    #[arg(
        long,
        value_name = "M",
        default_value_t = DEFAULT_L_STAR_M,
        allow_negative_numbers = true
    )]
    pub l_star: f64,
    /// Print one JSON object (units in every key) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `elastica forward`.
#[derive(Debug, Args)]
pub struct ForwardArgs {
    /// The scale's parameters.
    #[command(flatten)]
    pub scale: ScaleArgs,
    /// The weight P2 on the pan (N).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub p2: f64,
}

/// How `invert` reads the weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// Mode 1: both tip angles, axial balance (213); B not needed.
    Angles,
    /// Mode 2: the sliding length a_eq alone.
    Length,
    /// Mode 3: a_eq and psie, right arm alone (friction-proof).
    RightArm,
    /// Mode 4: B in situ from a_eq and psi0 (prints B, not P2).
    Stiffness,
    /// Weighted least squares over every reading given.
    Fused,
    /// Friction-aware fit: P2 and the axial force the sleeve holds (needs psie and a_eq).
    Friction,
}

/// `elastica invert`.
#[derive(Debug, Args)]
pub struct InvertArgs {
    /// The scale's parameters.
    #[command(flatten)]
    pub scale: ScaleArgs,
    /// Measured left-tip angle psi0 (deg).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub psi0_deg: Option<f64>,
    /// Measured right-tip angle psie (deg).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub psie_deg: Option<f64>,
    /// Measured sliding length a_eq (m).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub a_eq: Option<f64>,
    /// Standard deviation of each angle reading (deg); enables p2_sigma_n.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub sigma_psi_deg: Option<f64>,
    /// Standard deviation of the a_eq reading (m); enables p2_sigma_n.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub sigma_a_eq: Option<f64>,
    /// Inversion mode (default: fused over the readings given).
    #[arg(long, value_enum, default_value_t = Mode::Fused)]
    pub mode: Mode,
    /// A centring spring on the rod (N/m): the axial balance of the angles, length and fused modes includes its force.
    #[arg(long, value_name = "N_PER_M", requires = "spring_rest_m")]
    pub spring_n_per_m: Option<f64>,
    /// The centring spring's rest length (m); only with --spring-n-per-m.
    #[arg(long, value_name = "M", requires = "spring_n_per_m")]
    pub spring_rest_m: Option<f64>,
}

/// `elastica design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The scale's parameters.
    #[command(flatten)]
    pub scale: ScaleArgs,
    /// The breakaway friction of the sleeve (N): the largest axial force it holds.
    #[arg(long, value_name = "N", default_value_t = 2.0)]
    pub friction_n: f64,
    /// A centring spring's stiffness (N/m), to see whether it makes the balance stable and the sensitivity it leaves.
    #[arg(long, value_name = "N_PER_M")]
    pub spring_n_per_m: Option<f64>,
    /// The heaviest weight of the table (N); default 4 times the minimum weight (4 P1 on a horizontal sleeve).
    #[arg(long, value_name = "N")]
    pub p2_max: Option<f64>,
    /// Rows of the table (2 to 400); the smallest stabilising spring is the
    /// maximum over the whole range whatever the rows.
    #[arg(long, default_value_t = 25, value_parser = clap::value_parser!(u16).range(DESIGN_POINTS))]
    pub points: u16,
    /// The weight (N) whose balance the spring's rest length is put at (spring_rest_m); default the
    /// middle of the range (the geometric mean of its ends).
    #[arg(long, value_name = "N")]
    pub rest_at_n: Option<f64>,
}

/// `elastica range`.
#[derive(Debug, Args)]
pub struct RangeArgs {
    /// The scale's parameters.
    #[command(flatten)]
    pub scale: ScaleArgs,
    /// Report the largest weight whose sensitivity is still at least this (m/N).
    #[arg(long, value_name = "M_PER_N", allow_negative_numbers = true)]
    pub s_min: Option<f64>,
}

/// `elastica simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// List the scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Scenario name (see --list).
    #[arg(long, value_name = "NAME", required_unless_present = "list")]
    pub scenario: Option<String>,
    /// Seed of the sensor noise and faults.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Simulated duration (s); default: the scenario's own.
    #[arg(value_parser = seconds, long, value_name = "T", allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Parameter overrides: a TOML file of `name = value` lines with the
    /// names of the trace header (e.g. `friction_static_n = 1.0`).
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<std::path::PathBuf>,
    /// Output trace (CSV).
    #[arg(long, value_name = "FILE.csv", required_unless_present = "list")]
    pub out: Option<std::path::PathBuf>,
}

/// `elastica sim-device`.
#[derive(Debug, Args)]
pub struct SimDeviceArgs {
    /// Scenario driving the simulated sensors (see `simulate --list`).
    #[arg(long, default_value = "weight-sequence")]
    pub scenario: String,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Parameter overrides of the simulated scale, as for `simulate --params`
    /// (e.g. config/sim-params.example.toml).
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<std::path::PathBuf>,
    /// Simulated seconds per second of wall clock (0.01 to 1000).
    #[arg(long, default_value_t = 1.0, value_parser = speed_factor)]
    pub speed: f64,
    /// Keep the device's flash (configuration, calibration) in this file.
    #[arg(long, value_name = "FILE")]
    pub flash: Option<std::path::PathBuf>,
    /// Stop after this many simulated seconds, at least 0.01 (default: run until killed).
    #[arg(long, value_name = "T", value_parser = seconds)]
    pub duration_s: Option<f64>,
    /// Also make PATH a symlink to the pty, so that clients find a restarted device at one path.
    #[arg(long, value_name = "PATH")]
    pub link: Option<std::path::PathBuf>,
    /// Testing aid: every T simulated seconds, alternately write a burst of
    /// garbage or flip a bit in a measurement frame (the host must reject
    /// and count both).
    #[arg(long, value_name = "T", value_parser = seconds)]
    pub line_noise_every_s: Option<f64>,
    /// Testing aid: simulated time follows stdin instead of the wall clock.
    /// It stands still until a line `to T`, runs as fast as it can to T
    /// simulated seconds, prints `clock T` and stands still there (still
    /// answering); `free` hands it back to the wall clock (--speed).
    #[arg(long)]
    pub clock_stdin: bool,
}

/// A speed-up of simulated time over the wall clock: 0.01 to 1000.
fn speed_factor(s: &str) -> Result<f64, String> {
    match finite(s) {
        Ok(v) if (0.01..=1000.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "{s:?} is not a speed from 0.01 to 1000 (simulated seconds per second)"
        )),
    }
}

/// The longest time any option takes (s): 11.6 days.
pub const MAX_SECONDS: f64 = 1e6;

/// A finite number (no NaN, no infinity): the first check of the numbers
/// that are the host's own (times, speeds). The physics' inputs are
/// core's to check, as for every other caller (the Python package too):
/// its typed error names the flag and its domain.
pub fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{s:?} is not a finite number")),
    }
}

/// A time in seconds: from 0.01 to [`MAX_SECONDS`].
pub fn seconds(s: &str) -> Result<f64, String> {
    match finite(s) {
        Ok(v) if (0.01..=MAX_SECONDS).contains(&v) => Ok(v),
        _ => Err(format!(
            "{s:?} is not a number of seconds from 0.01 to {MAX_SECONDS:e}"
        )),
    }
}

/// A port to talk to.
#[derive(Debug, Args)]
pub struct PortArgs {
    /// Serial port (e.g. /dev/ttyUSB0, or the pty printed by sim-device); one a gateway holds is reached through it.
    #[arg(
        long,
        value_name = "PATH",
        required_unless_present = "via",
        default_value = ""
    )]
    pub port: String,
    /// Reach the instrument through a gateway (elastica serve) at this URL instead of a port.
    #[arg(long, value_name = "URL")]
    pub via: Option<String>,
    /// Baud rate (8N1): the instrument's `baud` key, 115200 unless changed (a pty ignores it).
    #[arg(long, default_value_t = crate::link::DEFAULT_BAUD, value_parser = baud_rate)]
    pub baud: u32,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn baud_rate(s: &str) -> Result<u32, String> {
    let rates = elastica_proto::config_key::BAUD_RATES;
    match s.parse::<u32>() {
        Ok(v) if rates.contains(&(v as f64)) => Ok(v),
        _ => Err(format!(
            "{s:?} is not one of the boards' rates ({})",
            rates.map(|r| r.to_string()).join(", ")
        )),
    }
}

/// `elastica serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Where the HTTP API listens (loopback only).
    #[arg(long, default_value = "127.0.0.1:8421", value_name = "ADDR:PORT")]
    pub http: std::net::SocketAddr,
    /// Where MT-SICS over TCP listens (loopback only).
    #[arg(long, default_value = "127.0.0.1:8422", value_name = "ADDR:PORT")]
    pub sics: std::net::SocketAddr,
    /// Readings per second the gateway streams from the instrument (every client gets these).
    #[arg(long, value_name = "HZ", default_value_t = 20, value_parser = clap::value_parser!(u16).range(1..=1000))]
    pub rate: u16,
    /// Also serve HTTP here (e.g. 0.0.0.0:8423 for the lab's network): every request needs a token.
    #[arg(long, value_name = "ADDR:PORT")]
    pub listen: Option<std::net::SocketAddr>,
    /// The --listen tokens, one a line: `read TOKEN`, `operate TOKEN`, `configure TOKEN`, or a bare TOKEN (configure); at least 16 characters, 8 of them different (else one random token a role, printed at start).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<std::path::PathBuf>,
    /// On the --listen address, let anyone read (GET) without a token; changes still need one.
    #[arg(long)]
    pub public_read: bool,
    /// A name by which other machines reach the --listen address (its Host header); IP addresses always do.
    #[arg(long, value_name = "NAME")]
    pub server_name: Vec<String>,
    /// Test tap: the gateway's clock (by which a reading is fresh) stands still until a line
    /// `to T` (seconds) on stdin, acknowledged `clock T`.
    #[arg(long, hide = true)]
    pub clock_stdin: bool,
    /// Test tap: close an HTTP connection silent both ways this long (s) instead of 15 s.
    #[arg(long, hide = true, value_parser = seconds)]
    pub idle_s: Option<f64>,
}

/// `elastica check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// The repeatability test weight, `MASS[:CLASS[:CERTIFICATE]]` (e.g. 200g:F1:CAL-0417).
    #[arg(long, value_name = "WEIGHT")]
    pub repeat: String,
    /// How many times the repeatability weight is placed, read and removed (USP <41>: 10).
    #[arg(short = 'n', long = "repeats", default_value_t = 10)]
    pub n: usize,
    /// The accuracy test weights, comma-separated, each `MASS[:CLASS[:CERTIFICATE]]`.
    #[arg(long, value_delimiter = ',', value_name = "WEIGHT,...")]
    pub weights: Vec<String>,
    /// The accuracy tolerance: a percentage of the test weight (0.1%) or a load (0.5g).
    #[arg(long, default_value = "0.1%", value_name = "TOL")]
    pub tolerance: String,
    /// The smallest net weight the lab weighs on it (repeatability is judged for it; default Max).
    #[arg(long, value_name = "MASS")]
    pub smallest_net: Option<String>,
    /// Where the report, the plot and the readings go.
    #[arg(long, default_value = ".", value_name = "DIR")]
    pub out_dir: std::path::PathBuf,
    /// Give up on a step that is not done within this many seconds of the instrument's time.
    #[arg(value_parser = seconds, long, value_name = "S", default_value_t = 600.0)]
    pub timeout_s: f64,
    /// Unit of the report: g, kg, mg, N or mN [default: the instrument's display_unit].
    #[arg(long, value_enum, ignore_case = true)]
    pub unit: Option<UnitArg>,
}

/// `elastica zero` and `tare`.
#[derive(Debug, Args)]
pub struct AtRestArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Unit of the zero or tare shown: g, kg, mg, N or mN [default: the instrument's display_unit].
    #[arg(long, value_enum, ignore_case = true)]
    pub unit: Option<UnitArg>,
}

/// `elastica status`.
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Unit of the weights shown: g, kg, mg (the weight over the instrument's local gravity), N or mN [default: the instrument's display_unit, g unless changed].
    #[arg(long, value_enum, ignore_case = true)]
    pub unit: Option<UnitArg>,
}

/// `elastica sics`.
#[derive(Debug, Args)]
pub struct SicsArgs {
    /// Serial port (e.g. /dev/ttyUSB0, or the pty printed by sim-device); one a gateway holds is reached through it.
    #[arg(
        long,
        value_name = "PATH",
        required_unless_present = "via",
        default_value = ""
    )]
    pub port: String,
    /// Reach the instrument through a gateway (elastica serve) at this URL: its MT-SICS over TCP.
    #[arg(long, value_name = "URL")]
    pub via: Option<String>,
    /// Baud rate (8N1): the instrument's `baud` key (lab software often uses 9600).
    #[arg(long, default_value_t = crate::link::DEFAULT_BAUD, value_parser = baud_rate)]
    pub baud: u32,
    /// Seconds to wait for a reply (S, Z and T wait up to 10 s for stability themselves).
    #[arg(value_parser = seconds, long, default_value_t = 15.0)]
    pub timeout_s: f64,
    /// Replies to wait for (SIR: readings; default all of one command's, SIR until Ctrl-C).
    #[arg(long, value_name = "N")]
    pub count: Option<u64>,
    /// Print {"command": ..., "replies": [...]} instead of the lines.
    #[arg(long)]
    pub json: bool,
    /// The command and its parameters (e.g. S, or TA -10 g: negative numbers are
    /// parameters); options may follow it (SIR --count 20); none: a session on stdin.
    #[arg(allow_negative_numbers = true)]
    pub command: Vec<String>,
}

/// `elastica monitor`.
#[derive(Debug, Args)]
pub struct MonitorArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Stop after this many readings (default: until Ctrl-C).
    #[arg(long, value_name = "N")]
    pub count: Option<u64>,
    /// Readings per second to ask for (1 to 1000).
    #[arg(long, value_name = "HZ", default_value_t = 10, value_parser = clap::value_parser!(u16).range(1..=1000))]
    pub rate: u16,
    /// Append every reading to this CSV file (header with units on a new file; one whole row per reading).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<std::path::PathBuf>,
    /// Unit of the weights shown: g, kg, mg (the weight over the instrument's local gravity), N or mN [default: the instrument's display_unit, g unless changed].
    #[arg(long, value_enum, ignore_case = true)]
    pub unit: Option<UnitArg>,
    /// When the device goes away, keep trying to reconnect instead of exiting.
    #[arg(long)]
    pub reconnect: bool,
    /// One line per reading even on a terminal (instead of the live display).
    #[arg(long)]
    pub lines: bool,
}

/// `elastica demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Simulated seconds per second of wall clock (0.01 to 1000).
    #[arg(long, default_value_t = 4.0, value_parser = speed_factor)]
    pub speed: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Unit of the weights: g, kg, mg (at standard gravity), N or mN.
    #[arg(long, value_enum, default_value_t = UnitArg::Gram, ignore_case = true)]
    pub unit: UnitArg,
}

/// What `config --help` lists: every key with its meaning and unit.
fn config_keys_help() -> String {
    let mut s = String::from("Keys (units in the names; PROTOCOL.md says more):\n");
    for k in elastica_proto::config_key::KEYS {
        s.push_str(&format!("  {:18} {}\n", k.name, k.about));
    }
    s.push_str(
        "Examples:\n  elastica config get --port /dev/pts/3 b_nm2\n  elastica config set --port /dev/pts/3 scale_interval_n 0.02\n  elastica config set --port /dev/pts/3 display_unit kg\n  elastica config pull --port /dev/pts/3 scale.toml\n  elastica config push --port /dev/pts/3 scale.toml",
    );
    s
}

/// `elastica config ...`.
#[derive(Debug, Subcommand)]
pub enum ConfigCommand {
    /// Read one value.
    #[command(after_help = "Example:\n  elastica config get --port /dev/pts/3 b_nm2")]
    Get(ConfigGetArgs),
    /// Change one value (checked against its key's domain first; stored on the device).
    #[command(
        after_help = "Examples:\n  elastica config set --port /dev/pts/3 scale_interval_n 0.02\n  elastica config set --port /dev/pts/3 display_unit g\n  elastica config set --port /dev/pts/3 gravity_mps2 9.7803"
    )]
    Set(ConfigSetArgs),
    /// Every key and calibration field into a TOML file.
    #[command(after_help = "Example:\n  elastica config pull --port /dev/pts/3 scale.toml")]
    Pull(ConfigFileArgs),
    /// Set every key a TOML file names, all or nothing: checked whole (the
    /// firmware's own validation, against the values the device holds for the
    /// other keys) before anything is sent, then applied by the device as one
    /// change, or refused with nothing applied.
    #[command(
        after_help = "Example (config/instrument.example.toml):\n  elastica config push --port /dev/pts/3 scale.toml"
    )]
    Push(ConfigFileArgs),
}

/// `elastica config get`.
#[derive(Debug, Args)]
pub struct ConfigGetArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Key name (see `elastica config --help`).
    pub key: String,
}

/// `elastica config set`.
#[derive(Debug, Args)]
pub struct ConfigSetArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Key name (see `elastica config --help`).
    pub key: String,
    /// New value in the key's unit (display_unit also takes g, kg, mg, N, mN).
    #[arg(allow_negative_numbers = true)]
    pub value: String,
}

/// `elastica config pull|push`.
#[derive(Debug, Args)]
pub struct ConfigFileArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// The TOML file.
    #[arg(value_name = "FILE.toml")]
    pub file: std::path::PathBuf,
}

/// How many rows `design` may have (`--points`).
pub const DESIGN_POINTS: std::ops::RangeInclusive<i64> = 2..=400;

/// The sleeve length l* (m) when none is given: only drawn shapes use it.
pub const DEFAULT_L_STAR_M: f64 = 0.1;

/// `elastica plot ...`.
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// a_eq(P2) and S(P2) for several inclinations, with the steelyard (Figs. 40-41).
    #[command(
        after_help = "Example:\n  elastica plot curves --alpha-deg 0,30,60,90 --p1 5 --b 0.1 --lbar 0.5 --out curves.svg\n  elastica plot curves --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --out curves.png\n  elastica plot curves --p1 5 --b 0.1 --lbar 0.5 --out curves.csv   # the numbers behind the picture"
    )]
    Curves(PlotCurvesArgs),
    /// The design numbers over the range (as `elastica design`): stiffness, resting band, sensitivity.
    #[command(
        after_help = "Example:\n  elastica plot design --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --friction-n 2 --spring-n-per-m 400 --out design.svg"
    )]
    Design(PlotDesignArgs),
    /// The deformed rod with the sleeve and the loads, to scale.
    #[command(
        after_help = "Example:\n  elastica plot shape --alpha-deg 30 --p1 5 --b 0.1 --lbar 0.5 --p2 8 --out rod.svg"
    )]
    Shape(PlotShapeArgs),
}

/// `elastica plot curves`.
#[derive(Debug, Args)]
pub struct PlotCurvesArgs {
    /// Inclinations (deg), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,30,60,90")]
    pub alpha_deg: Vec<f64>,
    /// Counterweight P1 (N).
    #[arg(long)]
    pub p1: f64,
    /// Bending stiffness B (N m^2).
    #[arg(long)]
    pub b: f64,
    /// Free length lbar (m).
    #[arg(long)]
    pub lbar: f64,
    /// Largest weight on the axis (N); default 6 P1.
    #[arg(long, value_name = "N")]
    pub p2_max: Option<f64>,
    /// Output file: .svg (vector), .png (raster, 2 px per point) or .csv
    /// (the curves' numbers: curve, alpha_deg, p2_n, a_eq_m,
    /// sensitivity_m_per_n).
    #[arg(long, value_name = "FILE.svg|png|csv")]
    pub out: std::path::PathBuf,
}

/// `elastica plot design`.
#[derive(Debug, Args)]
pub struct PlotDesignArgs {
    /// The design's arguments.
    #[command(flatten)]
    pub design: DesignArgs,
    /// Output file: .svg (vector) or .png (raster, 2 px per point).
    #[arg(long, value_name = "FILE.svg|png")]
    pub out: std::path::PathBuf,
}

/// `elastica plot shape`.
#[derive(Debug, Args)]
pub struct PlotShapeArgs {
    /// The scale's parameters.
    #[command(flatten)]
    pub scale: ScaleArgs,
    /// The weight P2 (N).
    #[arg(long, value_name = "N")]
    pub p2: f64,
    /// Output file: .svg (vector) or .png (raster, 2 px per point).
    #[arg(long, value_name = "FILE.svg|png")]
    pub out: std::path::PathBuf,
}

/// `elastica replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A trace in the format of `elastica simulate` (PROTOCOL of the trace: sim/src/trace.rs).
    #[arg(long, value_name = "FILE.csv")]
    pub trace: std::path::PathBuf,
    /// Write every measurement here (CSV, units in the header).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<std::path::PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Unit of the weights: g, kg, mg (at the configuration's local gravity), N or mN.
    #[arg(long, value_enum, default_value_t = UnitArg::Gram, ignore_case = true)]
    pub unit: UnitArg,
    /// How the sliding length is counted: `hardware` (a timer in encoder
    /// mode with the index captures, as the STM32 board; the default for a
    /// version 2 trace) or `polled` (the software decoder on the A/B lines,
    /// once a row; the only way for a version 1 trace).
    #[arg(long, value_enum)]
    pub counter: Option<CounterArg>,
}

/// How `replay` counts the sliding length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CounterArg {
    /// The board's hardware counter, its switch and index captures.
    Hardware,
    /// The software decoder polling the A/B lines once a row.
    Polled,
}

/// What `calibrate --fit` can fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitParam {
    /// The bending stiffness B.
    B,
    /// The zero offsets of both angle encoders.
    Offsets,
    /// The sleeve's inclination alpha (needs four or more weights).
    Alpha,
}

/// `elastica calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The instrument's port (or gateway).
    #[command(flatten)]
    pub port: PortArgs,
    /// Loads added to the pan, in the order they are placed: masses (100g, 0.5kg, 500mg, weighed at the instrument's local gravity) or forces (1N, 20mN); a bare number is in N.
    #[arg(long, value_delimiter = ',', default_value = "0,1,2,5")]
    pub weights: Vec<String>,
    /// The empty pan, part of P2: a mass (611.8g) or a force (6N; a bare number is in N).
    #[arg(long, alias = "pan-n", value_name = "LOAD")]
    pub pan: String,
    /// Take the stable plateaus as they come instead of asking for each weight.
    #[arg(long)]
    pub auto: bool,
    /// Give up when a plateau has not come within this many seconds.
    #[arg(value_parser = seconds, long, value_name = "S", default_value_t = 600.0)]
    pub timeout_s: f64,
    /// What to fit: b, offsets and/or alpha (comma-separated; alpha needs four or more weights).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "b,offsets")]
    pub fit: Vec<FitParam>,
    /// Where to write the result (TOML); the dated report (calibration-DATE.md) and the history
    /// (calibration-history.csv, appended) go beside it.
    #[arg(long, value_name = "FILE.toml", default_value = "calibration.toml")]
    pub out: std::path::PathBuf,
}
