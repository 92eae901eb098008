//! Runs the conformance suite on many seeds and prints the scoreboard, or
//! writes the whole of METROLOGY.md with it.
//!
//! ```text
//! cargo run --release -p elastica-tests --bin scoreboard -- --seeds 20 --out METROLOGY.md
//! ```

use elastica_tests::board::run_board;
use elastica_tests::calibrated::{RUN_MEAN_Z_SD, chain, dithers};
use elastica_tests::rods::UNDETECTABLE;
use elastica_tests::rods::{Counter, RODS};
use elastica_tests::score::{
    MAX_Z, NEVER_STABLE_BY_DESIGN, REPEAT_RATIO, SETTLE_S, STEADY, TIME_TO_STABLE_S, WITHIN_3_SIGMA,
};
use std::fmt::Write;

/// The scoreboard of the pipeline before the metrology rework.
const BEFORE: &str = include_str!("../../data/before-8dbf5c2.md");

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!(
            "scoreboard [--seeds N] [--out FILE] [--statuses]\n  runs every scenario on every rod for seeds 1..=N (20) and prints the table;\n  --out writes the whole METROLOGY.md there; --statuses also prints every status word seen"
        );
        return;
    }
    let n: u64 = arg("--seeds").and_then(|v| v.parse().ok()).unwrap_or(20);
    let seeds: Vec<u64> = (1..=n).collect();
    let started = std::time::Instant::now();
    let board = run_board(&elastica_sim::NAMES, &RODS, &seeds, |name, rod, s| {
        eprintln!(
            "{name:18} {rod:14} stable {:7} within 3 sigma {:.4} worst {:6.2} broken {}{}",
            s.stable,
            s.within_3_fraction(),
            s.worst_z,
            s.violations,
            s.examples
                .first()
                .map_or(String::new(), |e| format!("  e.g. {e}"))
        );
    });
    let chain_seeds = 2 * n;
    let chains: Vec<_> = RODS
        .iter()
        .map(|r| {
            let c = chain(r, 1..=chain_seeds);
            eprintln!(
                "calibrate-then-weigh {:14} run-mean z sd {:?} calibration's {:?}",
                r.name,
                c.score.run_mean_z_sd(),
                c.score.run_cal_z_sd()
            );
            (r, c)
        })
        .collect();
    let chain_ok = chains.iter().all(|(r, c)| {
        let s = &c.score;
        s.worst_z <= MAX_Z
            && s.violations == 0
            && (!dithers(r)
                || s.run_cal_z_sd()
                    .is_some_and(|v| (RUN_MEAN_Z_SD.0..=RUN_MEAN_Z_SD.1).contains(&v)))
    });
    let mut chain_table = String::from(
        "| rod | b_rel_sigma of the calibrations | fitted B's error, sd | judged | worst abs(z) | run-mean z sd | run-mean error in the calibration's sigma, sd | verdict |\n|---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for (r, c) in &chains {
        let s = &c.score;
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
        let ok = s.worst_z <= MAX_Z
            && s.violations == 0
            && s.run_cal_z_sd()
                .is_some_and(|v| (RUN_MEAN_Z_SD.0..=RUN_MEAN_Z_SD.1).contains(&v));
        let verdict = match (ok, dithers(r)) {
            (true, _) => "pass",
            (false, false) if s.worst_z <= MAX_Z && s.violations == 0 => {
                "pass (spread not judged: one rod's undithered quantisation)"
            }
            _ => "FAIL",
        };
        let _ = writeln!(
            chain_table,
            "| {} | {:.1e} to {:.1e} | {:.1e} | {} | {:.2} | {} | {} | {verdict} |",
            r.name,
            c.b_rel_sigma.0,
            c.b_rel_sigma.1,
            c.b_error_sd,
            s.judged,
            s.worst_z,
            fmt(s.run_mean_z_sd()),
            fmt(s.run_cal_z_sd()),
        );
    }
    let passes = board.passes() && chain_ok;
    let Some(out) = arg("--out") else {
        print!("{}", board.markdown());
        println!();
        print!("{chain_table}");
        if args.iter().any(|a| a == "--statuses") {
            println!();
            print!("{}", board.statuses_markdown());
        }
        std::process::exit(if passes { 0 } else { 1 });
    };
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or("unknown".into(), |o| {
            String::from_utf8_lossy(&o.stdout).trim().to_string()
        });
    let date = std::process::Command::new("date")
        .arg("+%Y-%m-%d")
        .output()
        .ok()
        .map_or("unknown".into(), |o| {
            String::from_utf8_lossy(&o.stdout).trim().to_string()
        });
    let mut d = String::new();
    let _ = write!(
        d,
        "# Metrology: the conformance scoreboard

What the instrument's readings are worth, measured: every named scenario of
the simulator, on {rods} rods and sensor sets, {n} seeds each, through the
firmware pipeline as a board runs it, every reading scored against the
simulator's truth. Measured {date} on commit `{commit}` in {secs:.0} s; every
row {verdict}.

Reproduce (a few minutes in release mode):

```
cargo run --release -p elastica-tests --bin scoreboard -- --seeds {n} --out METROLOGY.md
```

`cargo test` (and CI) runs the same criteria on two seeds
(`tests/tests/conformance.rs`); `cargo run --release -p elastica-tests --bin
case -- SCENARIO ROD SEED --every 10` prints one run reading by reading.

## The criteria

Per scenario and rod, over all seeds; the truth is judged once it has been
unchanged for {settle} ms:

* no reading flagged stable lies more than {max_z} sigma from the true weight,
  and none is stable without a weight, a sigma and a sliding length;
* at least {within} % of the judged stable readings lie within 3 sigma;
* on the steady loads ({steady}) every plateau (from t = 0 and from every
  load change, knock or hand) has a stable reading within {tts} s of its start;
* on every other scenario every plateau has a stable reading before it
  ends, except those that are right never to be stable:
{by_design}
* no stable reading while a sensor has a fault that shows in its output
  (a reading off the truth by more than 6 noise sigma and 1.5 codes, an
  invalid one, invalid quadrature transitions) unless the status flags
  that sensor and the weight does without it (the left tip only); none
  while the rod slides (having moved two counts since it last rested: one
  is a dither); none
  at an end stop the status does not report; none at a sliding length more
  than 3 counts from the true one;
* where a load is weighed three times or more in a run, the scatter of
  those weighings over the declared repeatability lies in {rep_lo} to {rep_hi};
* every status word keeps the rules of `elastica_proto::status` (one range
  state, no weight out of range, stable only when nothing rules it out),
  and `no_weight` is set exactly when there is no weight.

## The rods and sensor sets

| name | what differs from the reference instrument |
|---|---|
",
        rods = RODS.len(),
        secs = started.elapsed().as_secs_f64(),
        verdict = if passes { "passes" } else { "does NOT pass" },
        settle = SETTLE_S * 1e3,
        max_z = MAX_Z,
        within = WITHIN_3_SIGMA * 100.0,
        steady = STEADY.join(", "),
        tts = TIME_TO_STABLE_S,
        rep_lo = REPEAT_RATIO.0,
        rep_hi = REPEAT_RATIO.1,
        by_design = NEVER_STABLE_BY_DESIGN
            .iter()
            .map(|(n, i, why)| format!("  {n} plateau {i} ({why})"))
            .collect::<Vec<_>>()
            .join(";\n"),
    );
    for r in RODS {
        let _ = writeln!(d, "| {} | {} |", r.name, r.about);
    }
    let _ = write!(
        d,
        "
Each scenario keeps its own sleeve where it has one (friction, the clamped
calibration rod); the instrument's configuration is the simulated one's,
calibrated exactly (`sim_source::config_for`), with B known to
`b_rel_sigma` = 5e-4 (the temperature-drift scenario's B falls 7.5e-4 over
its minute). {polled}

## After: the pipeline of firmware {firmware}

{table}
The time to stable is from the load's arrival (or the knock) to the first
stable reading; the scenarios that are not steady loads (friction,
faults, out of range, calibration) report it but are not held to it, and
the column of plateaus never stable says which plateaus of the runs never
were.

Every status word the pipeline emitted over the run (zeroed and tared
aside), with what to do about it:

{statuses}
## Zero as OIML R76 sets it

`tests/tests/zero_r76.rs` holds the whole application (the firmware's
`App`, its store and both protocols) to R76's rules on the simulator:

* the adjusted zero is the first zero after an adjustment; a zero 0.6 N
  (5 % of Max) either side of it is refused (binary `Error 3`, MT-SICS
  `ZI +` / `ZI -`) and one 0.3 N off is taken;
* zero tracking follows a 0.2 e/s drift of the empty pan to within 1 e
  of the true pan, and leaves the store's bytes as they were (tracking is
  never stored); with `zero_tracking_gain` 0 the same drift shows as 3 e;
  a 0.8 e/s drift is followed at no more than 0.5 e/s;
* the initial zero at power-up takes a pan 0.3 N (2.5 % of Max) off the
  adjusted zero, clears the tare and is stored; a pan 3 N (25 %) off is
  refused, the stored zero kept.

## Repeatability and the sigma of a reading

Every reading carries two standard deviations (binary protocol, CSV and
JSON; MT-SICS keeps its format):

* **repeatability** (`repeat_sigma_n`, type A): what repeated weighings of
  the same load scatter by: the tip encoders' noise as the filter averaged
  it, carried to the weight through the fit's slopes dP2/dpsie and
  dP2/dpsi0. It leaves out what is the same at each weighing while the
  load and the rod's rest are: the calibration, the quantisation the
  noise is too small to dither, the count's cell;
* **combined uncertainty** (`sigma_n`): the readings' own noise and
  quantisation (of the angles and of the count), the zero's and tare's,
  and the calibration's with its correlations (B's `b_rel_sigma` times the
  gross weight, the offsets' sigmas through the slopes, and the
  correlations between their errors that the calibrate fit gives).

The column *repeatability observed / declared* of the table compares the
scatter of a load weighed again and again within a run (routine-test: 50 g
placed ten times) with the declared repeatability: 1 for an honest one,
judged within {rep_lo} to {rep_hi}. A lab's repeatability is the s of its own repeated
weighings (`elastica check` computes it); the declared repeatability is
what the instrument expects it to be, and the combined sigma, several
times larger where B's uncertainty dominates, is not it.

The column *z sd* is the standard deviation of the judged readings' z: at
most 1, and well below it where the sigma holds errors every reading of a
run shares (the calibration's, the count's cell), which one run cannot
show. That is why the calibration's part is judged over many calibrations.

## Calibrate, then weigh

`tests/tests/calibrate_then_weigh.rs` and this scoreboard run the whole
chain as a user does, for {chain_seeds} independent calibrations per rod: the
`calibration` scenario's clamped rod with its four known loads, the
plateaus summarised and fitted as `elastica calibrate` does (core's
`calibrate::fit`, from a nominal B 3 % off and offsets 0, fitting B and both
offsets), then the weight sequence weighed with that calibration (its B,
offsets, their sigmas, `b_rel_sigma` and correlations) on the same rod.
Every reading of a run shares its calibration's error, so it is judged
across runs: no stable reading beyond {max_z} sigma, and each run's mean
error in units of the calibration's declared sigma spreading across the
calibrations by {chain_lo} to {chain_hi}.

{chain_table}
What the numbers say:

* The calibrate fit's sigma of B is its actual scatter: `b_rel_sigma` of
  the calibrations against the fitted B's error sd. Before this round the
  plateaus' sigma counted the rows as a tenth independent and added a
  code's quantisation to readings that dither it: B's sigma was three
  times too wide. And with the fixed 5e-4 of `b_rel_sigma` and the
  offsets' errors taken as independent of B's, the calibration's part of
  sigma was some twenty times what the weights shared (run means spread
  by 0.05 of it).
* B's error and the right-tip offset's are strongly correlated (the fit
  trades one for the other); at the calibration's loads they cancel. The
  pipeline carries them with their correlations (keys 42 to 44), so the
  calibration's part of sigma is what the weights actually share.
* The run-mean z of the combined sigma spreads by less than 0.5: that
  sigma also holds each reading's own noise, which a run averages away.
  A spread of 0.5 to 1.2 there would need a sigma narrower than each
  reading's noise. Judged instead is the mean error in the
  calibration's sigma, within 0.5 to 1.5: above 1 by the count's cell,
  which readings share while the rod rests at one length for several loads.
* Encoders too quiet to dither (quiet-encoders) calibrate every seed of one
  simulated rod to the same B: their error is that rod's undithered
  quantisation, the same in every run, so runs cannot show its spread
  (many instruments would); their readings are held to the 5 sigma bound.

## Frozen encoders: what can be told and what cannot

A frozen tip encoder repeats its last code. The pipeline tells it two ways:

* **by the encoder itself**: the AS5048A raises its error flag on a bad
  frame, and its diagnostics register (read by the board every 100 ms,
  `MagnetWatch`) says when the field is lost or the CORDIC overflowed; the
  board then marks the sample invalid and the pipeline faults the encoder
  at once (scenario `stuck-flagged`: no stable reading after the freeze on
  any sensor set);
* **by its codes**: a healthy encoder's noise moves its code; one code
  repeated longer than the declared noise allows for a false alarm of 1e-9
  faults the encoder, and half that run already holds stability off
  (scenario `stuck-sensor`).

What cannot be told: a frozen encoder that flags nothing, with noise too
small to move its code. With 0.1 code of noise a healthy encoder at a
code's centre repeats its code for millions of readings, so its codes say
nothing; the weight placed on it reads as the old one, stable (shown and
not judged: {undetectable}).
Where the declared noise makes that run longer than
{frozen_max} readings (a second at 100 Hz; 0.3 code of noise and less), `elastica config
set` and `config push` say so (`Config::warnings`): only the encoder's own
flag and diagnostics can then catch a freeze, so such an encoder needs a
board that reads them (the Black Pill image does). No status bit says it:
the status word is full (16 bits); a wider one needs a new protocol
version.

## Vibration

A bench that shakes moves the rod along the sleeve by a fraction of a
count: its count dithers between two neighbours where it rests near a
cell's edge. One count either way is no motion: the rod slides when its
count moves two counts from where it rested, and the length at rest is the
mean of its counts over 100 ms, which lies between the two cells where the
rod does. Scenario `vibration` (12 Hz, 45 um along the sleeve on the
reference encoder, the same in counts on every set, 1e-4 rad at the tips)
holds every plateau stable within {tts} s, and still catches the knock at
8 s (no stable reading while the rod has slid two counts). With one count
taken as motion, as before, the same scenario never became stable.

## Before: commit 8dbf5c2 (firmware 0.1), 2026-12-16, 20 seeds

Measured with the first version of this suite (commit 6b8c620: the same
scenarios, rods and truth, before the suite also checked the sliding
length, the status rules and no_weight, and before the onset of a slide
was judged from the first count it moves; the hardware counter of the
flexible rod was then a 1 kHz polled decoder too).

{before}
What moved, from before to after:

* **Stable while wrong** (weight-sequence, bump, the 188-sigma readings of
  the issue): the filters restart at every change (a step, a block-test
  shift, every reading while the rod slides) and stability waits for a
  window in seconds on every reading the weight uses, so the first stable
  value averages only readings taken after the change (the worst |z| of a
  stable reading was 8 to 254 in those scenarios before).
* **Faults**: a frozen right tip is told from the run of its codes (its
  length from the encoder's noise) and no weight is given from then on,
  instead of the length mode's frictionless guess; glitches are skipped
  and hold the encoder faulty for a time that grows with the burst; a
  glitching length encoder at rest keeps its count.
* **End stops** (friction, overload): counts lost while the rod runs leave
  the length unreferenced (no weight) until the rod rests against the
  weight's end stop, where it is referenced again and weighed with the
  whole rod as the right arm (the friction scenario's 6.5 N); overload is
  then over range, with no weight.
* **Drift** (temperature-drift, within 3 sigma 0.30-0.52 before): B's
  uncertainty is in every sigma (`b_rel_sigma`), which the 0.075 % fall of
  B stays within.
* **Statuses**: one range state, and stable excludes every flag that
  should rule it out.
",
        polled = RODS
            .iter()
            .filter(|r| r.counter == Counter::Hardware)
            .map(|r| format!("The {} set counts on a hardware counter (every edge, as the STM32 board's timer does); the others poll the lines with the firmware's software decoder once per update, which a rod running faster than one count per millisecond outruns.", r.name))
            .collect::<Vec<_>>()
            .join(" "),
        table = board.markdown(),
        firmware = {
            let [major, minor, _] = elastica_firmware::app::FIRMWARE;
            format!("{major}.{minor}")
        },
        statuses = board.statuses_markdown(),
        before = BEFORE,
        chain_seeds = chain_seeds,
        chain_lo = RUN_MEAN_Z_SD.0,
        chain_hi = RUN_MEAN_Z_SD.1,
        chain_table = chain_table,
        undetectable = UNDETECTABLE
            .iter()
            .map(|u| format!("{} on {}, {}", u.0, u.1, u.2))
            .collect::<Vec<_>>()
            .join("; "),
        frozen_max = elastica_firmware::pipeline::config::FROZEN_CHECK_MAX_READINGS,
        rep_lo = REPEAT_RATIO.0,
        rep_hi = REPEAT_RATIO.1,
        max_z = MAX_Z,
        tts = TIME_TO_STABLE_S,
    );
    if let Err(e) = std::fs::write(&out, d) {
        eprintln!("error: cannot write {out}: {e}");
        std::process::exit(2);
    }
    eprintln!("wrote {out}");
    std::process::exit(if passes { 0 } else { 1 });
}
