//! Runs the conformance suite on many seeds and prints the scoreboard, or
//! writes the whole of METROLOGY.md with it.
//!
//! ```text
//! cargo run --release -p elastica-tests --bin scoreboard -- --seeds 20 --out METROLOGY.md
//! ```

use elastica_tests::board::run_board;
use elastica_tests::rods::{Counter, RODS};
use elastica_tests::score::{
    MAX_Z, NEVER_STABLE_BY_DESIGN, SETTLE_S, STEADY, TIME_TO_STABLE_S, WITHIN_3_SIGMA,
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
    let Some(out) = arg("--out") else {
        print!("{}", board.markdown());
        if args.iter().any(|a| a == "--statuses") {
            println!();
            print!("{}", board.statuses_markdown());
        }
        std::process::exit(if board.passes() { 0 } else { 1 });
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

Reproduce (a minute in release mode):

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
  while the rod slides (having moved a count since it last rested); none
  at an end stop the status does not report; none at a sliding length more
  than 3 counts from the true one;
* every status word keeps the rules of `elastica_proto::status` (one range
  state, no weight out of range, stable only when nothing rules it out),
  and `no_weight` is set exactly when there is no weight.

## The rods and sensor sets

| name | what differs from the reference instrument |
|---|---|
",
        rods = RODS.len(),
        secs = started.elapsed().as_secs_f64(),
        verdict = if board.passes() {
            "passes"
        } else {
            "does NOT pass"
        },
        settle = SETTLE_S * 1e3,
        max_z = MAX_Z,
        within = WITHIN_3_SIGMA * 100.0,
        steady = STEADY.join(", "),
        tts = TIME_TO_STABLE_S,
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

## After: the pipeline of firmware 0.3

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

A reading's sigma is its combined standard uncertainty: it carries B's
relative uncertainty (`b_rel_sigma` times the gross weight) and the
zero's, which every reading of a session shares. The routine test on the
virtual instrument (`routine-test`, `host/tests/lab.rs`) reads the 50 g
weight ten times: the repeatability s is 0.04 g while each reading's sigma
is 0.37 g (0.33 g of it B's 5e-4 of the 6.5 N gross). A lab's repeatability
is s, not the sigma; USP <41>'s minimum weight then rests on 0.41 d
(d = 1 g): 820 g.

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
        statuses = board.statuses_markdown(),
        before = BEFORE,
    );
    if let Err(e) = std::fs::write(&out, d) {
        eprintln!("error: cannot write {out}: {e}");
        std::process::exit(2);
    }
    eprintln!("wrote {out}");
    std::process::exit(if board.passes() { 0 } else { 1 });
}
