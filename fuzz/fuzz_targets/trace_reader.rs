//! Any text as a trace (`elastica replay`'s input): the first line as the
//! header line, the rest as rows, replayed through the pipeline on the
//! reference instrument with each counter. No panic; a row that reads is a
//! sample with a finite time; every measurement keeps the status rules and
//! never gives a weight that is not finite.
#![no_main]

use elastica_firmware::sim_source::{Counter, Replay};
use elastica_sim::SimParams;
use elastica_sim::trace::{COLUMNS, params_of};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = core::str::from_utf8(data) else {
        return;
    };
    let _ = params_of(text.lines().filter(|l| l.starts_with('#')));
    let mut lines = text.lines();
    // Half the inputs under the real header line, so that rows reach the
    // pipeline; the others under the input's own first line.
    let own = lines.next().unwrap_or("");
    let header = COLUMNS.join(",");
    let header = if data.first().is_some_and(|b| b & 1 == 0) {
        header.as_str()
    } else {
        own
    };
    for counter in [Counter::Polled, Counter::Hardware] {
        let Ok(mut r) = Replay::new(header, &SimParams::default(), Some(counter)) else {
            continue;
        };
        for l in text.lines().skip(1).take(64) {
            if let Ok((s, m)) = r.row(l) {
                assert!(s.t_s.is_finite());
                assert!(m.status.is_consistent(), "{m:?}");
                assert!(m.p2_n.is_none_or(f64::is_finite), "{m:?}");
                assert!(m.sigma_n.is_none_or(f64::is_finite), "{m:?}");
            }
        }
    }
});
