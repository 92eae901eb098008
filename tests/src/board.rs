//! The scoreboard: one Markdown row per scenario and rod.

use crate::rods::RodSet;
use crate::score::{Score, run_case};
use std::fmt::Write;

/// The score of every scenario on every rod, over `seeds`.
pub struct Board {
    /// (scenario, rod, score), in scenario order then rod order.
    pub rows: Vec<(&'static str, &'static str, Score)>,
    /// The seeds run.
    pub seeds: Vec<u64>,
}

/// Runs every scenario of `scenarios` on every rod of `rods` for every seed;
/// `progress` hears of each finished scenario and rod.
pub fn run_board(
    scenarios: &[&'static str],
    rods: &[RodSet],
    seeds: &[u64],
    mut progress: impl FnMut(&str, &str, &Score),
) -> Board {
    let mut rows = Vec::new();
    for &name in scenarios {
        for rod in rods {
            let mut total = Score::default();
            for &seed in seeds {
                total.merge(&run_case(name, rod, seed));
            }
            progress(name, rod.name, &total);
            rows.push((name, rod.name, total));
        }
    }
    Board {
        rows,
        seeds: seeds.to_vec(),
    }
}

fn opt_s(v: Option<f64>) -> String {
    v.map_or("-".into(), |t| format!("{t:.2}"))
}

/// The count of plateaus never stable, and which ones ("20 (plateau 0)").
fn never(sc: &Score) -> String {
    if sc.never_stable_at.is_empty() {
        return sc.never_stable.to_string();
    }
    let which: Vec<String> = sc.never_stable_at.iter().map(|i| i.to_string()).collect();
    let s = if which.len() > 1 { "s" } else { "" };
    format!("{} (plateau{s} {})", sc.never_stable, which.join(", "))
}

impl Board {
    /// Every status word the pipeline emitted (zeroed and tared aside),
    /// with its flags' names and the most urgent action, in Markdown.
    pub fn statuses_markdown(&self) -> String {
        let mut all = std::collections::BTreeSet::new();
        for (_, _, sc) in &self.rows {
            all.extend(&sc.statuses);
        }
        let mut s = String::from("| status word | flags | what to do |\n|---|---|---|\n");
        for w in all {
            let names: Vec<&str> = elastica_proto::status::names(w).collect();
            let names = if names.is_empty() {
                "(none: settling)".to_string()
            } else {
                names.join(", ")
            };
            let _ = writeln!(
                s,
                "| {w:#06x} | {names} | {} |",
                elastica_proto::status::action(w)
            );
        }
        s
    }

    /// Whether every row passes (the rows not judged by design aside).
    pub fn passes(&self) -> bool {
        self.rows
            .iter()
            .all(|r| r.2.passes() || crate::rods::undetectable(r.0, r.1).is_some())
    }

    /// The table in Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "| scenario | rod | readings | stable | judged | within 3 sigma | worst abs(z) | z sd | repeatability observed / declared | time to stable, median / p95 (s) | plateaus never stable | broken rules | verdict |"
        );
        let _ = writeln!(
            s,
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"
        );
        for (name, rod, sc) in &self.rows {
            let verdict = match (sc.passes(), crate::rods::undetectable(name, rod)) {
                (true, _) => "pass",
                (false, Some(_)) => "not judged: undetectable (below)",
                (false, None) => "FAIL",
            };
            let _ = writeln!(
                s,
                "| {name} | {rod} | {} | {} | {} | {:.4} | {:.2} | {} | {} | {} / {} | {} | {} | {verdict} |",
                sc.readings,
                sc.stable,
                sc.judged,
                sc.within_3_fraction(),
                sc.worst_z,
                opt_s(sc.z_sd()),
                opt_s(sc.repeat_ratio()),
                opt_s(sc.time_to_stable_quantile(0.5)),
                opt_s(sc.time_to_stable_quantile(0.95)),
                never(sc),
                sc.violations,
            );
        }
        s
    }
}
